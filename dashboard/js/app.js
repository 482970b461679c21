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
    for (const [id, label] of TABS) {
      const section = document.getElementById(`view-${id}`);
      views[id] = Dash.views[id].create(section);
      nav.append(el('a', { href: `#${id}`, id: `tab-${id}`, role: 'tab', 'data-tab': id }, label));
    }
    let current = null;
    function route() {
      const id = (root.location.hash || '#live').slice(1);
      const tab = views[id] ? id : 'live';
      if (tab === current) return;
      if (current) views[current].hide();
      for (const [t] of TABS) {
        document.getElementById(`view-${t}`).hidden = t !== tab;
        document.getElementById(`tab-${t}`).setAttribute('aria-selected', String(t === tab));
      }
      current = tab;
      views[tab].show();
      document.body.dataset.view = tab;
    }
    root.addEventListener('hashchange', route);
    route();
    // The live feed starts at once so that switching to it shows data without waiting.
    if (Dash.ui.servedByService()) views.live.start();
    health(document.getElementById('status'));
    Dash.app = { views };
    document.body.dataset.ready = '1';
  }

  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
  else start();
})(typeof self !== 'undefined' ? self : this);
