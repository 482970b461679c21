// Live plans: polls GET /v1/log?after=SEQ, lists the newest responses and draws the selected one
// (road, ego plan, obstacles now and predicted with their safety circles, DR bounds per step,
// status, iterations and solve time). window.Dash.views.live
(function (root) {
  'use strict';
  const Dash = root.Dash;
  const { el, message, fmt, api, table, statusPill, escapeHtml } = Dash.ui;
  const D = Dash.data;
  const F = Dash.figures;

  const KEEP = 5000; // responses kept in memory
  const FIRST_PAGE = 50; // newest responses drawn first (index.html asks for them early)...
  const BACKFILL = 950; // ...then this many older ones, so that the first render does not wait
  const LIST_ROWS = 1000; // rows in the list
  const POLL_MS = 1000;
  const RETRY_MS = 5000;

  function create(section) {
    const state = {
      records: [], // ascending seq
      bySeq: new Map(),
      after: null, // next ?after=
      backfill: null, // {after, limit} of the older responses still to fetch
      busy: false,
      selected: null, // seq
      follow: true,
      client: '',
      timer: null,
      visible: false,
      error: null,
      firstRenderMs: null,
      polls: 0,
      scrub: 1, // the horizon scrubber's step i
      wanted: null, // a seq asked for by the URL, selected once it is loaded
      compare: null, // a pinned seq whose plan is drawn under the selected one
    };

    const followBox = el('input', { type: 'checkbox', id: 'live-follow', checked: true });
    const clientSelect = el('select', { id: 'live-client', 'aria-label': 'client' }, el('option', { value: '' }, 'all clients'));
    const counts = el('span', { id: 'live-counts', class: 'muted' }, 'loading…');
    const feedMsg = el('div', { id: 'live-feed-msg' });
    // Focusable: the arrow keys (and Home, End, Page Up, Page Down) move the selection.
    const list = el('div', { id: 'live-list', class: 'list', tabindex: '0', 'aria-label': 'responses; arrow keys select' });
    const road = el('div', { id: 'live-road', class: 'plot' });
    const facts = el('div', { id: 'live-facts', class: 'facts' });
    const risk = el('div', { id: 'live-risk', class: 'plot' });
    const steps = el('div', { id: 'live-steps' });
    const history = el('div', { id: 'live-history', class: 'plot' });
    const ladder = el('div', { id: 'live-ladder' });
    const scrubFacts = el('div', { id: 'live-scrub-facts' });
    const scrubber = Dash.ui.horizonScrubber('live-scrub', (i) => {
      state.scrub = i;
      renderSelected();
    });
    // Compare two plans: the pinned one is drawn grey under whichever is selected next.
    const pinBtn = el('button', { type: 'button', id: 'live-pin', title: 'draw this plan under the next ones selected, to compare' }, 'pin to compare');
    pinBtn.addEventListener('click', () => {
      state.compare = state.compare === null ? state.selected : null;
      renderSelected();
    });
    const downloads = Dash.ui.planDownloads('live', () => {
      const r = state.bySeq.get(state.selected);
      return r ? { name: `plan-seq${r.seq}`, record: r, request: r.request, response: r.response } : null;
    });

    const grid = el('div', { class: 'live-grid' },
        el('div', { class: 'panel live-list-panel' }, el('h3', {}, 'Responses (newest first)'), list),
        el('div', { class: 'live-main' },
          el('div', { class: 'panel' }, el('div', { class: 'panel-head' }, el('h3', { id: 'live-title' }, 'Selected plan'),
            downloads, pinBtn), road,
            el('div', { class: 'scrub-row' }, scrubber.box, scrubFacts)),
          el('div', { class: 'live-lower' },
            el('div', { class: 'panel' }, el('h3', {}, 'Status'), facts, el('h4', {}, 'Solve ladder (response.attempts)'), ladder),
            el('div', { class: 'panel' }, el('h3', {}, 'DR-CVaR bound per step (response.risk)'), risk)),
          el('div', { class: 'panel' }, el('h3', {}, 'Per step'), steps),
          el('div', { class: 'panel' }, el('h3', {}, 'Solve time of the loaded responses (click to select)'), history)));
    const toolbar = el('div', { class: 'toolbar' },
      el('label', {}, followBox, ' follow newest'),
      el('label', {}, 'client ', clientSelect),
      counts);
    section.append(
      toolbar,
      feedMsg,
      grid,
    );

    followBox.addEventListener('change', () => {
      state.follow = followBox.checked;
      if (state.follow) selectNewest();
    });
    clientSelect.addEventListener('change', () => {
      state.client = clientSelect.value;
      renderList();
      if (state.follow || !visibleRecords().some((r) => r.seq === state.selected)) selectNewest();
      renderHistory(); // the chart shows the filtered responses too
      writeUrl();
    });
    // The URL says which response is shown (unless following the newest) and the client filter.
    function writeUrl() {
      if (Dash.app && state.visible)
        Dash.app.setParams('live', { seq: state.follow ? null : state.selected, client: state.client, compare: state.compare });
    }
    list.addEventListener('click', (ev) => {
      const tr = ev.target.closest('tr[data-seq]');
      if (!tr) return;
      followBox.checked = state.follow = false;
      select(Number(tr.dataset.seq));
      renderHistory();
    });

    list.addEventListener('keydown', (ev) => {
      const moves = { ArrowDown: 1, ArrowUp: -1, PageDown: 10, PageUp: -10, End: Infinity, Home: -Infinity };
      if (!(ev.key in moves)) return;
      const rows = [...list.querySelectorAll('tr[data-seq]')];
      if (!rows.length) return;
      ev.preventDefault();
      const at = rows.findIndex((tr) => Number(tr.dataset.seq) === state.selected);
      const m = moves[ev.key];
      const to = Number.isFinite(m) ? Math.max(0, Math.min(rows.length - 1, (at < 0 ? 0 : at) + m)) : m > 0 ? rows.length - 1 : 0;
      followBox.checked = state.follow = false;
      select(Number(rows[to].dataset.seq));
      renderHistory();
    });

    const visibleRecords = () => (state.client ? state.records.filter((r) => r.client_id === state.client) : state.records);

    function add(records) {
      let added = 0;
      for (const r of records) {
        if (!D.isPlanRecord(r) || typeof r.seq !== 'number' || state.bySeq.has(r.seq)) continue;
        state.records.push(r);
        state.bySeq.set(r.seq, r);
        added += 1;
      }
      if (!added) return 0;
      state.records.sort((a, b) => a.seq - b.seq);
      while (state.records.length > KEEP) state.bySeq.delete(state.records.shift().seq);
      return added;
    }

    async function poll() {
      state.timer = null;
      if (state.busy) return;
      state.busy = true;
      let delay = POLL_MS;
      try {
        const pre = state.after === null && root.dashLogPrefetch ? await root.dashLogPrefetch : null;
        root.dashLogPrefetch = null;
        if (pre && pre.page && Array.isArray(pre.page.records)) {
          // The first page, fetched by index.html while the scripts loaded.
          add(pre.page.records);
          state.after = typeof pre.page.next_after === 'number' ? pre.page.next_after : pre.after;
          if (pre.after > 0) state.backfill = { after: Math.max(0, pre.after - BACKFILL), limit: Math.min(BACKFILL, pre.after) };
          state.polls += 1;
          state.error = null;
          update();
          state.busy = false;
          state.timer = setTimeout(poll, state.backfill ? 0 : POLL_MS);
          return;
        }
        if (state.after === null) {
          const head = await api.get('/v1/log?after=9007199254740991&limit=1');
          const last = head.last_seq || 0;
          state.after = Math.max(0, last - FIRST_PAGE);
          if (state.after > 0) state.backfill = { after: Math.max(0, state.after - BACKFILL), limit: Math.min(BACKFILL, state.after) };
        } else if (state.backfill) {
          const b = state.backfill;
          state.backfill = null;
          const p = await api.get(`/v1/log?after=${b.after}&limit=${b.limit}`);
          if (add((p.records || []).filter((r) => r.seq <= b.after + b.limit))) update();
          // A page may stop short at the service's byte cap (log.max_page_bytes): the rest of
          // the backfill is the next poll's.
          const end = b.after + b.limit;
          if (typeof p.next_after === 'number' && p.next_after > b.after && p.next_after < end)
            state.backfill = { after: p.next_after, limit: end - p.next_after };
          section.dataset.backfilled = String(state.records.length);
        }
        let added = 0;
        let problems = [];
        // Catch up in pages of at most 1000 (the API's limit), at most 5 pages a poll.
        for (let page = 0; page < 5; ++page) {
          const p = await api.get(`/v1/log?after=${state.after}&limit=1000`);
          added += add(p.records || []);
          problems = problems.concat(p.problems || []);
          state.after = typeof p.next_after === 'number' ? p.next_after : state.after;
          // Caught up when the page reaches the log's last seq (a page may stop short of 1000 at
          // the service's byte cap, log.max_page_bytes).
          if (!p.records || !p.records.length) break;
          if (typeof p.last_seq === 'number' ? state.after >= p.last_seq : p.records.length < 1000) break;
        }
        state.error = null;
        state.problems = problems;
        state.polls += 1;
        if (added || state.polls === 1) update();
        else renderFeedMsg();
      } catch (e) {
        state.error = e;
        delay = RETRY_MS;
        renderFeedMsg();
        if (!state.records.length) update();
        if (e.code === 'no_service') {
          state.busy = false;
          return; // opened from a file: there is nothing to poll
        }
      }
      state.busy = false;
      if (state.backfill && !state.error) delay = 0;
      if (state.visible || !state.records.length || state.backfill) state.timer = setTimeout(poll, delay);
    }

    function update() {
      renderClients();
      renderList();
      renderFeedMsg();
      if (state.wanted !== null && state.bySeq.has(state.wanted)) {
        followBox.checked = state.follow = false;
        const seq = state.wanted;
        state.wanted = null;
        select(seq);
      } else if (state.follow || state.selected === null || !state.bySeq.has(state.selected)) selectNewest();
      else if (state.compare !== null && state.compare !== state.selected && !state.compareDrawn && state.bySeq.has(state.compare))
        renderSelected(); // the pinned plan (from the URL) arrived after the selected one
      renderHistory();
      if (state.firstRenderMs === null) {
        // Time from navigation start to the next frame after the first data was drawn.
        state.firstRenderMs = 0;
        const count = state.records.length;
        requestAnimationFrame(() => {
          state.firstRenderMs = performance.now();
          section.dataset.firstRenderMs = state.firstRenderMs.toFixed(0);
          section.dataset.firstRenderCount = String(count);
        });
      }
    }

    function renderFeedMsg() {
      const n = state.records.length;
      if (state.error && state.error.code === 'no_service') {
        message(feedMsg, 'error', state.error.message);
        toolbar.hidden = true;
      } else if (state.error) {
        message(feedMsg, 'error', state.error.message, n
          ? `Showing the ${n} response(s) loaded before; retrying every ${RETRY_MS / 1000} s.`
          : `Retrying every ${RETRY_MS / 1000} s.`);
      } else if (state.problems && state.problems.length) {
        message(feedMsg, 'warn', `The service reported ${state.problems.length} unreadable log line(s)`,
          state.problems.slice(0, 3).map((p) => `${p.file} at byte ${p.offset}: ${p.reason}`).join('; '));
      } else feedMsg.replaceChildren();
      if (n) {
        const first = state.records[0];
        const last = state.records[n - 1];
        counts.textContent = `${n} response(s) loaded, seq ${first.seq}–${last.seq}; newest ${fmt.time(last.time)}`;
      } else counts.textContent = state.error ? 'no responses loaded' : 'no responses logged yet';
      // With nothing loaded only the message is shown: empty panels read as a broken page.
      grid.classList.toggle('empty', n === 0);
      grid.hidden = n === 0 && !!state.error;
    }

    function renderClients() {
      const clients = [...new Set(state.records.map((r) => r.client_id))].sort();
      const have = [...clientSelect.options].map((o) => o.value);
      for (const c of clients)
        if (!have.includes(c)) clientSelect.append(el('option', { value: c }, c));
    }

    function renderList() {
      const recs = visibleRecords();
      if (!recs.length) {
        list.replaceChildren();
        return;
      }
      const rows = [];
      for (let k = recs.length - 1; k >= 0 && rows.length < LIST_ROWS; --k) {
        const s = D.logSummary(recs[k]);
        const cls = s.seq === state.selected ? ' class="selected"' : '';
        rows.push(`<tr data-seq="${s.seq}"${cls}><td>${s.seq}</td><td title="${escapeHtml(s.time)}">${escapeHtml(fmt.time(s.time, 0))}</td>` +
          `<td title="${escapeHtml(s.client)}">${escapeHtml(s.client)}</td><td>${escapeHtml(s.planner)}</td>` +
          `<td><span class="pill pill-${escapeHtml(s.status.replace(/[^a-z_]/g, ''))}">${escapeHtml(s.status)}</span></td>` +
          `<td class="num">${s.iterations ?? '–'}</td><td class="num">${fmt.num(s.solveMs, 1)}</td></tr>`);
      }
      list.innerHTML = '<table class="grid compact"><thead><tr><th>seq</th><th title="the time logged, UTC">UTC</th><th>client</th>' +
        '<th>planner</th><th>status</th><th class="num">iters</th><th class="num">solve ms</th></tr></thead><tbody>' + rows.join('') + '</tbody></table>' +
        (recs.length > LIST_ROWS ? `<p class="muted">${recs.length - LIST_ROWS} older response(s) not listed</p>` : '');
    }

    function selectNewest() {
      const recs = visibleRecords();
      if (recs.length) select(recs[recs.length - 1].seq);
      else select(null);
    }

    function select(seq) {
      state.selected = seq;
      for (const tr of list.querySelectorAll('tr.selected')) tr.classList.remove('selected');
      const tr = seq !== null ? list.querySelector(`tr[data-seq="${seq}"]`) : null;
      if (tr) {
        tr.classList.add('selected');
        scrollIntoList(tr);
      }
      renderSelected();
    }
    // Scrolls the list (only the list, never the page) so that the selected row is in view,
    // below the sticky header.
    function scrollIntoList(tr) {
      const head = list.querySelector('thead');
      const top = tr.offsetTop - (head ? head.offsetHeight : 0);
      const bottom = tr.offsetTop + tr.offsetHeight;
      if (top < list.scrollTop) list.scrollTop = top;
      else if (bottom > list.scrollTop + list.clientHeight) list.scrollTop = bottom - list.clientHeight;
    }

    function renderSelected() {
      const r = state.selected !== null ? state.bySeq.get(state.selected) : null;
      section.dataset.selectedSeq = r ? String(r.seq) : '';
      const title = section.querySelector('#live-title');
      if (!r) {
        title.textContent = 'Selected plan';
        // The page knows where it was served from: the command uses this service's address.
        const origin = Dash.ui.servedByService() ? root.location.origin : 'http://127.0.0.1:PORT';
        message(road, 'info', 'No plans logged yet.',
          `POST /v1/plan (or run a client: build/bin/drcmpc-client plan --http ${origin} config/requests/scenario1.json); this view refreshes every second.`);
        facts.replaceChildren();
        ladder.replaceChildren();
        scrubFacts.replaceChildren();
        risk.replaceChildren();
        steps.replaceChildren();
        return;
      }
      const view = D.planView(r.request, r.response);
      title.textContent = `Selected plan: seq ${r.seq}, ${view.planner || '?'} for ${r.client_id || '?'} at ${fmt.time(r.time)}`;
      const n = Math.max(view.plan.length - 1, 0);
      state.scrub = Math.min(state.scrub, n);
      scrubber.set(state.scrub, n);
      const pinned = state.compare !== null && state.compare !== r.seq ? state.bySeq.get(state.compare) : null;
      state.compareDrawn = !!pinned;
      pinBtn.textContent = state.compare === null ? 'pin to compare' : `unpin seq ${state.compare}`;
      Dash.ui.drawRoad(road, F.liveRoadSpec(view, state.scrub, pinned ? D.planView(pinned.request, pinned.response) : null,
        pinned ? `seq ${pinned.seq}, ${pinned.response.planner || '?'}` : ''), { maxHeight: 360 });
      scrubFacts.replaceChildren(Dash.ui.scrubFacts(view, state.scrub));
      renderFacts(view, r);
      ladder.replaceChildren(Dash.ui.attemptsTable(view, { id: 'live-attempts' }));
      writeUrl();
      if (view.risk && view.risk.length) Dash.ui.drawLine(risk, F.riskSpec(view), 230);
      else {
        message(risk, 'info', 'No DR bounds in this response.',
          view.planner === 'drcmpc' ? 'The response carries no risk array.' : `Only DRCMPC responses carry them; this one is ${view.planner || 'unknown'}.`);
      }
      renderSteps(view);
    }

    function renderFacts(view, r) {
      const rows = [
        ['status', statusPill(view.status)],
        ['message', view.message || '–'],
        ['planner', view.planner || '–'],
        ['model', view.model ? `${view.model.name} v${view.model.version}` : 'none'],
        ['iterations', view.iterations ?? '–'],
        ['solve time', view.solveMs !== null ? `${fmt.num(view.solveMs, 2)} ms` : '–'],
        ['solver status', view.solverStatus || '–'],
        ...(view.fallbackCause ? [['fallback cause', view.fallbackCause]] : []),
        ['final rung', D.finalRung(r.response) || '–'],
        ['warm started', view.warmStarted === null ? '–' : view.warmStarted ? 'yes' : 'no'],
        ['cost', fmt.sig(view.cost, 4)],
        ['request id', view.requestId || '–'],
        ['client', `${r.client_id || '–'} (${r.source || '?'})`],
        ['horizon', `${Math.max(view.plan.length - 1, 0)} steps; ${view.obstacles.length} obstacle(s)`],
        ['d_safe', `${view.dSafe} m² (circles of radius ${fmt.num(Math.sqrt(view.dSafe), 3)} m)${view.dSafeFromRequest ? '' : ', the planner default'}`],
      ];
      if (view.maxSlack !== null) rows.push(['max slack', `${fmt.sig(view.maxSlack)} m²`]);
      if (view.problems.length) rows.push(['problems', view.problems.join('; ')]);
      facts.replaceChildren(el('dl', { class: 'kv', id: 'live-facts-list' }, rows.flatMap(([k, v]) => [el('dt', {}, k), el('dd', { dataset: { key: k } }, v)])));
    }

    function renderSteps(view) {
      steps.replaceChildren(Dash.ui.stepsTable(view, { id: 'live-steps-table' }, state.scrub));
    }

    function renderHistory() {
      const recs = visibleRecords();
      if (!recs.length) return history.replaceChildren();
      Dash.ui.drawLine(history, F.historySpec(recs, state.selected), 220);
    }
    // A click on the history chart selects the response nearest in seq.
    history.addEventListener('click', (ev) => {
      const svg = history.querySelector('svg.chart');
      const recs = visibleRecords();
      if (!svg || !recs.length) return;
      const box = svg.getBoundingClientRect();
      const x0 = Number(svg.dataset.x0), x1 = Number(svg.dataset.x1);
      const seq = x0 + ((ev.clientX - box.left - Number(svg.dataset.left)) / Number(svg.dataset.plotWidth)) * (x1 - x0);
      let best = recs[0];
      for (const r of recs) if (Math.abs(r.seq - seq) < Math.abs(best.seq - seq)) best = r;
      followBox.checked = state.follow = false;
      select(best.seq);
      renderHistory();
    });

    return {
      start() {
        if (!state.timer) poll();
      },
      show() {
        state.visible = true;
        if (!state.timer) poll();
        Dash.ui.resizePlots(section);
      },
      hide() {
        state.visible = false;
      },
      // #live?seq=315&client=NAME&compare=SEQ
      applyParams(params) {
        const cmp = Number(params.get('compare'));
        if (params.get('compare') !== null && Number.isInteger(cmp)) state.compare = cmp;
        const c = params.get('client');
        if (c !== null && c !== state.client) {
          if (![...clientSelect.options].some((o) => o.value === c)) clientSelect.append(el('option', { value: c }, c));
          clientSelect.value = state.client = c;
          renderList();
        }
        const seq = Number(params.get('seq'));
        if (params.get('seq') !== null && Number.isInteger(seq) && seq !== state.selected) {
          followBox.checked = state.follow = false;
          if (state.bySeq.has(seq)) {
            select(seq);
            renderHistory();
          } else {
            // Selected when it arrives: with the newest pages, or asked for on its own when older.
            state.wanted = seq;
            if (Dash.ui.servedByService())
              api.get(`/v1/log?after=${Math.max(0, seq - 1)}&limit=1`).then((p) => {
                if (add(p.records || [])) update();
              }).catch(() => {});
          }
        }
      },
      state,
    };
  }

  (Dash.views = Dash.views || {}).live = { create };
})(typeof self !== 'undefined' ? self : this);
