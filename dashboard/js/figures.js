// What the views draw, as data: road and line-chart specs for dashboard/js/svg.js, and Plotly
// figures for the study's box plots and the models' chart. No DOM. Series roles:
//   ego-plan         the planned ego trajectory, N+1 points (response.states)
//   ego-now          the ego at the request (playback: at that step)
//   ego-path         playback: the ego's path so far
//   obstacle-now     an obstacle at the request (playback: at that step)
//   prediction       an obstacle's predicted trajectory, N points (response.obstacles[].predicted)
//   obstacle-path    playback: an obstacle's path so far
//   risk, risk-vacuous, distance, solve-ms, history, study-box, model-error, model-epsilon
(function (root, factory) {
  const api = factory();
  if (typeof module === 'object' && module.exports) module.exports = api;
  else (root.Dash = root.Dash || {}).figures = api;
})(typeof self !== 'undefined' ? self : this, function () {
  'use strict';

  // The road of the scenarios (docs/scenarios.md): two lanes, y in [0, 2] [m].
  const ROAD = { yMin: 0, yMax: 2, laneCentres: [0.5, 1.5], divider: 1 };
  const EGO_COLOR = '#1f5fbf';
  const EGO_PATH_COLOR = '#8fb3ea';
  // Obstacle colours, told apart from each other and from the ego's blue (the first four at least
  // 90 apart in RGB; red and orange were obstacles 1 and 4 before, hard to tell apart).
  const OBSTACLE_COLORS = ['#d9480f', '#2b8a3e', '#ae3ec9', '#f59f00', '#0b7285', '#862e9c'];
  const obstacleColor = (k) => OBSTACLE_COLORS[k % OBSTACLE_COLORS.length];
  const PLANNER_COLORS = { nmpc: '#d9480f', cmpc: '#2b8a3e', drcmpc: '#1f5fbf' };
  // Solve-time markers: the colour says the final status, the shape the rung that produced the
  // plan (response.attempts; core/planner/solve_ladder.h).
  const STATUS_COLORS = { solved: '#2b8a3e', solved_soft: '#e67700', fallback: '#c92a2a', invalid: '#868e96' };
  const statusColor = (s) => STATUS_COLORS[s] || '#495057';
  const RUNG_MARKERS = { hard: 'circle', widened: 'square', soft: 'triangle', braking: 'triangle-down', unknown: 'circle-open' };
  const COMPARE_COLOR = '#343a40';
  const isNum = (v) => typeof v === 'number' && Number.isFinite(v);
  // data.js: the page's Dash.data, or required under node.
  const D = typeof module === 'object' && module.exports ? require('./data.js') : self.Dash.data;
  const xy = (p) => `(${p[0].toFixed(2)}, ${p[1].toFixed(2)})`;

  function extent(points) {
    let lo = Infinity;
    let hi = -Infinity;
    for (const p of points) {
      if (!p) continue;
      lo = Math.min(lo, p[0]);
      hi = Math.max(hi, p[0]);
    }
    return Number.isFinite(lo) ? [lo, hi] : [0, 20];
  }

  // Series and circles of one plan: the planned ego trajectory, the ego now, every obstacle now
  // and predicted, circles of radius sqrt(d_safe) around each obstacle (solid now, dotted where
  // predicted).
  function planLayers(view, scrub = null) {
    const series = [];
    const circles = [];
    const boxes = [];
    const r = Math.sqrt(view.dSafe);
    if (view.plan.length)
      series.push({
        role: 'ego-plan', label: `ego plan (${view.plan.length} points)`, color: EGO_COLOR, line: 'solid', marker: 'circle', halo: true,
        points: view.plan, tips: view.plan.map((p, i) => `ego plan step ${i}: ${xy(p)}`),
      });
    if (view.ego)
      series.push({ role: 'ego-now', label: 'ego now', color: EGO_COLOR, marker: 'triangle', markerSize: 14, points: [view.ego],
        tips: [`ego ${xy(view.ego)}, ${isNum(view.ego[3]) ? view.ego[3].toFixed(2) : '?'} m/s`] });
    view.obstacles.forEach((o, k) => {
      const color = obstacleColor(k);
      if (o.predicted.length) {
        series.push({
          role: 'prediction', obstacle: o.id, label: `${o.id} predicted: ${o.predictorLabel} (${o.predicted.length} points)`,
          color, line: o.predictor === 'constant_velocity' ? 'dot' : 'dash', marker: 'circle-open', points: o.predicted,
          tips: o.predicted.map((p, i) => `${o.id} predicted (${o.predictorLabel}) step ${i + 1}: ${xy(p)}`),
        });
        for (const p of o.predicted) circles.push({ c: p, r, color, dash: 'dot', opacity: 0.5 });
      }
      if (o.now) {
        series.push({ role: 'obstacle-now', obstacle: o.id, label: `${o.id} now`, color, marker: 'square', markerSize: 11, points: [o.now],
          tips: [`${o.id} ${xy(o.now)}, ${isNum(o.now[3]) ? o.now[3].toFixed(2) : '?'} m/s`] });
        circles.push({ c: o.now, r, color, dash: 'solid', opacity: 0.9 });
      }
    });
    if (isNum(scrub)) scrubLayers(view, scrub, r, series, circles, boxes);
    return { series, circles, boxes };
  }

  // The horizon scrubber's step i (0..N): the ego's planned x(i), each obstacle's prediction i
  // with its circle drawn bold, and, when the response carries them, that step's support of the
  // DR row (samples sized by their nominal weights, the reachable box and its cells).
  function scrubLayers(view, i, r, series, circles, boxes) {
    const p = view.plan[i];
    if (p)
      series.push({ role: 'scrub-ego', label: `ego x(${i})`, color: EGO_COLOR, marker: 'circle-open', markerSize: 16, points: [p],
        tips: [`ego plan step ${i}: ${xy(p)}`] });
    if (i < 1) return;
    view.obstacles.forEach((o, k) => {
      const color = obstacleColor(k);
      const q = o.predicted[i - 1];
      if (!q) return;
      series.push({ role: 'scrub-prediction', obstacle: o.id, label: `prediction ${i} of each obstacle (bold circle)`, noLegend: k > 0, color, marker: 'circle',
        markerSize: 11, points: [q], tips: [`${o.id} predicted step ${i}: ${xy(q)}`] });
      circles.push({ c: q, r, color, dash: 'solid', opacity: 1, width: 2.5, cls: 'scrub' });
      const sup = Array.isArray(o.support) ? o.support[i - 1] : null;
      if (!sup) return;
      const samples = Array.isArray(sup.samples) ? sup.samples.filter((s) => Array.isArray(s) && isNum(s[0]) && isNum(s[1])) : [];
      if (samples.length) {
        const w = Array.isArray(sup.weights) ? sup.weights : [];
        const wMax = Math.max(1e-12, ...w.filter(isNum).map(Math.abs));
        series.push({ role: 'scrub-samples', obstacle: o.id, label: `${o.id} samples at step ${i} (size: nominal weight)`, color, marker: 'circle',
          opacity: 0.75, points: samples, sizes: samples.map((_, n) => (isNum(w[n]) ? 3 + 9 * Math.sqrt(Math.abs(w[n]) / wMax) : 4)),
          tips: samples.map((s, n) => `${o.id} sample ${n + 1} at step ${i}: ${xy(s)}, weight ${isNum(w[n]) ? w[n].toPrecision(3) : '?'}`) });
      }
      if (Array.isArray(sup.box) && sup.box.length === 2 && isPoint2(sup.box[0]) && isPoint2(sup.box[1]))
        boxes.push({ lo: sup.box[0], hi: sup.box[1], color, label: `${o.id} reachable box at step ${i}` });
      const cells = Array.isArray(sup.cells) ? sup.cells.filter(isPoint2) : [];
      if (cells.length)
        series.push({ role: 'scrub-cells', obstacle: o.id, label: `${o.id} reachable cells at step ${i}`, color, marker: 'square', markerSize: 4,
          opacity: 0.6, points: cells, tips: cells.map((c, n) => `${o.id} cell ${n + 1}: ${xy(c)}`) });
    });
  }
  const isPoint2 = (p) => Array.isArray(p) && isNum(p[0]) && isNum(p[1]);

  // The live view's road for one logged plan.
  // compare: another plan (a planView) drawn under this one, grey: its ego plan and predictions.
  function liveRoadSpec(view, scrub = null, compare = null, compareName = '') {
    const { series, circles, boxes } = planLayers(view, scrub);
    const pts = [view.ego, ...view.plan, ...view.obstacles.flatMap((o) => [o.now, ...o.predicted])];
    if (compare) {
      const under = [];
      if (compare.plan.length)
        under.push({ role: 'compare-ego-plan', label: `compared: ${compareName} ego plan`, color: COMPARE_COLOR, line: 'dash', marker: 'circle-open', markerSize: 5,
          points: compare.plan, tips: compare.plan.map((p, i) => `compared plan (${compareName}) step ${i}: ${xy(p)}`) });
      compare.obstacles.forEach((o, k) => {
        if (o.predicted.length)
          under.push({ role: 'compare-prediction', obstacle: o.id, label: `compared: predictions (${o.predictorLabel})`, noLegend: k > 0, color: COMPARE_COLOR,
            line: 'dot', points: o.predicted, tips: o.predicted.map((p, i) => `compared ${o.id} predicted step ${i + 1}: ${xy(p)}`), marker: 'circle', markerSize: 3 });
      });
      series.unshift(...under);
      pts.push(...compare.plan);
    }
    const [lo, hi] = extent(pts);
    const pad = Math.max(1.5, 0.06 * (hi - lo));
    return { road: ROAD, xRange: [lo - pad, hi + pad], series, circles, boxes, legendExtras: roadKey(view.dSafe, circles.length > 0) };
  }

  // What the road's unlabelled marks are, for its legend: the safety circles and the lane lines.
  function roadKey(dSafe, withCircles) {
    const r = Math.sqrt(dSafe).toFixed(2);
    const out = [];
    if (withCircles) {
      out.push({ kind: 'circle', dash: 'solid', color: '#495057', label: `solid circle: radius √d_safe = ${r} m around an obstacle now (the ego's centre must stay outside)` });
      out.push({ kind: 'circle', dash: 'dot', color: '#495057', label: 'dotted circles: the same around each predicted position' });
    }
    out.push({ kind: 'line', dash: 'solid', color: '#495057', label: 'dark lines: road edges (y = 0, 2 m)' });
    out.push({ kind: 'line', dash: 'dash', color: '#868e96', label: 'dashed: lane divider (y = 1 m)' });
    out.push({ kind: 'line', dash: 'dot', color: '#adb5bd', label: 'faint dotted: lane centres (y = 0.5, 1.5 m)' });
    return out;
  }

  // Playback: the paths so far (frames 0..k), the plan and predictions made at frame k. The
  // states drawn are the frame's (true states in an episode file), obstacles in episode order.
  function playbackRoadSpec(ep, k, view, opts = {}) {
    const frames = ep.frames.slice(0, k + 1);
    const f = ep.frames[k];
    const v = {
      ...view,
      ego: f.ego || view.ego,
      dSafe: ep.dSafe,
      obstacles: ep.obstacleIds.map((id) => {
        const o = view.obstacles.find((x) => x.id === id);
        return { ...(o || { id, predictor: null, predictorLabel: 'no prediction', predicted: [] }), now: f.obstacles[id] || (o && o.now) || null };
      }),
    };
    // The ego's path opaque in a light tint with a halo, not translucent: a translucent path on
    // the road edge (y = 2 m) took the edge line's colour and vanished.
    const paths = [{ role: 'ego-path', label: 'ego path', color: EGO_PATH_COLOR, line: 'solid', width: 4, halo: true,
      points: frames.map((g) => g.ego) }];
    ep.obstacleIds.forEach((id, n) =>
      paths.push({ role: 'obstacle-path', obstacle: id, label: `${id} path`, color: obstacleColor(n), line: 'solid', width: 4, opacity: 0.35,
        points: frames.map((g) => g.obstacles[id] || null) }));
    const { series, circles, boxes } = planLayers(v, opts.scrub);
    // Compare: the other run's ego path up to the same time, and its plan made then.
    const cmp = opts.compare;
    if (cmp && cmp.ep && cmp.ep.frames[cmp.k]) {
      const g = cmp.ep.frames[cmp.k];
      paths.push({ role: 'compare-ego-path', label: `compared: ${cmp.name || 'ego path'}`, color: COMPARE_COLOR, line: 'dash', width: 2.5,
        points: cmp.ep.frames.slice(0, cmp.k + 1).map((x) => x.ego) });
      const states = g.response && Array.isArray(g.response.states) ? g.response.states.filter((p) => Array.isArray(p) && isNum(p[0])) : [];
      if (states.length)
        paths.push({ role: 'compare-ego-plan', label: 'compared: its plan', color: COMPARE_COLOR, line: 'dot', marker: 'circle-open', markerSize: 5,
          points: states, tips: states.map((p, i) => `compared plan step ${i}: ${xy(p)}`) });
      if (g.ego) paths.push({ role: 'compare-ego-now', label: 'compared: ego', noLegend: true, color: COMPARE_COLOR, marker: 'triangle', markerSize: 12,
        points: [g.ego], tips: [`compared ego ${xy(g.ego)} at t = ${isNum(g.t) ? g.t.toFixed(2) : '?'} s`] });
    }
    const ego = f.ego || [0, 0];
    const window = opts.window || [-10, 26];
    let xRange = [ego[0] + window[0], ego[0] + window[1]];
    if (opts.whole) {
      const [lo, hi] = extent(ep.frames.flatMap((g) => [g.ego, ...Object.values(g.obstacles)]));
      xRange = [lo - 3, hi + 3];
    }
    return { road: ROAD, xRange, series: paths.concat(series), circles, boxes, legendExtras: roadKey(ep.dSafe, circles.length > 0) };
  }

  // The linear range of the bounds' symmetric log axis: a power of ten below half the smallest
  // nonzero |bound| (within [1e-6, 1] m^2), so that a nearly active -0.0018 sits well clear of
  // the 0 line even when another obstacle's bound is -80.
  function symlogThreshold(risk) {
    let small = Infinity;
    for (const bounds of risk || []) for (const b of Array.isArray(bounds) ? bounds : []) if (isNum(b) && b !== 0) small = Math.min(small, Math.abs(b));
    if (!Number.isFinite(small)) return 1e-3;
    return Math.min(1, Math.max(1e-6, Math.pow(10, Math.floor(Math.log10(small / 2)))));
  }

  // Certified DR-CVaR bound per planning step and obstacle (<= 0 certifies the constraint);
  // null bounds (-inf: a vacuous constraint) are marked on the bottom edge.
  function riskSpec(view) {
    const series = [];
    let lo = 0;
    (view.risk || []).forEach((bounds, k) => {
      if (!Array.isArray(bounds)) return;
      for (const b of bounds) if (isNum(b)) lo = Math.min(lo, b);
      const id = view.obstacles[k] ? view.obstacles[k].id : `obstacle ${k + 1}`;
      series.push({ role: 'risk', obstacle: id, label: `${id}`, color: obstacleColor(k), line: 'solid', marker: 'circle',
        points: bounds.map((b, i) => (isNum(b) ? [i + 1, b] : null)), tips: bounds.map((b, i) => `${id} step ${i + 1}: ${isNum(b) ? b.toPrecision(3) : '−∞'}`) });
      const vac = bounds.map((b, i) => (b === null ? i + 1 : null)).filter((i) => i !== null);
      if (vac.length) series.push({ role: 'risk-vacuous', obstacle: id, label: `${id}: −∞ (vacuous)`, color: obstacleColor(k), marker: 'triangle-down',
        markerSize: 9, points: vac.map((i) => [i, lo]), tips: vac.map((i) => `${id} step ${i}: −∞ (the MMD ball holds no distribution)`) });
    });
    return { series, xLabel: 'planning step i', yLabel: 'DR-CVaR bound [m²] (symlog)', yZero: true, xIntegers: true,
      ySymlog: symlogThreshold(view.risk), hLines: [{ y: 0, label: '≤ 0 certified' }] };
  }

  // Episode files and consecutive service sessions in simulated time; others in the log's time.
  const timeLabel = (ep) =>
    ep.timeBase === 'wall' ? 't since the session\'s first plan [s] (log time, wall clock)' : 't = k·dt [s] (simulated time)';

  // Playback's time series: the distance to each obstacle with the threshold, and solve time.
  const distanceOf = (f, id) => (f.ego && f.obstacles[id] ? Math.hypot(f.ego[0] - f.obstacles[id][0], f.ego[1] - f.obstacles[id][1]) : null);
  function distanceSpec(ep, k, compare = null) {
    const thr = Math.sqrt(ep.dSafe);
    const series = ep.obstacleIds.map((id, n) => {
      const pts = ep.frames.map((f) => { const d = distanceOf(f, id); return d === null ? null : [f.t, d]; });
      return { role: 'distance', obstacle: id, label: `distance to ${id}`, color: obstacleColor(n), line: 'solid', points: pts,
        marker: 'circle', markerSize: 3, tips: pts.map((p, j) => (p ? `${id}: ${p[1].toFixed(3)} m at t = ${p[0].toFixed(2)} s (step ${ep.frames[j].k})` : null)) };
    });
    if (compare && compare.ep)
      compare.ep.obstacleIds.forEach((id, n) => {
        const pts = compare.ep.frames.map((f) => { const d = distanceOf(f, id); return d === null ? null : [f.t, d]; });
        series.push({ role: 'compare-distance', obstacle: id, label: `compared: distance to ${id}`, color: obstacleColor(n), line: 'dash', width: 1.5, points: pts });
      });
    return { series, xLabel: timeLabel(ep), yLabel: 'distance [m]', yZero: true, vLine: ep.frames[k] ? ep.frames[k].t : null,
      hLines: [{ y: thr, label: `√d_safe = ${thr.toFixed(2)} m` }] };
  }
  // Marker series of solve times, one per (final status, rung family): colour and shape.
  function solveMarkers(items, role, labelPrefix = '') {
    const groups = new Map();
    for (const it of items) {
      const key = `${it.status}|${it.family}`;
      if (!groups.has(key)) groups.set(key, { status: it.status, family: it.family, points: [], tips: [] });
      const g = groups.get(key);
      g.points.push([it.x, it.ms]);
      g.tips.push(it.tip);
    }
    return [...groups.values()].map((g) => ({ role, label: `${labelPrefix}${g.status || '?'} · ${g.family}`, status: g.status, rung: g.family,
      color: statusColor(g.status), marker: RUNG_MARKERS[g.family] || 'circle', markerSize: 6, points: g.points, tips: g.tips }));
  }
  const attemptsTip = (res) => (Array.isArray(res.attempts) && res.attempts.length
    ? ' · ' + res.attempts.map((a) => `${a.kind} ${a.status} ${isNum(a.ms) ? a.ms.toFixed(1) : '?'} ms`).join(' → ') : '');
  function solveItems(ep) {
    return ep.frames.filter((f) => f.response && isNum(f.response.solve_ms) && f.response.solve_ms > 0 && isNum(f.t)).map((f) => {
      const rung = D.finalRung(f.response);
      return { x: f.t, ms: f.response.solve_ms, status: f.response.status || '?', family: D.rungFamily(rung),
        tip: `step ${f.k}, t = ${f.t.toFixed(2)} s: ${f.response.solve_ms.toFixed(1)} ms, ${f.response.status || '?'} via ${rung || '?'}${attemptsTip(f.response)}` };
    });
  }
  // Playback's solve time per step on a log axis (a 500 ms cold first step beside 9 ms steps).
  function solveSpec(ep, k, compare = null) {
    const items = solveItems(ep);
    const series = [{ role: 'solve-line', label: '', noLegend: true, color: '#adb5bd', line: 'solid', width: 1, points: items.map((it) => [it.x, it.ms]) },
      ...solveMarkers(items, 'solve-ms')];
    if (compare && compare.ep)
      series.push({ role: 'compare-solve-ms', label: 'compared run', color: COMPARE_COLOR, line: 'dash', width: 1.5,
        points: solveItems(compare.ep).map((it) => [it.x, it.ms]) });
    return { series, xLabel: timeLabel(ep), yLabel: 'solve [ms] (log)', yLog: true, vLine: ep.frames[k] ? ep.frames[k].t : null };
  }

  // Live: the solve time of every loaded response, by planner, against seq.
  // Coloured by final status, shaped by the rung that produced the plan; the planner is in the tip.
  function historySpec(records, selectedSeq) {
    const items = records.map((r) => {
      const res = r.response;
      const rung = D.finalRung(res);
      const ms = isNum(res.solve_ms) ? res.solve_ms : null;
      return { x: r.seq, ms, status: res.status || '?', family: D.rungFamily(rung),
        tip: `seq ${r.seq} · ${res.planner || '?'} · ${res.status || '?'} via ${rung || '?'} · ${ms === null ? '?' : ms.toFixed(1)} ms` };
    });
    const series = solveMarkers(items, 'history').map((s) => ({ ...s, markerSize: 5 }));
    return { series, xLabel: 'seq', yLabel: 'solve [ms]', yLog: true, xIntegers: true, vLine: selectedSeq };
  }

  // --- Plotly ----------------------------------------------------------------------------------

  // Box plots of a per-run value by planner setting (x) and behaviour (colour), with an optional
  // horizontal threshold line.
  const BEHAVIOR_COLORS = { neutral: '#1f77b4', cooperative: '#2ca02c', adversarial: '#d62728', constant_velocity: '#7f7f7f' };
  function studyBoxFigure(rows, axes, value, yTitle, threshold) {
    const data = axes.behaviors.map((b, n) => {
      const mine = rows.filter((r) => r.behavior === b);
      return {
        type: 'box', name: b, x: mine.map((r) => r.__setting), y: mine.map(value), boxpoints: 'all', jitter: 0.4, pointpos: 0,
        marker: { size: 4, color: BEHAVIOR_COLORS[b] || OBSTACLE_COLORS[n % OBSTACLE_COLORS.length] },
        text: mine.map((r) => r.key || ''),
        hovertemplate: '%{text}<br>%{y:.3f}<extra>' + b + '</extra>',
        meta: { role: 'study-box', behavior: b },
      };
    });
    const layout = {
      boxmode: 'group',
      margin: { l: 60, r: 10, t: 30, b: 50 },
      xaxis: { categoryorder: 'array', categoryarray: axes.settings, title: { text: 'planner' } },
      yaxis: { title: { text: yTitle }, rangemode: 'tozero' },
      legend: { orientation: 'h', x: 0, y: 1.12, font: { size: 11 } },
      shapes: [],
      annotations: [],
    };
    if (threshold) {
      layout.shapes.push({ type: 'line', xref: 'paper', x0: 0, x1: 1, yref: 'y', y0: threshold.value, y1: threshold.value,
        line: { color: '#c92a2a', width: 1.5, dash: 'dash' } });
      layout.annotations.push({ xref: 'paper', x: 0, xanchor: 'left', yref: 'y', y: threshold.value, yanchor: 'top',
        text: threshold.label, showarrow: false, font: { size: 11, color: '#c92a2a' } });
    }
    return { data, layout };
  }

  // Models: held-out mean squared error per prediction step (CKME selected subset, the median
  // of random subsets, constant velocity) and the calibrated epsilon.
  function modelErrorFigure(steps, dt = 0.1) {
    const x = steps.map((s) => s.i);
    // A zero error (step 1 is often exact) has no place on a log axis: a gap, not a plunge.
    const line = (name, y, color, dash) => ({ type: 'scatter', mode: 'lines+markers', name, x, y: y.map((v) => (v > 0 ? v : null)),
      line: { color, dash }, meta: { role: 'model-error' } });
    return {
      data: [
        line('CKME (selected subset)', steps.map((s) => s.mseSelected), '#1f5fbf'),
        line('random subsets (median)', steps.map((s) => s.mseRandomMedian), '#868e96', 'dot'),
        line('constant velocity', steps.map((s) => s.mseConstantVelocity), '#d9480f', 'dash'),
        { type: 'bar', name: 'ε of the model (right axis)', x, y: steps.map((s) => s.epsilon), yaxis: 'y2', opacity: 0.3,
          marker: { color: '#2b8a3e' }, meta: { role: 'model-epsilon' } },
      ],
      // A log axis for the errors: constant velocity's ~1 m^2 and CKME's ~1e-5 m^2 on one chart.
      // The radius is an MMD distance in the output kernel's feature space: no unit.
      layout: {
        margin: { l: 70, r: 60, t: 10, b: 40 },
        xaxis: { title: { text: `prediction step i [steps of ${dt} s]` }, dtick: 1 },
        yaxis: { title: { text: 'held-out MSE [m²] (log)' }, type: 'log', exponentformat: 'power' },
        yaxis2: { title: { text: 'ε [dimensionless]' }, overlaying: 'y', side: 'right', rangemode: 'tozero', showgrid: false,
          tickmode: 'auto', nticks: 5, tickformat: '.2~g' },
        legend: { orientation: 'h', y: -0.3, font: { size: 11 } },
      },
    };
  }

  // The epsilon dial (Dash.data.epsilonDial): each DRCMPC run's minimum distance against its
  // radius, the median per radius, and the share of steps that fell back to braking (right axis).
  function dialFigure(dial, threshold) {
    const behaviors = [...new Set(dial.runs.map((r) => r.behavior))];
    const data = behaviors.map((b, n) => {
      const mine = dial.runs.filter((r) => r.behavior === b);
      return { type: 'scatter', mode: 'markers', name: `${b}: min distance per run`, x: mine.map((r) => r.epsilon), y: mine.map((r) => r.distance),
        text: mine.map((r) => r.key), customdata: mine.map((r) => r.key), hovertemplate: '%{text}<br>ε %{x}: %{y:.3f} m<extra></extra>',
        marker: { size: 7, color: BEHAVIOR_COLORS[b] || OBSTACLE_COLORS[n % OBSTACLE_COLORS.length], opacity: 0.7 }, meta: { role: 'dial-distance' } };
    });
    data.push({ type: 'scatter', mode: 'lines+markers', name: 'median min distance', x: dial.perEpsilon.map((p) => p.epsilon),
      y: dial.perEpsilon.map((p) => p.medianDistance), line: { color: '#212529' }, meta: { role: 'dial-median' } });
    data.push({ type: 'scatter', mode: 'lines+markers', name: 'fallback share of steps (right axis)', x: dial.perEpsilon.map((p) => p.epsilon),
      y: dial.perEpsilon.map((p) => p.fallbackShare), yaxis: 'y2', line: { color: '#c92a2a', dash: 'dot' }, meta: { role: 'dial-fallback' } });
    return {
      data,
      layout: {
        margin: { l: 60, r: 60, t: 30, b: 50 },
        xaxis: { title: { text: 'ε asked (MMD radius) [dimensionless]' }, type: 'log', tickvals: dial.epsilons, ticktext: dial.epsilons.map(String) },
        yaxis: { title: { text: 'min distance [m]' }, rangemode: 'tozero' },
        yaxis2: { title: { text: 'fallback share of steps [%]' }, overlaying: 'y', side: 'right', range: [0, 1], showgrid: false,
          tickmode: 'linear', tick0: 0, dtick: 0.25, tickformat: '.0%' },
        legend: { orientation: 'h', x: 0, y: 1.15, font: { size: 11 } },
        shapes: threshold ? [{ type: 'line', xref: 'paper', x0: 0, x1: 1, yref: 'y', y0: threshold, y1: threshold, line: { color: '#c92a2a', width: 1.5, dash: 'dash' } }] : [],
      },
    };
  }

  return { ROAD, EGO_COLOR, OBSTACLE_COLORS, STATUS_COLORS, obstacleColor, planLayers, liveRoadSpec, playbackRoadSpec, riskSpec, distanceSpec, solveSpec,
    historySpec, studyBoxFigure, modelErrorFigure, dialFigure };
});
