// Episode playback: a client session from the service log, or an episode file opened in the
// browser (FileReader; no server needed). A time slider and a play button; the actual paths so
// far, and the plan and predictions made at that time. window.Dash.views.playback
(function (root) {
  'use strict';
  const Dash = root.Dash;
  const { el, message, fmt, api, statusPill } = Dash.ui;
  const D = Dash.data;
  const F = Dash.figures;

  const MAX_LOG_RECORDS = 20000;

  function create(section) {
    const state = { episodes: [], serviceEpisodes: [], fileEpisodes: [], current: null, k: 0, playing: false, timer: null,
      speed: 1, whole: false, loadedService: false, scrub: 1, compare: null, wanted: null, run: null };

    const sessionSelect = el('select', { id: 'pb-session', 'aria-label': 'episode' }, el('option', { value: '' }, '(none loaded)'));
    const reloadBtn = el('button', { id: 'pb-reload', type: 'button' }, 'Load sessions from the service log');
    const fileInput = el('input', { id: 'pb-file', type: 'file', accept: '.jsonl,.ndjson,.json,.txt' });
    const sourceMsg = el('div', { id: 'pb-source-msg' });
    const playBtn = el('button', { id: 'pb-play', type: 'button', disabled: true }, '▶ Play');
    const slider = el('input', { id: 'pb-slider', type: 'range', min: 0, max: 0, value: 0, step: 1, disabled: true, 'aria-label': 'time step' });
    const stepLabel = el('span', { id: 'pb-step', class: 'step-label' }, 'no episode');
    const speedSelect = el('select', { id: 'pb-speed', 'aria-label': 'speed' },
      ['0.25', '0.5', '1', '2', '4'].map((s) => el('option', { value: s, selected: s === '1' }, `${s}×`)));
    const wholeBox = el('input', { id: 'pb-whole', type: 'checkbox' });
    // Simulated time (k dt) by default where the steps are consecutive; the log's wall-clock
    // time of a service session is the other choice.
    const timeSelect = el('select', { id: 'pb-time', 'aria-label': 'time axis', disabled: true },
      el('option', { value: 'sim' }, 'simulated time (k·dt)'), el('option', { value: 'wall' }, 'log time (wall clock)'));
    const rerun = el('div', { id: 'pb-rerun' });
    const road = el('div', { id: 'pb-road', class: 'plot' });
    const series = el('div', { id: 'pb-series', class: 'plot' });
    const solve = el('div', { id: 'pb-solve', class: 'plot' });
    const facts = el('div', { id: 'pb-facts', class: 'facts' });
    const summary = el('div', { id: 'pb-summary' });
    const ladder = el('div', { id: 'pb-ladder' });
    const compareSelect = el('select', { id: 'pb-compare', 'aria-label': 'compare with' }, el('option', { value: '' }, '(nothing)'));
    const scrubFacts = el('div', { id: 'pb-scrub-facts' });
    const scrubber = Dash.ui.horizonScrubber('pb-scrub', (i) => {
      state.scrub = i;
      render();
    });
    const downloads = Dash.ui.planDownloads('pb', () => {
      const f = state.current && state.current.frames[state.k];
      return f ? { name: `step-${f.k}`, record: { k: f.k, t_s: f.t, seq: f.seq, request: f.request, response: f.response },
        request: f.request, response: f.response } : null;
    });

    section.append(
      el('div', { class: 'toolbar' },
        el('label', {}, 'episode ', sessionSelect), reloadBtn,
        el('label', { class: 'file-label' }, 'or open an episode log (.jsonl): ', fileInput)),
      sourceMsg,
      el('div', { class: 'toolbar player' }, playBtn, slider, stepLabel, el('label', {}, 'speed ', speedSelect),
        el('label', {}, 'time ', timeSelect), el('label', {}, wholeBox, ' whole episode'),
        el('label', { title: 'another episode drawn over this one at the same time (one time cursor)' }, 'compare with ', compareSelect)),
      el('div', { class: 'panel' }, el('div', { class: 'panel-head' }, el('h3', {}, 'Road: paths so far, the plan and predictions at this step'),
        downloads), road,
        el('div', { class: 'scrub-row' }, scrubber.box, scrubFacts)),
      el('div', { class: 'live-lower' },
        el('div', { class: 'panel' }, el('h3', {}, 'This step'), facts, el('h4', {}, 'Solve ladder (response.attempts)'), ladder),
        el('div', { class: 'panel' }, el('h3', {}, 'Distance to each obstacle'), series, el('h3', {}, 'Solve time per step'), solve)),
      el('div', { class: 'panel' }, el('h3', {}, 'Episode summary'), summary, rerun),
    );
    message(road, 'info', 'No episode loaded.', 'Choose a client session of the service log, or open an episode log file (drcmpc simulate --out FILE, a study\'s runs/*.jsonl, or a service log file drcmpc-log.*.jsonl).');

    function setEpisodes() {
      state.episodes = state.fileEpisodes.concat(state.serviceEpisodes);
      const prev = state.current;
      sessionSelect.replaceChildren();
      if (!state.episodes.length) sessionSelect.append(el('option', { value: '' }, '(none loaded)'));
      state.episodes.forEach((e, n) => sessionSelect.append(el('option', { value: String(n), 'data-key': D.episodeKey(e) }, e.label)));
      compareSelect.replaceChildren(el('option', { value: '' }, '(nothing)'),
        ...state.episodes.map((e, n) => el('option', { value: String(n), 'data-key': D.episodeKey(e) }, e.label)));
      if (state.compare && state.episodes.includes(state.compare)) compareSelect.value = String(state.episodes.indexOf(state.compare));
      else state.compare = null;
      // An episode asked for by the URL (session=KEY&k=K), once it is loaded.
      const w = state.wanted;
      const wantedAt = w ? state.episodes.findIndex((e) => D.episodeKey(e) === w.session) : -1;
      if (wantedAt >= 0) {
        state.wanted = null;
        if (w.compare) {
          const c = state.episodes.findIndex((e) => D.episodeKey(e) === w.compare);
          if (c >= 0) [state.compare, compareSelect.value] = [state.episodes[c], String(c)];
        }
        choose(wantedAt, w.k);
        return;
      }
      const keep = prev ? state.episodes.indexOf(prev) : -1;
      if (keep >= 0) sessionSelect.value = String(keep);
      else if (state.episodes.length) choose(0);
    }
    // The URL: the episode, the step and the compared episode (and a served run file by its path).
    function writeUrl() {
      if (!Dash.app || !state.visible || !state.current) return;
      Dash.app.setParams('playback', { run: state.current.runUrl || null, session: D.episodeKey(state.current), k: state.k,
        compare: state.compare ? D.episodeKey(state.compare) : null });
    }

    async function loadService() {
      reloadBtn.disabled = true;
      message(sourceMsg, 'info', 'Reading the service log…');
      try {
        const records = [];
        let after = 0;
        for (;;) {
          const p = await api.get(`/v1/log?after=${after}&limit=1000`);
          records.push(...(p.records || []));
          // A page may stop short of the limit at the service's byte cap (log.max_page_bytes): the
          // log is read to its end when next_after reaches last_seq.
          if (!p.records || !p.records.length || records.length >= MAX_LOG_RECORDS) break;
          after = p.next_after;
          if (typeof p.last_seq === 'number' && after >= p.last_seq) break;
        }
        const sessions = D.sessionsFromLog(records);
        // Newest sessions first.
        sessions.sort((a, b) => b.frames[b.frames.length - 1].seq - a.frames[a.frames.length - 1].seq);
        state.serviceEpisodes = sessions;
        state.loadedService = true;
        if (!sessions.length) message(sourceMsg, 'info', 'The service log has no plans yet.', 'Open an episode log file instead, or come back once a client has planned.');
        else message(sourceMsg, 'info', `${sessions.length} client session(s) in the service log (${records.length} plans${records.length >= MAX_LOG_RECORDS ? ', the oldest ' + MAX_LOG_RECORDS + ' only' : ''}).`);
        setEpisodes();
      } catch (e) {
        message(sourceMsg, 'error', 'Cannot read the service log.', `${e.message} Episode files can still be opened.`);
      } finally {
        reloadBtn.disabled = false;
      }
    }

    async function openFile(file, runUrl = null) {
      try {
        const text = await Dash.ui.readFile(file);
        const { episodes, warnings } = D.episodesFromFile(text, file.name);
        for (const e of episodes) e.runUrl = runUrl;
        state.fileEpisodes = episodes;
        const note = `${file.name}: ${episodes.length} episode(s)`;
        if (warnings.length) message(sourceMsg, 'warn', `${note}, with problems:`, warnings.join('; '));
        else message(sourceMsg, 'info', note);
        state.current = null;
        const wanted = state.wanted;
        setEpisodes();
        if (!wanted || state.wanted) choose(0, wanted && wanted.k);
        state.wanted = null;
      } catch (e) {
        message(sourceMsg, 'error', `Cannot play ${file.name}.`, e.message);
      }
    }
    // A run log the service serves (the demo study's runs/KEY.jsonl): #playback?run=PATH.
    async function openRunUrl(url, k = null) {
      state.run = url;
      message(sourceMsg, 'info', `Reading ${url}…`);
      let res;
      try {
        res = await fetch(url, { cache: 'no-store' });
      } catch (e) {
        return message(sourceMsg, 'error', `Cannot read ${url}.`, e.message);
      }
      if (!res.ok) return message(sourceMsg, 'error', `Cannot read ${url}: HTTP ${res.status}.`);
      state.wanted = { session: null, k };
      await openFile(new File([await res.text()], url.split('/').pop()), url);
    }

    function choose(n, k = null) {
      stop();
      const ep = state.episodes[n];
      if (!ep) return;
      sessionSelect.value = String(n);
      state.current = ep;
      slider.max = String(ep.frames.length - 1);
      slider.disabled = ep.frames.length < 2;
      playBtn.disabled = ep.frames.length < 2;
      state.k = Number.isInteger(k) ? Math.max(0, Math.min(ep.frames.length - 1, k)) : 0;
      slider.value = String(state.k);
      D.setTimeBase(ep, 'sim');
      if (state.compare) D.setTimeBase(state.compare, 'sim');
      timeSelect.value = ep.timeBase;
      timeSelect.disabled = ep.timeBases.length < 2;
      for (const o of timeSelect.options) o.disabled = !ep.timeBases.includes(o.value);
      renderSummary();
      render();
    }

    function render() {
      const ep = state.current;
      if (!ep) return;
      const k = Math.min(state.k, ep.frames.length - 1);
      const f = ep.frames[k];
      const view = f.response || f.request ? D.planView(f.request, f.response) : D.planView({}, {});
      const horizon = Math.max(view.plan.length - 1, 0);
      state.scrub = Math.min(state.scrub, horizon);
      scrubber.set(state.scrub, horizon);
      // Compare: the other episode's frame nearest in time (one time cursor for both).
      const cmp = state.compare && state.compare !== ep && state.compare.frames.length
        ? { ep: state.compare, k: D.nearestFrame(state.compare, f.t), name: state.compare.label } : null;
      stepLabel.textContent = `step ${f.k} (${k + 1} of ${ep.frames.length}) · t = ${fmt.num(f.t, 2)} s` +
        (ep.timeBase === 'wall' ? ' after the first plan (log time)' : ' (simulated)');
      section.dataset.step = String(k);
      Dash.ui.drawRoad(road, F.playbackRoadSpec(ep, k, view, { whole: state.whole, scrub: f.response ? state.scrub : null, compare: cmp }), { maxHeight: 360 });
      Dash.ui.drawLine(series, F.distanceSpec(ep, k, cmp), 200);
      Dash.ui.drawLine(solve, F.solveSpec(ep, k, cmp), 170);
      section.dataset.compareStep = cmp ? String(cmp.k) : '';
      scrubFacts.replaceChildren(f.response ? Dash.ui.scrubFacts(view, state.scrub) : '');
      ladder.replaceChildren(f.response ? Dash.ui.attemptsTable(view, { id: 'pb-attempts' }) : '');
      writeUrl();
      const rows = [
        ['status', f.response ? statusPill(view.status) : 'no plan in this record'],
        ['planner', view.planner || (ep.header && ep.header.planner) || '–'],
        ['iterations', view.iterations ?? '–'],
        ['solve time', view.solveMs !== null ? `${fmt.num(view.solveMs, 2)} ms` : '–'],
        ...(f.response ? [['final rung', D.finalRung(f.response) || '–']] : []),
        ...(view.fallbackCause ? [['fallback cause', view.fallbackCause]] : []),
        ['ego', f.ego ? `(${fmt.num(f.ego[0])}, ${fmt.num(f.ego[1])}) at ${fmt.num(f.ego[3])} m/s` : '–'],
      ];
      for (const id of ep.obstacleIds) {
        const o = f.obstacles[id];
        const d = o && f.ego ? Math.hypot(f.ego[0] - o[0], f.ego[1] - o[1]) : null;
        const pred = view.obstacles.find((x) => x.id === id);
        rows.push([el('span', { title: id }, D.shortLabels([id])[0]), o ? `(${fmt.num(o[0])}, ${fmt.num(o[1])}), distance ${fmt.num(d, 3)} m${pred ? ', predicted by ' + pred.predictorLabel : ''}` : '–']);
      }
      if (f.seq !== undefined) rows.push(['log seq', f.seq]);
      if (view.message) rows.push(['message', view.message]);
      facts.replaceChildren(el('dl', { class: 'kv' }, rows.flatMap(([a, b]) => [el('dt', {}, a), el('dd', {}, b)])),
        f.response ? el('h4', {}, 'The plan made at this step') : null,
        f.response ? Dash.ui.stepsTable(view, { id: 'pb-steps-table' }, state.scrub) : null);
    }

    function renderSummary() {
      const ep = state.current;
      const s = ep && ep.summary;
      if (!ep) return summary.replaceChildren();
      const h = ep.header;
      const lines = [];
      if (h) lines.push(['episode', `${h.scenario || '?'}, planner ${h.planner || '?'}, behaviours ${(h.behaviors || []).join(', ') || '–'}, ε ${h.epsilon ?? 'default'}, seed ${h.seed ?? '–'}, model ${h.model ? h.model.name + ' v' + h.model.version : 'none'}`]);
      else lines.push(['session', `${ep.client}: ${ep.frames.length} plan(s) from the service log (positions are what the client sent)`]);
      lines.push(['d_safe', `${ep.dSafe} m² (threshold ${fmt.num(Math.sqrt(ep.dSafe), 3)} m)`]);
      // From the frames themselves (and the summary's final states when the file has them), so
      // that a session (no summary record) has them too.
      const md = D.episodeMinDistances(ep);
      const where = s && s.final_states ? 'frames and final state' : 'frames';
      lines.push([`min distance (${where})`, el('span', { id: 'pb-min-distance' }, md.perObstacle.map((o) =>
        `${D.shortLabels([o.id])[0]}: ${fmt.num(o.min, 3)} m at t = ${fmt.num(o.t, 2)} s${o.atFinal ? ' (the final state)' : ''}`).join(', ') || '–')]);
      lines.push([`violation (${where})`, el('span', { id: 'pb-violation', class: md.violation ? 'bad' : '' }, md.violation ? `yes: below √d_safe = ${fmt.num(md.threshold, 3)} m` : 'no')]);
      if (ep.source === 'service')
        lines.push(['time', ep.timeBases.includes('sim')
          ? `simulated, k·${ep.dt} s (the request ids number consecutive steps, or each plan starts where the last one's first step ended); the log's wall-clock time is the other choice`
          : 'the log\'s wall-clock time (the steps are not consecutive)']);
      if (s) {
        const md = s.min_distance_m || {};
        lines.push(['min distance', Object.entries(md).map(([id, d]) => `${id}: ${fmt.num(d, 3)} m`).join(', ') || '–']);
        lines.push(['violation', s.violation ? 'yes' : 'no']);
        lines.push(['statuses', Object.entries(s.statuses || {}).map(([k, v]) => `${k} ${v}`).join(', ')]);
        if (s.solve_ms) lines.push(['solve time', `median ${fmt.num(s.solve_ms.median, 1)} ms, p90 ${fmt.num(s.solve_ms.p90, 1)} ms, max ${fmt.num(s.solve_ms.max, 1)} ms`]);
      } else if (ep.source === 'file') lines.push(['summary', 'no summary record (the episode did not finish?)']);
      summary.replaceChildren(el('dl', { class: 'kv' }, lines.flatMap(([a, b]) => [el('dt', {}, a), el('dd', {}, b)])));
      const cmd = h ? D.episodeRerunCommand(h, ep.fileName) : null;
      rerun.replaceChildren(...(cmd
        ? [el('h4', {}, 'Run this episode again'), el('pre', { class: 'command', id: 'pb-rerun-command' }, cmd),
          el('p', { class: 'muted' }, /drcmpc study/.test(cmd)
            ? 'A study\'s run (its seed uses all 64 bits): STUDY_DIR is the study\'s folder, --config its configuration.'
            : 'From the header: same scenario, planner, behaviour, radius, seed, steps and model (the planner configuration is config/planner.json unless --config says otherwise).')]
        : []));
    }

    function setStep(k) {
      const ep = state.current;
      if (!ep) return;
      state.k = Math.max(0, Math.min(ep.frames.length - 1, k));
      slider.value = String(state.k);
      render();
    }
    function togglePlay() {
      if (state.playing) return stop();
      const ep = state.current;
      if (!ep || ep.frames.length < 2) return;
      if (state.k >= ep.frames.length - 1) setStep(0);
      state.playing = true;
      playBtn.textContent = '❚❚ Pause';
      section.dataset.playing = '1';
      state.timer = setTimeout(tick, 50);
    }

    function stop() {
      state.playing = false;
      section.dataset.playing = '';
      clearTimeout(state.timer);
      state.timer = null;
      playBtn.textContent = '▶ Play';
    }
    function tick() {
      const ep = state.current;
      if (!state.playing || !ep) return;
      if (state.k >= ep.frames.length - 1) return stop();
      const dt = ep.frames[state.k + 1].t - ep.frames[state.k].t;
      setStep(state.k + 1);
      const wait = Math.min(1000, Math.max(20, ((Number.isFinite(dt) && dt > 0 ? dt : ep.dt) * 1000) / state.speed));
      state.timer = setTimeout(tick, wait);
    }

    playBtn.addEventListener('click', togglePlay);
    // Space plays and pauses (as in a video player), unless a control that takes Space has focus.
    root.addEventListener('keydown', (ev) => {
      if (!state.visible || ev.key !== ' ' || ev.ctrlKey || ev.metaKey || ev.altKey) return;
      const t = ev.target;
      if (t && t.closest && t.closest('button, select, textarea, input:not([type="range"]), a[href]')) return;
      ev.preventDefault();
      togglePlay();
    });
    // A click on the distance (or solve-time) chart seeks to the step nearest in time.
    for (const chart of [series, solve])
      chart.addEventListener('click', (ev) => {
        const svg = chart.querySelector('svg.chart');
        const ep = state.current;
        if (!svg || !ep) return;
        const box = svg.getBoundingClientRect();
        const unit = svg.viewBox.baseVal.width / box.width;
        const x0 = Number(svg.dataset.x0), x1 = Number(svg.dataset.x1);
        const t = x0 + (((ev.clientX - box.left) * unit - Number(svg.dataset.left)) / Number(svg.dataset.plotWidth)) * (x1 - x0);
        stop();
        setStep(D.nearestFrame(ep, t));
      });
    compareSelect.addEventListener('change', () => {
      state.compare = compareSelect.value === '' ? null : state.episodes[Number(compareSelect.value)];
      if (state.compare) D.setTimeBase(state.compare, state.current ? state.current.timeBase : 'sim');
      render();
    });
    slider.addEventListener('input', () => {
      stop();
      setStep(Number(slider.value));
    });
    speedSelect.addEventListener('change', () => (state.speed = Number(speedSelect.value)));
    timeSelect.addEventListener('change', () => {
      if (!state.current) return;
      D.setTimeBase(state.current, timeSelect.value);
      if (state.compare) D.setTimeBase(state.compare, timeSelect.value);
      render();
    });
    wholeBox.addEventListener('change', () => {
      state.whole = wholeBox.checked;
      render();
    });
    sessionSelect.addEventListener('change', () => sessionSelect.value !== '' && choose(Number(sessionSelect.value)));
    reloadBtn.addEventListener('click', loadService);
    fileInput.addEventListener('change', () => fileInput.files[0] && openFile(fileInput.files[0]));

    return {
      show() {
        state.visible = true;
        if (!state.loadedService && Dash.ui.servedByService()) loadService();
        else if (!Dash.ui.servedByService()) {
          reloadBtn.disabled = true;
          message(sourceMsg, 'info', 'Opened from a file: no service log to read.', 'Open an episode log file (.jsonl) above.');
        }
        Dash.ui.resizePlots(section);
      },
      hide() {
        state.visible = false;
        stop();
      },
      // #playback?session=KEY&k=20 (KEY: CLIENT@FIRST_SEQ of a service session, FILE#N of a file's
      // episode), &compare=KEY, or run=PATH for a run log the service serves.
      applyParams(params) {
        const k = params.get('k') !== null && Number.isInteger(Number(params.get('k'))) ? Number(params.get('k')) : null;
        const run = params.get('run');
        const session = params.get('session');
        if (run && run !== state.run) return void openRunUrl(run, k);
        if (!session) return;
        const at = state.episodes.findIndex((e) => D.episodeKey(e) === session);
        if (at >= 0 && state.episodes[at] !== state.current) choose(at, k);
        else if (at >= 0 && k !== null && k !== state.k) setStep(k);
        else if (at < 0) state.wanted = { session, k, compare: params.get('compare') };
      },
      openFile,
      openRunUrl,
      state,
    };
  }

  (Dash.views = Dash.views || {}).playback = { create };
})(typeof self !== 'undefined' ? self : this);
