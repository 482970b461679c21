// The dashboard's shell: tabs (#live, #playback, #study, #models), the service status line and a
// banner for errors nobody caught, so that a failure shows a message rather than a blank page.
(function (root) {
  'use strict';
  const Dash = root.Dash;
  const { el, fmt, api } = Dash.ui;
  const TABS = [
    ['live', 'Live plans'],
    ['playback', 'Episode playback'],
    ['study', 'Study'],
    ['models', 'Models'],
  ];
  const HEALTH_MS = 3000;

  function showBanner(text) {
    const b = document.getElementById('banner');
    if (!b) return;
    b.hidden = false;
    b.textContent = `Something went wrong in the dashboard: ${text} (the other views still work; reload to start again).`;
  }
  root.addEventListener('error', (ev) => showBanner(ev.message || String(ev.error)));
  root.addEventListener('unhandledrejection', (ev) => showBanner(ev.reason && ev.reason.message ? ev.reason.message : String(ev.reason)));

  async function health(status) {
    try {
      const h = await api.get('/v1/health', { timeoutMs: 4000 });
      Dash.ui.setServiceFacts(h);
      const m = h.default_model;
      status.className = 'status ok';
      status.textContent = `service ${h.status || '?'} · v${h.version || '?'} · up ${fmt.num(h.uptime_s, 0)} s · ` +
        `${h.workers ?? '?'} worker(s) · queue ${h.queue_depth ?? '?'}/${h.queue_capacity ?? '?'} · ` +
        `default model ${m ? (m.name || '?') + (m.version ? ' v' + m.version : '') : 'none'} · DDS ${h.dds ? 'on' : 'off'} · log seq ${h.log_seq ?? '?'}`;
    } catch (e) {
      if (!Dash.ui.serviceFacts()) Dash.ui.setServiceFacts(null);
      status.className = 'status down';
      status.textContent = e.code === 'no_service' ? 'no service (opened from a file): Playback and Study open files' : `service unreachable: ${e.message}`;
    }
    if (Dash.ui.servedByService()) setTimeout(() => health(status), HEALTH_MS);
  }

  function start() {
    const nav = document.getElementById('tabs');
    const views = {};
    // The URL is the view's state, so that a copied link opens the same view: #TAB?key=value&...
    // (#live?seq=315, #playback?session=CLIENT@SEQ&k=20). Views call setParams when their
    // selection changes (replaceState: no history entry per step) and get applyParams on load
    // and on a pasted link.
    let current = null;
    let writing = false;
    // The URL route() last applied, or setParams last wrote. A tab key, a tab link or a pasted
    // link changes the URL at once, but its hashchange (and so route()) runs later: a view that
    // writes its parameters in between (the live feed's poll does, every second) would overwrite
    // that URL with its own, and the new tab would never open, or the link's selection would be
    // lost. So a view writes only over the URL that is already applied.
    let routed = null;
    const parseHash = () => {
      const h = (root.location.hash || '#live').slice(1);
      const q = h.indexOf('?');
      const id = q < 0 ? h : h.slice(0, q);
      const known = Object.prototype.hasOwnProperty.call(views, id); // not '#constructor'
      return { tab: known ? id : 'live', params: new URLSearchParams(q < 0 ? '' : h.slice(q + 1)) };
    };
    function setParams(tab, params) {
      if (tab !== current || root.location.hash !== routed) return;
      const q = new URLSearchParams();
      for (const [k, v] of Object.entries(params)) if (v !== null && v !== undefined && v !== '') q.set(k, String(v));
      const hash = `#${tab}${[...q].length ? '?' + q.toString() : ''}`;
      if (hash === root.location.hash) return;
      writing = true;
      root.history.replaceState(null, '', hash);
      writing = false;
      routed = root.location.hash; // as the browser serialises it
    }
    Dash.app = { views, setParams };
    for (const [id, label] of TABS) {
      const section = document.getElementById(`view-${id}`);
      views[id] = Dash.views[id].create(section);
      nav.append(el('a', { href: `#${id}`, id: `tab-${id}`, role: 'tab', 'data-tab': id, 'aria-controls': `view-${id}`, tabindex: '-1' }, label));
    }
    // The tab list's keys (WAI-ARIA tabs): Left/Right (and Home/End) move to the next tab and open it.
    nav.addEventListener('keydown', (ev) => {
      const order = TABS.map(([t]) => t);
      const at = order.indexOf(current);
      const to = { ArrowRight: at + 1, ArrowLeft: at - 1, Home: 0, End: order.length - 1 }[ev.key];
      if (to === undefined) return;
      ev.preventDefault();
      const next = order[(to + order.length) % order.length];
      root.location.hash = `#${next}`;
      document.getElementById(`tab-${next}`).focus();
    });
    function route() {
      if (writing) return;
      routed = root.location.hash; // before show and applyParams, which may write their own
      const { tab, params } = parseHash();
      if (tab !== current) {
        if (current) views[current].hide();
        for (const [t] of TABS) {
          document.getElementById(`view-${t}`).hidden = t !== tab;
          const a = document.getElementById(`tab-${t}`);
          a.setAttribute('aria-selected', String(t === tab));
          a.setAttribute('tabindex', t === tab ? '0' : '-1');
        }
        current = tab;
        views[tab].show();
        document.body.dataset.view = tab;
      }
      if (views[tab].applyParams) views[tab].applyParams(params);
    }
    root.addEventListener('hashchange', route);
    route();
    // The live feed starts at once so that switching to it shows data without waiting.
    if (Dash.ui.servedByService()) views.live.start();
    health(document.getElementById('status'));
    document.body.dataset.ready = '1';
  }

  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
  else start();
})(typeof self !== 'undefined' ? self : this);
