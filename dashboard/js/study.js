// Study: a study's summary.json (and mmd.csv) opened in the browser (FileReader; no server):
// box plots of the minimum distance and the solve time by planner x behaviour x epsilon with the
// sqrt(d_safe) threshold, the violations table and the MMD table. window.Dash.views.study
(function (root) {
  'use strict';
  const Dash = root.Dash;
  const { el, message, fmt, plot, purge, table, numHeader } = Dash.ui;
  const D = Dash.data;
  const F = Dash.figures;

  function create(section) {
    // runFiles: runs/KEY.jsonl opened with the study (its folder), by key; runBase: the URL of a
    // served study's folder (the demo study), whose runs/KEY.jsonl playback fetches itself.
    // scenario: an id, '' for all scenarios, null until a summary is loaded (then the first one).
    const state = { summary: null, mmd: null, claims: null, scenario: null, stat: 'median', logScale: true, nsSweep: false,
      runFiles: new Map(), runBase: null };

    const fileInput = el('input', { id: 'study-files', type: 'file', accept: '.json,.csv,.md,.jsonl', multiple: true });
    const folderInput = el('input', { id: 'study-folder', type: 'file', webkitdirectory: true, multiple: true });
    const fileMsg = el('div', { id: 'study-msg' });
    const scenarioSelect = el('select', { id: 'study-scenario', 'aria-label': 'scenario' });
    const statSelect = el('select', { id: 'study-stat', 'aria-label': 'solve-time statistic' },
      ['median', 'p90', 'max'].map((s) => el('option', { value: s }, `solve time ${s} per run`)));
    const logBox = el('input', { id: 'study-log', type: 'checkbox', checked: true });
    const nsBox = el('input', { id: 'study-ns', type: 'checkbox' });
    const head = el('div', { id: 'study-head' });
    const distPlot = el('div', { id: 'study-distance', class: 'plot plot-box' });
    const timePlot = el('div', { id: 'study-time', class: 'plot plot-box' });
    const violations = el('div', { id: 'study-violations' });
    const failed = el('div', { id: 'study-failed' });
    const mmd = el('div', { id: 'study-mmd' });
    const rerun = el('div', { id: 'study-rerun' });
    const claims = el('div', { id: 'study-claims' });
    const dialPlot = el('div', { id: 'study-dial', class: 'plot plot-box' });
    const dialPanel = el('div', { class: 'panel', id: 'study-dial-panel', hidden: true },
      el('h3', {}, 'The ε dial: DRCMPC\'s minimum distance and fallback share against ε (click a point to play its run)'), dialPlot);

    const controls = el('div', { class: 'toolbar' }, el('label', {}, 'scenario ', scenarioSelect), statSelect,
      el('label', {}, logBox, ' log scale'), el('label', {}, nsBox, ' include the N_s sweep'));
    // The demo study that the run command writes beside the dashboard (scripts/run.sh: the smoke
    // study into dashboard/demo/study/, git-ignored). Shown only while the service's health says
    // it has one (dashboard.demo_study): a probe for it would be a 404 in every console.
    const demoButton = el('button', { id: 'study-demo', type: 'button', hidden: true },
      'load the demo study (scripts/run.sh)');
    const showDemoButton = (h) => {
      demoButton.hidden = !(h && h.dashboard && h.dashboard.demo_study === true);
    };
    showDemoButton(Dash.ui.serviceFacts());
    root.addEventListener('dash-health', (ev) => showDemoButton(ev.detail));
    section.append(
      el('div', { class: 'toolbar' },
        el('label', { class: 'file-label' }, 'open a study\'s summary.json, mmd.csv, report/report.md, runs/*.jsonl: ', fileInput),
        el('label', { class: 'file-label' }, 'or its folder: ', folderInput), demoButton),
      fileMsg, head, controls,
      el('div', { class: 'panel' }, el('h3', {}, 'Minimum distance per run (closest obstacle)'), distPlot),
      el('div', { class: 'panel' }, el('h3', { id: 'study-time-title' }, 'Solve time per run'), timePlot),
      dialPanel,
      el('div', { class: 'panel' }, el('h3', {}, 'Claims of the paper (the study\'s report: drcmpc report DIR, report/report.md)'), claims),
      el('div', { class: 'panel' }, el('h3', {}, 'Violations'), violations, rerun),
      el('div', { class: 'panel' }, el('h3', {}, 'MMD between behaviours (mmd.csv)'), mmd),
      failed,
    );
    controls.hidden = true;
    message(distPlot, 'info', 'No study loaded.', 'Open summary.json of a study directory (drcmpc study --config config/studies/smoke.json --out DIR), and its mmd.csv for the MMD table.');
    message(mmd, 'info', 'No MMD table loaded.', 'Open the study\'s mmd.csv (written once every run of the study is present).');
    message(claims, 'info', 'No report loaded.', 'drcmpc report DIR writes DIR/report/report.md with the claims table; open it here (or the study\'s folder).');

    async function openFiles(files) {
      const notes = [];
      const errors = [];
      let warned = false;
      for (const file of files) {
        const rel = file.webkitRelativePath || file.name;
        // A study folder: the run logs are kept for playback, the rows/ and other files skipped.
        if (/\.jsonl$/i.test(file.name)) {
          state.runFiles.set(file.name.replace(/\.jsonl$/i, ''), file);
          continue;
        }
        if (files.length > 3 && !/(^|\/)(summary\.json|mmd\.csv|report\.md)$/.test(rel)) continue;
        try {
          const text = await Dash.ui.readFile(file);
          if (/\.md$/i.test(file.name)) {
            state.claims = { rows: D.parseClaimsMarkdown(text, file.name), name: file.name };
            notes.push(`${file.name}: ${state.claims.rows.length} claim(s)`);
            continue;
          }
          const isCsv = /\.csv$/i.test(file.name) || (!/\.json$/i.test(file.name) && !text.trimStart().startsWith('{'));
          if (isCsv) {
            const t = D.parseMmdCsv(text, file.name);
            state.mmd = { ...t, name: file.name };
            warned ||= t.warnings.length > 0;
            notes.push(`${file.name}: ${t.rows.length} MMD row(s)${t.warnings.length ? ' (' + t.warnings.join('; ') + ')' : ''}`);
          } else {
            const s = D.parseStudySummary(text, file.name);
            state.summary = { ...s, name: file.name };
            warned ||= s.warnings.length > 0;
            notes.push(`${file.name}: study "${s.study}", ${s.rows.length} run(s)${s.failed.length ? `, ${s.failed.length} failed` : ''}${s.warnings.length ? ' (' + s.warnings.join('; ') + ')' : ''}`);
          }
        } catch (e) {
          errors.push(e.message);
        }
      }
      if (errors.length) message(fileMsg, 'error', errors.length === 1 ? 'Cannot read this file.' : 'Cannot read these files.', errors.join(' · '));
      else message(fileMsg, warned ? 'warn' : 'info', notes.join(' · '));
      if (errors.length && notes.length) fileMsg.append(Dash.ui.messageEl('info', notes.join(' · ')));
      if (state.runFiles.size) fileMsg.append(Dash.ui.messageEl('info', `${state.runFiles.size} run log(s) (runs/*.jsonl): click a run to play it.`));
      renderAll();
    }

    function filteredRows() {
      const s = state.summary;
      if (!s) return [];
      return s.rows.filter((r) => (state.nsSweep || !r.ns_sweep) && (!state.scenario || (r.scenario || r.scenario_label) === state.scenario));
    }

    function renderAll() {
      const s = state.summary;
      if (s) {
        const scenarios = D.scenariosOf(s.rows);
        if (state.scenario === null || (state.scenario !== '' && !scenarios.some((x) => x.id === state.scenario)))
          state.scenario = scenarios.length ? scenarios[0].id : '';
        scenarioSelect.replaceChildren(...scenarios.map((x) => el('option', { value: x.id, selected: x.id === state.scenario }, x.label)),
          el('option', { value: '', selected: state.scenario === '' }, 'all scenarios'));
        controls.hidden = false;
        head.replaceChildren(el('p', {}, `Study `, el('strong', {}, s.study), `: ${s.rows.length} run(s)`,
          s.failed.length ? `, ${s.failed.length} failed` : '', s.complete ? ', complete' : ', incomplete (some runs are missing; no MMD table yet)',
          `. Threshold √d_safe = ${fmt.num(Math.sqrt(s.dSafe), 3)} m.`));
      }
      renderPlots();
      renderViolations();
      renderFailed();
      renderMmd();
      renderClaims();
    }

    // Opens a run in Episode playback: its log opened with the study, or fetched from the served
    // study's folder (a link that can be shared: #playback?run=PATH).
    function openRun(key) {
      const file = state.runFiles.get(key);
      if (file) {
        root.location.hash = '#playback';
        Dash.app.views.playback.openFile(file);
        return true;
      }
      if (state.runBase) {
        root.location.hash = `#playback?run=${encodeURIComponent(`${state.runBase}runs/${key}.jsonl`)}&k=0`;
        return true;
      }
      message(fileMsg, 'info', `To play ${key}, open its log too: the study folder, or ${key}.jsonl from its runs/ folder.`);
      return false;
    }
    const onPointClick = (div) => {
      if (div.__clicks) return;
      div.__clicks = true;
      div.on('plotly_click', (ev) => {
        const p = ev && ev.points && ev.points[0];
        const key = p && (p.customdata || p.text);
        if (key) openRun(String(key));
      });
    };

    function renderClaims() {
      const c = state.claims;
      if (!c) return;
      const cls = (v) => (/^holds/.test(v) ? 'ok' : /does not hold/.test(v) ? 'bad' : 'muted');
      claims.replaceChildren(table(['claim', 'statement', 'evidence (measured)', 'verdict'], c.rows.map((r) => [r.id, r.statement,
        el('td', { class: 'evidence' }, r.evidence), el('td', { class: cls(r.verdict) }, r.verdict)]), { id: 'study-claims-table', class: 'grid wrap' }));
    }

    function renderDial(rows, thr) {
      const dial = D.epsilonDial(rows);
      dialPanel.hidden = !dial;
      if (!dial) return purge(dialPlot);
      plot(dialPlot, F.dialFigure(dial, thr)).then(() => dialPlot.on && onPointClick(dialPlot));
    }

    function renderPlots() {
      const s = state.summary;
      if (!s) return;
      // With all scenarios the categories are per scenario, so that I and II are not pooled.
      const rows = filteredRows().map((r) => ({ ...r, __setting: settingLabel(r) }));
      if (!rows.length) {
        message(distPlot, 'info', 'No runs for this choice.');
        message(timePlot, 'info', 'No runs for this choice.');
        return;
      }
      const axes = D.studyAxes(rows, !state.scenario);
      const thr = Math.sqrt(s.dSafe);
      plot(distPlot, F.studyBoxFigure(rows, axes, (r) => r.min_distance_any_m, 'min distance [m]',
        { value: thr, label: `√d_safe = ${thr.toFixed(3)} m` })).then(() => distPlot.on && onPointClick(distPlot));
      renderDial(rows, thr);
      const fig = F.studyBoxFigure(rows, axes, (r) => r.solve_ms[state.stat], `solve time ${state.stat} [ms]`);
      if (state.logScale) {
        fig.layout.yaxis.type = 'log';
        fig.layout.yaxis.tickvals = [0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000];
        delete fig.layout.yaxis.rangemode;
      }
      section.querySelector('#study-time-title').textContent = `Solve time per run (${state.stat} over the run's steps)`;
      plot(timePlot, fig).then(() => timePlot.on && onPointClick(timePlot));
    }

    const settingLabel = (r) => D.settingOf(r, !state.scenario).label;

    function renderViolations() {
      if (!state.summary) return violations.replaceChildren();
      const groups = D.violationTable(filteredRows());
      const body = groups.map((g) => [g.scenario, g.setting, g.behavior, g.runs,
        el('td', { class: g.violations ? 'num bad' : 'num' }, `${g.violations} (${(100 * g.rate).toFixed(0)} %)`),
        el('td', { class: 'num' }, fmt.num(g.minDistance, 3)), el('td', { class: 'num' }, fmt.num(g.medianDistance, 3))]).map((c) => c.map((x, k) => (k === 3 ? el('td', { class: 'num' }, x) : x)));
      const parts = [table(['scenario', 'planner', 'behaviour', numHeader('runs'), numHeader('violations'), numHeader('min distance [m]'), numHeader('median min distance [m]')],
        body, { id: 'study-violations-table' })];
      const runs = groups.flatMap((g) => g.violating);
      if (runs.length) {
        parts.push(el('h4', {}, `Runs with a violation (${runs.length}; click one for the command that re-runs it)`));
        parts.push(table(['run', numHeader('seed'), numHeader('min distance [m]'), 'first violation [s]'], runs.slice(0, 200).map((r) => ({
          attrs: { class: 'clickable', 'data-key': r.key || '' },
          // The seed as the file has it: 64-bit, kept as its digits (Dash.data.parseJsonExact).
          cells: [el('td', { class: 'run-key' }, el('a', { href: '#', class: 'open-run', 'data-key': r.key || '', title: 'play this run in Episode playback' }, r.key || '–')),
            el('td', { class: 'num seed' }, String(r.seed ?? '–')), el('td', { class: 'num' }, fmt.num(r.min_distance_any_m, 3)),
            Object.entries(r.first_violation_t_s || {}).filter(([, t]) => t !== null).map(([id, t]) => `${id}: ${fmt.num(t, 2)}`).join(', ') || '–'],
        })), { id: 'study-violating-runs' }));
      } else parts.push(el('p', { class: 'muted' }, 'No run broke the safety distance.'));
      violations.replaceChildren(...parts);
      rerun.replaceChildren();
    }

    function showRerun(key) {
      const r = state.summary && state.summary.rows.concat(state.summary.failed).find((x) => x.key === key);
      if (!r) return rerun.replaceChildren();
      for (const tr of violations.querySelectorAll('tr[data-key]')) tr.classList.toggle('selected', tr.dataset.key === key);
      rerun.replaceChildren(el('h4', {}, `Re-run ${key} (seed ${String(r.seed)})`),
        el('pre', { class: 'command', id: 'study-rerun-command' }, D.studyRerunCommand(key, state.summary.study)),
        el('p', { class: 'muted' }, 'STUDY_DIR is the folder of this summary.json. Without its row the study (which resumes) runs this run ' +
          'again, from the same seed, and rewrites its log runs/' + key + '.jsonl, which Episode playback opens.'));
    }
    violations.addEventListener('click', (ev) => {
      const a = ev.target.closest('a.open-run');
      if (a) {
        ev.preventDefault();
        openRun(a.dataset.key);
        return;
      }
      const tr = ev.target.closest('tr[data-key]');
      if (tr) showRerun(tr.dataset.key);
    });

    function renderFailed() {
      const s = state.summary;
      if (!s || !s.failed.length) return failed.replaceChildren();
      failed.replaceChildren(el('div', { class: 'panel' }, el('h3', {}, `Failed runs (${s.failed.length})`),
        table(['run', 'error'], s.failed.map((r) => [r.key || '–', r.error || '–']))));
    }

    function renderMmd() {
      const m = state.mmd;
      if (!m) return;
      if (!m.rows.length) return message(mmd, 'info', `${m.name} has no rows.`);
      const body = m.rows.map((r) => [r.scenario_label || r.scenario, r.behavior_a, r.behavior_b, el('td', { class: 'num' }, r.n_a), el('td', { class: 'num' }, r.n_b),
        el('td', { class: 'num' }, fmt.sig(r.length_scale)), el('td', { class: 'num' }, fmt.sig(r.mmd2_biased)),
        el('td', { class: 'num' }, fmt.sig(r.mmd_biased)), el('td', { class: 'num' }, fmt.sig(r.mmd2_unbiased)), r.planners || '–']);
      mmd.replaceChildren(table(['scenario', 'behaviour a', 'behaviour b', numHeader('n a'), numHeader('n b'), numHeader('length scale'), numHeader('MMD² (biased)'),
        numHeader('MMD (biased)'), numHeader('MMD² (unbiased)'), 'planners'], body, { id: 'study-mmd-table' }),
        el('p', { class: 'muted' }, 'Behaviour a\'s half A (even runs) against behaviour b\'s half B (odd runs); a behaviour against itself is the noise floor.'));
    }

    async function loadDemoStudy() {
      const files = [];
      for (const name of ['summary.json', 'mmd.csv', 'report/report.md']) {
        let res;
        try {
          res = await fetch(`demo/study/${name}`, { cache: 'no-store' });
        } catch (e) {
          return message(fileMsg, 'error', 'The service does not answer.', e.message);
        }
        if (res.ok) files.push(new File([await res.text()], name.split('/').pop()));
        else if (name === 'summary.json')
          return message(fileMsg, 'info', 'This service serves no demo study.',
            'scripts/run.sh writes one (the smoke study) to dashboard/demo/study/; or open a study\'s files above.');
      }
      state.runBase = 'demo/study/';
      state.demo = true;
      await openFiles(files);
      if (state.wantedScenario !== undefined) {
        state.scenario = state.wantedScenario;
        delete state.wantedScenario;
        renderAll();
      }
      writeUrl();
    }
    // The URL: the demo study (files opened from disk cannot be reopened by a link) and the scenario.
    function writeUrl() {
      if (Dash.app && state.visible) Dash.app.setParams('study', state.demo ? { demo: 1, scenario: state.scenario || 'all' } : {});
    }

    demoButton.addEventListener('click', loadDemoStudy);
    const fromDisk = () => {
      state.demo = false;
      state.runBase = null;
      writeUrl();
    };
    fileInput.addEventListener('change', () => {
      if (!fileInput.files.length) return;
      fromDisk();
      openFiles([...fileInput.files]);
    });
    folderInput.addEventListener('change', () => {
      if (!folderInput.files.length) return;
      state.runFiles.clear();
      fromDisk();
      openFiles([...folderInput.files]);
    });
    scenarioSelect.addEventListener('change', () => { state.scenario = scenarioSelect.value; renderPlots(); renderViolations(); writeUrl(); });
    statSelect.addEventListener('change', () => { state.stat = statSelect.value; renderPlots(); });
    logBox.addEventListener('change', () => { state.logScale = logBox.checked; renderPlots(); });
    nsBox.addEventListener('change', () => { state.nsSweep = nsBox.checked; renderPlots(); renderViolations(); });

    return {
      show() {
        state.visible = true;
        Dash.ui.resizePlots(section);
      },
      hide() {
        state.visible = false;
      },
      // #study?demo=1&scenario=ID (or all)
      applyParams(params) {
        const sc = params.get('scenario');
        if (params.get('demo') === '1' && !state.demo) {
          if (sc !== null) state.wantedScenario = sc === 'all' ? '' : sc;
          loadDemoStudy();
        } else if (state.demo && sc !== null && (sc === 'all' ? '' : sc) !== state.scenario) {
          state.scenario = sc === 'all' ? '' : sc;
          renderAll();
        }
      },
      state,
      openFiles,
    };
  }

  (Dash.views = Dash.views || {}).study = { create };
})(typeof self !== 'undefined' ? self : this);
