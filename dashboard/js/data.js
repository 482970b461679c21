// Pure data handling for the dashboard: no DOM, no network. Loaded by the page as a plain script
// (window.Dash.data) and by the unit tests under node (require).
//
// Sources (docs/dashboard.md):
//   service log records   {record: "plan", seq, time, source, client_id, model, request, response}
//   episode logs          header / step / summary records (docs/episode-log.md)
//   study summary.json    {format: "drcmpc-study-summary/1", study, complete, rows: [...]}
//   study mmd.csv         scenario_label,scenario,behavior_a,behavior_b,n_a,n_b,length_scale,...
//   model files           {format: "drcmpc-ckme/1", steps: [...], metadata: {steps: [...]}}
(function (root, factory) {
  const api = factory();
  if (typeof module === 'object' && module.exports) module.exports = api;
  else (root.Dash = root.Dash || {}).data = api;
})(typeof self !== 'undefined' ? self : this, function () {
  'use strict';

  // The planner configuration's default (config/planner.json): used when a request does not
  // carry its own d_safe [m^2].
  const DEFAULT_D_SAFE_M2 = 0.5;
  const DEFAULT_DT_S = 0.1;

  // An error whose message is meant for the user as it is.
  class DataError extends Error {}

  const isObject = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);
  const isNum = (v) => typeof v === 'number' && Number.isFinite(v);
  const isPoint = (p) => Array.isArray(p) && p.length >= 2 && isNum(p[0]) && isNum(p[1]);

  // --- JSON and JSON Lines -------------------------------------------------------------------

  // JSON text with every integer literal beyond a double's 53 bits (seeds are 64-bit) turned into
  // a string of its digits, so that JSON.parse keeps it exactly. Strings are copied as they are;
  // fractions and exponents are left alone (they are doubles in the files too). The quick test
  // first: most texts (a page of the log, a model file) have no such integer.
  const BIG_INTEGER_HINT = /[[:,]\s*-?\d{16,}\s*[,\]}]/;
  const JSON_TOKENS = /"(?:[^"\\]|\\.)*"|-?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?/g;
  function quoteBigIntegers(text) {
    if (!BIG_INTEGER_HINT.test(text)) return text;
    return text.replace(JSON_TOKENS, (t) =>
      t[0] !== '"' && /^-?\d{16,}$/.test(t) && !Number.isSafeInteger(Number(t)) ? `"${t}"` : t);
  }
  // JSON.parse that keeps 64-bit integers exactly (as strings of their digits).
  const parseJsonExact = (text) => JSON.parse(quoteBigIntegers(text));

  // JSON.parse with a message that names the file.
  function parseJson(text, name) {
    try {
      return parseJsonExact(text);
    } catch (e) {
      throw new DataError(`${name}: not JSON (${e.message})`);
    }
  }

  // JSON Lines as the project's reader treats them (docs/episode-log.md, "Reading"): an
  // unterminated last line that does not parse is a torn write and skipped; any other bad line
  // is reported by number. Blank lines are ignored. Unlike the C++ reader, the dashboard keeps
  // the good lines and reports the bad ones, so one bad line does not hide an episode.
  function parseJsonLines(text, name) {
    if (typeof text !== 'string') throw new DataError(`${name}: not a text file`);
    const lines = text.split('\n');
    const records = [];
    const bad = [];
    let torn = 0;
    const terminated = text.endsWith('\n');
    for (let n = 0; n < lines.length; ++n) {
      const line = lines[n].trim();
      if (line === '') continue;
      const last = n === lines.length - 1;
      let value;
      try {
        value = parseJsonExact(line);
      } catch (e) {
        if (last && !terminated) torn += 1;
        else bad.push({ line: n + 1, reason: `not JSON (${e.message})` });
        continue;
      }
      if (!isObject(value)) {
        bad.push({ line: n + 1, reason: 'not a JSON object' });
        continue;
      }
      value.__line = n + 1;
      records.push(value);
    }
    return { records, bad, torn };
  }

  // --- plans -----------------------------------------------------------------------------------

  const PREDICTOR_LABELS = { ckme: 'CKME', constant_velocity: 'constant velocity' };
  function predictorLabel(p) {
    return PREDICTOR_LABELS[p] || (typeof p === 'string' && p ? p : 'unknown predictor');
  }

  function stateOf(s) {
    if (Array.isArray(s) && s.length >= 2 && isNum(s[0]) && isNum(s[1])) return s;
    if (isObject(s) && isNum(s.px) && isNum(s.py))
      return [s.px, s.py, isNum(s.theta) ? s.theta : 0, isNum(s.v) ? s.v : 0];
    return null;
  }

  // A plan request and its response, checked and in the dashboard's form. Never throws: what is
  // missing or malformed goes to `problems` and the rest is still drawn.
  //   ego        [px, py, theta, v] at the request (what the planner saw)
  //   plan       N+1 planned ego states ([px, py, ...]); the first is the request's state
  //   obstacles  [{id, now: [px, py, theta, v] | null, predictor, predicted: N points}]
  //   risk       per obstacle, N certified bounds (null: -inf) or null when absent
  function planView(request, response) {
    const problems = [];
    const req = isObject(request) ? request : {};
    const res = isObject(response) ? response : {};
    if (!isObject(request)) problems.push('request missing');
    if (!isObject(response)) problems.push('response missing');
    const ego = stateOf(req.ego);
    let plan = Array.isArray(res.states) ? res.states.filter(isPoint) : [];
    if (Array.isArray(res.states) && plan.length !== res.states.length)
      problems.push('response.states has malformed entries');
    const nowById = new Map();
    for (const o of Array.isArray(req.obstacles) ? req.obstacles : []) {
      if (isObject(o)) nowById.set(String(o.id), stateOf(o));
    }
    const obstacles = [];
    const seen = new Set();
    (Array.isArray(res.obstacles) ? res.obstacles : []).forEach((o, k) => {
      if (!isObject(o)) return problems.push(`response.obstacles[${k}] is not an object`);
      const id = o.id === undefined ? `obstacle ${k + 1}` : String(o.id);
      seen.add(id);
      const predicted = Array.isArray(o.predicted) ? o.predicted.filter(isPoint) : [];
      obstacles.push({
        id,
        now: nowById.get(id) || null,
        predictor: o.predictor || null,
        predictorLabel: predictorLabel(o.predictor),
        predicted,
        // The support of the DR row per step when the response carries it (docs/dashboard.md,
        // horizon scrubber): [{samples: [[x, y]], weights: [w], box: [[x, y], [x, y]], cells}].
        support: Array.isArray(o.support) ? o.support : null,
      });
    });
    // Obstacles of the request that the response does not predict (e.g. an invalid request).
    for (const [id, now] of nowById)
      if (!seen.has(id))
        obstacles.push({ id, now, predictor: null, predictorLabel: 'no prediction', predicted: [], support: null });
    const risk = Array.isArray(res.risk) ? res.risk : null;
    return {
      requestId: res.request_id ?? req.request_id ?? null,
      planner: res.planner || req.planner || null,
      status: res.status || null,
      message: res.message || '',
      model: isObject(res.model) ? res.model : null,
      iterations: isNum(res.iterations) ? res.iterations : null,
      solveMs: isNum(res.solve_ms) ? res.solve_ms : null,
      cost: isNum(res.cost) ? res.cost : null,
      solverStatus: res.solver_status || null,
      warmStarted: typeof res.warm_started === 'boolean' ? res.warm_started : null,
      attempts: attemptsOf(res),
      fallbackCause: causeText(res.fallback_cause),
      drSupport: typeof res.dr_support === 'string' ? res.dr_support : null,
      drSupportMargin: Array.isArray(res.dr_support_margin) ? res.dr_support_margin : null,
      // The dial's range per obstacle and step (docs/robustness.md), when the response has it.
      saturationRadius: Array.isArray(res.saturation_radius) ? res.saturation_radius : null,
      distanceToDistributions: Array.isArray(res.distance_to_distributions) ? res.distance_to_distributions : null,
      drCentre: typeof res.dr_centre === 'string' ? res.dr_centre : null,
      drKernelLength: isNum(res.dr_kernel_length) ? res.dr_kernel_length : null,
      maxSlack: isNum(res.max_slack) ? res.max_slack : null,
      controls: Array.isArray(res.controls) ? res.controls : [],
      epsilon: Array.isArray(res.epsilon) ? res.epsilon : null,
      epsilonEffective: Array.isArray(res.epsilon_effective) ? res.epsilon_effective : null,
      dSafe: isNum(req.d_safe) ? req.d_safe : DEFAULT_D_SAFE_M2,
      dSafeFromRequest: isNum(req.d_safe),
      ego: ego || (plan.length ? plan[0] : null),
      plan,
      obstacles,
      risk,
      problems,
    };
  }

  // Entry [k][i] of a per-obstacle table of a response (undefined when absent; null: not finite).
  const tableAt = (t, k, i) => (Array.isArray(t) && Array.isArray(t[k]) ? t[k][i] : undefined);

  // Per planning step i = 1..N: the planned ego position, each obstacle's prediction, their
  // planned distance, the certified bound, the radius used, and the dial's range (saturation
  // radius, distance to distributions) when the response has it.
  function stepRows(view) {
    const n = Math.max(view.plan.length - 1, ...view.obstacles.map((o) => o.predicted.length), 0);
    const rows = [];
    for (let i = 1; i <= n; ++i) {
      const p = view.plan[i] || null;
      const obs = view.obstacles.map((o, k) => {
        const q = o.predicted[i - 1] || null;
        const dist = p && q ? Math.hypot(p[0] - q[0], p[1] - q[1]) : null;
        const r = view.risk && Array.isArray(view.risk[k]) ? view.risk[k][i - 1] : undefined;
        const e =
          view.epsilonEffective && Array.isArray(view.epsilonEffective[k])
            ? view.epsilonEffective[k][i - 1]
            : undefined;
        return { id: o.id, predicted: q, distance: dist, risk: r, epsilonEffective: e,
          saturationRadius: tableAt(view.saturationRadius, k, i - 1), distanceToDistributions: tableAt(view.distanceToDistributions, k, i - 1) };
      });
      rows.push({ i, ego: p, epsilon: view.epsilon ? view.epsilon[i - 1] : undefined, obs });
    }
    return rows;
  }

  // --- the solve ladder ------------------------------------------------------------------------

  // The attempts of one plan() call (response.attempts, core/planner/solve_ladder.h: cold, warm,
  // warm_retry, widened_radius, soft, ..., braking), each with Ipopt's status or "ok" for the one
  // whose plan was returned, and the fallback cause when the response gives one.
  function attemptsOf(response) {
    const list = isObject(response) && Array.isArray(response.attempts) ? response.attempts : [];
    return list.filter(isObject).map((a) => ({
      kind: typeof a.kind === 'string' ? a.kind : '?',
      status: typeof a.status === 'string' ? a.status : '?',
      iterations: isNum(a.iterations) ? a.iterations : null,
      ms: isNum(a.ms) ? a.ms : null,
      // Trial points at which a safety row could not be evaluated (0 when the response says none).
      evaluationErrors: isNum(a.evaluation_errors) ? a.evaluation_errors : 0,
      fallbackCause: causeText(a.fallback_cause),
    }));
  }
  // A fallback cause as text: a string as it is, anything else as JSON.
  function causeText(c) {
    if (c === undefined || c === null || c === '') return null;
    return typeof c === 'string' ? c : JSON.stringify(c);
  }
  // The rung that produced the plan: the attempt whose status is "ok", else the last one tried.
  function finalRung(response) {
    const a = attemptsOf(response);
    if (!a.length) return null;
    const ok = a.filter((x) => x.status === 'ok');
    return (ok.length ? ok[ok.length - 1] : a[a.length - 1]).kind;
  }
  // The rung's family, for marker shapes: cold/warm starts of the hard problem, widened radii,
  // the soft problem, the braking fallback.
  function rungFamily(kind) {
    if (!kind) return 'unknown';
    if (kind === 'braking') return 'braking';
    if (kind.startsWith('soft')) return 'soft';
    if (kind.includes('widened')) return 'widened';
    return 'hard';
  }

  // --- short labels ----------------------------------------------------------------------------

  // Obstacle ids as the tables show them: ids up to maxLength characters as they are, longer ones
  // cut with an ellipsis (the full id is the element's title). Distinct ids stay distinct: a cut
  // that collides gets its 1-based index.
  function shortLabels(ids, maxLength = 14) {
    const out = ids.map((id) => (id.length <= maxLength ? id : id.slice(0, maxLength - 1) + '…'));
    const count = new Map();
    for (const l of out) count.set(l, (count.get(l) || 0) + 1);
    return out.map((l, k) => (count.get(l) > 1 && l !== ids[k] ? `${l.slice(0, maxLength - 4)}… #${k + 1}` : l));
  }

  // --- downloads -------------------------------------------------------------------------------

  const csvField = (v) => {
    const t = v === null || v === undefined ? '' : String(v);
    return /[",\n\r]/.test(t) ? `"${t.replace(/"/g, '""')}"` : t;
  };
  // The per-step table of a plan as CSV: one line per step i and obstacle. risk is empty where
  // the response has none, "-inf" where the bound is vacuous (null in the JSON).
  function stepCsv(view) {
    const lines = [['i', 'ego_x_m', 'ego_y_m', 'obstacle', 'predicted_x_m', 'predicted_y_m', 'distance_m', 'dr_bound_m2',
      'epsilon_used', 'epsilon_asked', 'saturation_radius', 'distance_to_distributions'].join(',')];
    for (const r of stepRows(view))
      for (const o of r.obs)
        lines.push([r.i, r.ego ? r.ego[0] : '', r.ego ? r.ego[1] : '', o.id, o.predicted ? o.predicted[0] : '',
          o.predicted ? o.predicted[1] : '', o.distance ?? '', o.risk === null ? '-inf' : o.risk ?? '', o.epsilonEffective ?? '',
          r.epsilon ?? '', o.saturationRadius ?? '', o.distanceToDistributions ?? ''].map(csvField).join(','));
    return lines.join('\n') + '\n';
  }

  // --- episodes: identity and time -------------------------------------------------------------

  // A name for an episode that survives a reload (the URL's session=): a service session by its
  // client and first seq, a file's episode by the file's name and its number in the file.
  function episodeKey(ep) {
    if (ep.source === 'service') return `${ep.client}@${ep.frames[0].seq}`;
    return `${ep.fileName || 'file'}#${(ep.indexInFile ?? 0) + 1}`;
  }
  // The frame index whose time is nearest to t.
  function nearestFrame(ep, t) {
    let best = 0;
    ep.frames.forEach((f, k) => {
      if (isNum(f.t) && Math.abs(f.t - t) < Math.abs((ep.frames[best].t ?? Infinity) - t)) best = k;
    });
    return best;
  }
  // Minimum distance to each obstacle over an episode and whether any is below sqrt(d_safe):
  // over the frames (the states at which each plan was made) and, when the file's summary record
  // has them, the final states that the last step's control led to (core/sim/episode.cpp counts
  // those too: an episode that ends while the ego still closes in is nearest at its end, and the
  // frames alone would miss it).
  function episodeMinDistances(ep) {
    const thr = Math.sqrt(ep.dSafe);
    const final = ep.summary && isObject(ep.summary.final_states)
      ? frameStates(ep.summary.final_states, ep.egoId, ep.obstacleIds) : null;
    const last = ep.frames[ep.frames.length - 1];
    const tFinal = last && isNum(last.t) ? last.t + (isNum(ep.dt) ? ep.dt : DEFAULT_DT_S) : null;
    const out = episodeDistances(ep).map((s) => {
      let min = null;
      let at = null;
      let atFinal = false;
      s.d.forEach((d, k) => {
        if (isNum(d) && (min === null || d < min)) [min, at] = [d, s.t[k]];
      });
      const q = final && final.ego && final.obstacles[s.id];
      if (q) {
        const d = Math.hypot(final.ego[0] - q[0], final.ego[1] - q[1]);
        if (min === null || d < min) [min, at, atFinal] = [d, tFinal, true];
      }
      return { id: s.id, min, t: at, atFinal };
    });
    return { perObstacle: out, violation: out.some((o) => o.min !== null && o.min < thr), threshold: thr };
  }

  // --- the service log -------------------------------------------------------------------------

  function isPlanRecord(r) {
    return isObject(r) && r.record === 'plan' && isObject(r.request) && isObject(r.response);
  }

  // A short summary line of one logged plan, for lists.
  function logSummary(r) {
    const res = r.response || {};
    const req = r.request || {};
    return {
      seq: r.seq,
      time: r.time || '',
      client: r.client_id || '',
      source: r.source || '',
      planner: res.planner || req.planner || '',
      status: res.status || '',
      iterations: isNum(res.iterations) ? res.iterations : null,
      solveMs: isNum(res.solve_ms) ? res.solve_ms : null,
      requestId: res.request_id ?? req.request_id ?? '',
      obstacles: Array.isArray(res.obstacles) ? res.obstacles.length : 0,
    };
  }

  // --- episodes (playback) ---------------------------------------------------------------------

  // frames: [{k, t, ego: state, obstacles: {id: state}, request, response, seq}]
  function frameStates(states, egoId, obstacleIds) {
    const ego = stateOf(states[egoId]);
    const obstacles = {};
    for (const id of obstacleIds) {
      const s = stateOf(states[id]);
      if (s) obstacles[id] = s;
    }
    return { ego, obstacles };
  }

  // Episodes of an episode log (each header starts one). Steps before any header form an
  // episode of their own with guessed agent names. Throws DataError when nothing is usable.
  function episodesFromEpisodeRecords(records, name) {
    const episodes = [];
    const warnings = [];
    let current = null;
    const start = (header) => {
      const agents = Array.isArray(header.agents) ? header.agents.map(String) : [];
      current = {
        label: '',
        source: 'file',
        header,
        dt: isNum(header.dt_s) ? header.dt_s : DEFAULT_DT_S,
        dSafe: isNum(header.d_safe_m2) ? header.d_safe_m2 : DEFAULT_D_SAFE_M2,
        egoId: agents[0] || 'ego',
        obstacleIds: agents.slice(1),
        frames: [],
        summary: null,
        timeBases: ['sim'],
        timeBase: 'sim',
        fileName: name,
      };
      episodes.push(current);
    };
    for (const r of records) {
      if (r.record === 'header') {
        start(r);
      } else if (r.record === 'step') {
        if (!current) {
          warnings.push(`line ${r.__line}: step before any header (agents guessed)`);
          start({});
        }
        if (!isObject(r.states)) {
          warnings.push(`line ${r.__line}: step without states, skipped`);
          continue;
        }
        if (current.obstacleIds.length === 0 && current.frames.length === 0) {
          const ids = Object.keys(r.states);
          if (!(current.egoId in r.states) && ids.length) current.egoId = ids[0];
          current.obstacleIds = ids.filter((id) => id !== current.egoId);
        }
        const { ego, obstacles } = frameStates(r.states, current.egoId, current.obstacleIds);
        if (!ego) {
          warnings.push(`line ${r.__line}: step without the ego's state (${current.egoId}), skipped`);
          continue;
        }
        const k = isNum(r.k) ? r.k : current.frames.length;
        const t = isNum(r.t_s) ? r.t_s : k * current.dt;
        // An episode file's time is simulated (its t_s, or k dt): tSim is what setTimeBase picks.
        current.frames.push({
          k,
          t,
          tSim: t,
          tWall: null,
          ego,
          obstacles,
          request: isObject(r.request) ? r.request : null,
          response: isObject(r.response) ? r.response : null,
        });
      } else if (r.record === 'summary') {
        if (current) current.summary = r;
        else warnings.push(`line ${r.__line}: summary before any header, ignored`);
      } else {
        warnings.push(`line ${r.__line}: unknown record kind ${JSON.stringify(r.record)}, ignored`);
      }
    }
    const usable = episodes.filter((e) => e.frames.length > 0);
    if (episodes.length > usable.length)
      warnings.push(`${episodes.length - usable.length} episode(s) without steps left out`);
    if (!usable.length) throw new DataError(`${name}: no episode with steps in this file`);
    usable.forEach((e, n) => {
      e.indexInFile = n;
      const h = e.header;
      const parts = [h.scenario, h.planner, (h.behaviors || []).join('+')];
      if (h.epsilon !== undefined && h.epsilon !== null) parts.push(`ε=${h.epsilon}`);
      if (h.seed !== undefined) parts.push(`seed ${h.seed}`);
      e.label = `${name} #${n + 1}: ${parts.filter((p) => p !== undefined && p !== '').join(', ')} (${e.frames.length} steps)`;
    });
    return { episodes: usable, warnings };
  }

  // Client sessions of service log records: grouped by client_id in seq order, and split where
  // the ego jumps back (a new run of the same client) or the client was silent for gapSeconds.
  function sessionsFromLog(records, gapSeconds = 60) {
    const byClient = new Map();
    for (const r of records) {
      if (!isPlanRecord(r)) continue;
      const c = String(r.client_id || 'unknown client');
      if (!byClient.has(c)) byClient.set(c, []);
      byClient.get(c).push(r);
    }
    const sessions = [];
    for (const [client, list] of byClient) {
      list.sort((a, b) => (a.seq || 0) - (b.seq || 0));
      let cur = null;
      let prev = null;
      for (const r of list) {
        const ego = stateOf(r.request.ego);
        if (!ego) continue;
        const time = Date.parse(r.time);
        const jumpBack = prev && ego[0] < prev.ego[0] - 1.0;
        const silent =
          prev && Number.isFinite(time) && Number.isFinite(prev.time) && time - prev.time > gapSeconds * 1000;
        if (!cur || jumpBack || silent) {
          cur = { client, records: [] };
          sessions.push(cur);
        }
        cur.records.push(r);
        prev = { ego, time };
      }
    }
    return sessions.map((s) => sessionEpisode(s.client, s.records));
  }

  // The step number a client gave a request in its id ("scenario1-12", "drive-12"): drcmpc-client
  // drive (the simulator) names each request "<scenario>-<k>".
  function requestStep(r) {
    const m = /(?:^|[^0-9])(\d{1,9})$/.exec(String(r.request.request_id ?? ''));
    return m ? Number(m[1]) : null;
  }

  // Whether a session's plans are consecutive closed-loop steps: numbered k, k+1, ... by their
  // request ids, or each ego where the previous plan's first step put it (within 0.3 m).
  function consecutiveSteps(records) {
    const steps = records.map(requestStep);
    if (steps.every((n, k) => n !== null && (k === 0 || n === steps[k - 1] + 1))) return steps;
    const chained = records.every((r, k) => {
      if (k === 0) return true;
      const prev = records[k - 1].response.states;
      const ego = stateOf(r.request.ego);
      return Array.isArray(prev) && isPoint(prev[1]) && ego && Math.hypot(ego[0] - prev[1][0], ego[1] - prev[1][1]) < 0.3;
    });
    return chained ? records.map((r, k) => k) : null;
  }

  // Playback time of a session: 'sim' (simulated time k dt, for consecutive steps) or 'wall'
  // (the log's time since the session's first plan).
  function setTimeBase(ep, base) {
    const b = base === 'sim' && ep.timeBases.includes('sim') ? 'sim' : ep.timeBases.includes('wall') ? 'wall' : 'sim';
    ep.timeBase = b;
    // A frame without the chosen base keeps the time it has (never undefined: every chart and
    // the step label read f.t).
    for (const f of ep.frames) {
      const t = b === 'sim' ? f.tSim : f.tWall;
      if (isNum(t)) f.t = t;
    }
    return ep;
  }

  function sessionEpisode(client, records) {
    const t0 = Date.parse(records[0].time);
    const ids = [];
    for (const r of records)
      for (const o of Array.isArray(r.request.obstacles) ? r.request.obstacles : [])
        if (isObject(o) && !ids.includes(String(o.id))) ids.push(String(o.id));
    const steps = consecutiveSteps(records);
    const frames = records.map((r, k) => {
      const obstacles = {};
      for (const o of Array.isArray(r.request.obstacles) ? r.request.obstacles : []) {
        const s = stateOf(o);
        if (s) obstacles[String(o.id)] = s;
      }
      const time = Date.parse(r.time);
      const n = steps ? steps[k] : k;
      return {
        k: n,
        seq: r.seq,
        t: 0,
        tSim: n * DEFAULT_DT_S,
        tWall: Number.isFinite(time) && Number.isFinite(t0) ? (time - t0) / 1000 : null,
        ego: stateOf(r.request.ego),
        obstacles,
        request: r.request,
        response: r.response,
      };
    });
    const wall = frames.every((f) => f.tWall !== null);
    const planners = [...new Set(records.map((r) => r.response.planner || r.request.planner))];
    const first = records[0].seq;
    const last = records[records.length - 1].seq;
    const dReq = records.find((r) => isNum(r.request.d_safe));
    const ep = {
      label: `${client}: ${planners.join('+')}, ${records.length} plan(s), seq ${first}–${last}`,
      source: 'service',
      client,
      header: null,
      dt: DEFAULT_DT_S,
      dSafe: dReq ? dReq.request.d_safe : DEFAULT_D_SAFE_M2,
      egoId: 'ego',
      obstacleIds: ids,
      frames,
      summary: null,
      // Simulated time only where the steps are consecutive; wall time whenever the log has it.
      timeBases: [...(steps ? ['sim'] : []), ...(wall ? ['wall'] : [])],
      timeBase: null,
    };
    if (!ep.timeBases.length) ep.timeBases = ['sim'];
    return setTimeBase(ep, 'sim');
  }

  // Any JSON Lines file the dashboard can play: an episode log, or a service log file.
  function episodesFromFile(text, name) {
    const { records, bad, torn } = parseJsonLines(text, name);
    const warnings = bad.slice(0, 5).map((b) => `line ${b.line}: ${b.reason}`);
    if (bad.length > 5) warnings.push(`... and ${bad.length - 5} more bad line(s)`);
    if (torn) warnings.push('the last line is unterminated (a torn write) and was skipped');
    if (!records.length) {
      const why = bad.length ? `: ${warnings[0]}` : ' (empty file)';
      throw new DataError(`${name}: no JSON records${why}`);
    }
    const plans = records.filter(isPlanRecord);
    const episodic = records.filter((r) => ['header', 'step', 'summary'].includes(r.record));
    if (plans.length && plans.length >= episodic.length) {
      const sessions = sessionsFromLog(plans);
      if (!sessions.length) throw new DataError(`${name}: plan records without ego states`);
      for (const s of sessions) s.label = `${name}: ${s.label}`;
      return { episodes: sessions, warnings };
    }
    if (!episodic.length)
      throw new DataError(
        `${name}: neither an episode log (header/step/summary records) nor a service log (plan records)` +
          (warnings.length ? `; ${warnings.join('; ')}` : ''),
      );
    const out = episodesFromEpisodeRecords(records, name);
    return { episodes: out.episodes, warnings: warnings.concat(out.warnings) };
  }

  // The distance between the ego and each obstacle over an episode's frames.
  function episodeDistances(ep) {
    return ep.obstacleIds.map((id) => ({
      id,
      t: ep.frames.map((f) => f.t),
      d: ep.frames.map((f) =>
        f.ego && f.obstacles[id] ? Math.hypot(f.ego[0] - f.obstacles[id][0], f.ego[1] - f.obstacles[id][1]) : null,
      ),
    }));
  }

  // --- re-running a run ------------------------------------------------------------------------

  // drcmpc simulate's --seed takes at most this (cli/cmd_simulate.cpp); a study's run seeds use
  // all 64 bits, so a study run is re-run by the study itself.
  const SIMULATE_MAX_SEED = '999999999999999999';
  const shellWord = (s) => (/^[A-Za-z0-9_.,:/@=+-]+$/.test(String(s)) ? String(s) : `'${String(s).replace(/'/g, "'\\''")}'`);
  const digitsAtMost = (a, b) => a.length < b.length || (a.length === b.length && a <= b);

  // A study's run, by its key: without its row the study (which resumes) runs it again and
  // rewrites its log runs/KEY.jsonl. STUDY_DIR is the folder of summary.json.
  function studyRerunCommand(key, study) {
    const config = study ? `config/studies/${shellWord(study)}.json` : 'STUDY.json';
    return `rm STUDY_DIR/rows/${shellWord(key)}.json && build/bin/drcmpc study --config ${config} --out STUDY_DIR`;
  }

  // The command that runs an episode file's episode again, from its header: drcmpc simulate
  // with the same scenario, planner, behaviour, radius, seed, steps and model; a study's run log
  // (runs/KEY.jsonl, whose seed simulate cannot take) by the study. null when the header does
  // not say enough.
  function episodeRerunCommand(header, fileName) {
    if (!isObject(header) || header.seed === undefined || header.seed === null) return null;
    const seed = String(header.seed);
    if (!/^\d+$/.test(seed)) return null;
    const key = /^(.+)\.jsonl$/.exec(String(fileName || '').split('/').pop() || '');
    if (!digitsAtMost(seed, SIMULATE_MAX_SEED))
      return key ? studyRerunCommand(key[1], null) : null;
    if (typeof header.scenario !== 'string' || typeof header.planner !== 'string') return null;
    const args = ['build/bin/drcmpc simulate', `--scenario config/scenarios/${shellWord(header.scenario)}.json`,
      `--planner ${shellWord(header.planner)}`];
    const behaviors = Array.isArray(header.behaviors) ? [...new Set(header.behaviors)] : [];
    if (behaviors.length === 1) args.push(`--behavior ${shellWord(behaviors[0])}`);
    if (header.epsilon !== null && header.epsilon !== undefined) args.push(`--epsilon ${shellWord(header.epsilon)}`);
    args.push(`--seed ${seed}`);
    if (isNum(header.steps)) args.push(`--steps ${header.steps}`);
    if (isObject(header.model) && header.model.name)
      args.push(`--store models --model ${shellWord(header.model.name)}${header.model.version ? '@' + header.model.version : ''}`);
    args.push('--out rerun.jsonl');
    return args.join(' ');
  }

  // --- study -----------------------------------------------------------------------------------

  const PLANNER_ORDER = { nmpc: 0, cmpc: 1, drcmpc: 2 };

  // summary.json of `drcmpc study` (study/study_outputs.h). Rows that lack what the views need
  // are left out and counted; a file that is not a summary is an error.
  function parseStudySummary(text, name) {
    // Seeds are 64-bit integers, beyond a double's 53 bits: kept as strings of their digits.
    const j = parseJson(text, name);
    if (!isObject(j)) throw new DataError(`${name}: not a study summary (the top level is not an object)`);
    if (!Array.isArray(j.rows))
      throw new DataError(`${name}: not a study summary (no "rows" array; expected summary.json of drcmpc study)`);
    const warnings = [];
    if (typeof j.format !== 'string' || !j.format.startsWith('drcmpc-study-summary/'))
      warnings.push(`format is ${JSON.stringify(j.format)}, expected "drcmpc-study-summary/1"`);
    const rows = [];
    const failed = [];
    const skipped = [];
    j.rows.forEach((r, k) => {
      if (!isObject(r)) return skipped.push(`rows[${k}]: not an object`);
      for (const f of ['planner', 'behavior'])
        if (typeof r[f] !== 'string') return skipped.push(`rows[${k}]: ${f} missing`);
      if (r.failed) return failed.push(r);
      if (!isNum(r.min_distance_any_m)) return skipped.push(`rows[${k}] (${r.key}): min_distance_any_m missing`);
      if (!isObject(r.solve_ms) || !isNum(r.solve_ms.median))
        return skipped.push(`rows[${k}] (${r.key}): solve_ms.median missing`);
      rows.push(r);
    });
    if (skipped.length) warnings.push(`${skipped.length} row(s) left out: ${skipped.slice(0, 3).join('; ')}${skipped.length > 3 ? '; ...' : ''}`);
    if (!rows.length && !failed.length) throw new DataError(`${name}: the summary has no usable rows`);
    const dSafe = rows.find((r) => isNum(r.d_safe_m2));
    return {
      study: typeof j.study === 'string' ? j.study : name,
      complete: j.complete === true,
      format: j.format,
      rows,
      failed,
      warnings,
      dSafe: dSafe ? dSafe.d_safe_m2 : DEFAULT_D_SAFE_M2,
    };
  }

  // The planner setting of a row, as a label and a sort key (NMPC, CMPC, DRCMPC by epsilon).
  // withScenario: the scenario first ("I · cmpc"), so that pooled scenarios get boxes of their own.
  function settingOf(r, withScenario = false) {
    let label = r.planner;
    if (r.planner === 'drcmpc')
      label += r.epsilon === null || r.epsilon === undefined ? ' ε=default' : ` ε=${r.epsilon}`;
    if (r.ns_sweep && r.n_s) label += ` N_s=${r.n_s}`;
    const key = [PLANNER_ORDER[r.planner] ?? 9, r.ns_sweep ? 1 : 0, isNum(r.epsilon) ? r.epsilon : -1, r.n_s || 0];
    if (!withScenario) return { label, key };
    const scenario = String(r.scenario_label || r.scenario || '?');
    return { label: `${scenario} · ${label}`, key: [String(r.scenario || scenario), ...key] };
  }
  function compareKeys(a, b) {
    for (let k = 0; k < a.length; ++k) if (a[k] !== b[k]) return a[k] < b[k] ? -1 : 1;
    return 0;
  }

  // Settings (x categories) and behaviours (box colours) present in rows, in display order.
  function studyAxes(rows, withScenario = false) {
    const settings = new Map();
    for (const r of rows) {
      const s = settingOf(r, withScenario);
      if (!settings.has(s.label)) settings.set(s.label, s.key);
    }
    const order = ['neutral', 'cooperative', 'adversarial', 'constant_velocity'];
    const behaviors = [...new Set(rows.map((r) => r.behavior))].sort(
      (a, b) => (order.indexOf(a) + 1 || 99) - (order.indexOf(b) + 1 || 99) || a.localeCompare(b),
    );
    return {
      settings: [...settings.entries()].sort((a, b) => compareKeys(a[1], b[1])).map((e) => e[0]),
      behaviors,
    };
  }

  function scenariosOf(rows) {
    const m = new Map();
    for (const r of rows) {
      const id = r.scenario || r.scenario_label || '?';
      if (!m.has(id)) m.set(id, r.scenario_label ? `${r.scenario_label} (${r.scenario})` : id);
    }
    return [...m.entries()].map(([id, label]) => ({ id, label }));
  }

  function median(xs) {
    const s = xs.filter(isNum).sort((a, b) => a - b);
    if (!s.length) return null;
    const m = Math.floor(s.length / 2);
    return s.length % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]);
  }

  // Runs, violations and distances per scenario x setting x behaviour.
  function violationTable(rows) {
    const groups = new Map();
    for (const r of rows) {
      const setting = settingOf(r);
      const id = `${r.scenario}|${setting.label}|${r.behavior}`;
      if (!groups.has(id))
        groups.set(id, {
          scenario: r.scenario_label || r.scenario,
          setting: setting.label,
          sortKey: setting.key,
          behavior: r.behavior,
          runs: 0,
          violations: 0,
          distances: [],
          violating: [],
        });
      const g = groups.get(id);
      g.runs += 1;
      g.distances.push(r.min_distance_any_m);
      if (r.violation) {
        g.violations += 1;
        g.violating.push(r);
      }
    }
    return [...groups.values()]
      .map((g) => ({
        ...g,
        minDistance: Math.min(...g.distances),
        medianDistance: median(g.distances),
        rate: g.violations / g.runs,
      }))
      .sort(
        (a, b) =>
          String(a.scenario).localeCompare(String(b.scenario)) ||
          compareKeys(a.sortKey, b.sortKey) ||
          a.behavior.localeCompare(b.behavior),
      );
  }

  // RFC 4180-ish CSV: quoted fields with doubled quotes, CRLF or LF.
  function parseCsv(text) {
    const rows = [];
    let row = [];
    let field = '';
    let quoted = false;
    for (let k = 0; k < text.length; ++k) {
      const c = text[k];
      if (quoted) {
        if (c === '"') {
          if (text[k + 1] === '"') {
            field += '"';
            ++k;
          } else quoted = false;
        } else field += c;
      } else if (c === '"') quoted = true;
      else if (c === ',') {
        row.push(field);
        field = '';
      } else if (c === '\n' || c === '\r') {
        if (c === '\r' && text[k + 1] === '\n') ++k;
        row.push(field);
        rows.push(row);
        row = [];
        field = '';
      } else field += c;
    }
    if (field !== '' || row.length) {
      row.push(field);
      rows.push(row);
    }
    return rows.filter((r) => !(r.length === 1 && r[0] === ''));
  }

  const MMD_COLUMNS = ['scenario_label', 'scenario', 'behavior_a', 'behavior_b', 'n_a', 'n_b', 'length_scale',
    'mmd2_biased', 'mmd_biased', 'mmd2_unbiased', 'planners'];
  const MMD_NUMERIC = new Set(['n_a', 'n_b', 'length_scale', 'mmd2_biased', 'mmd_biased', 'mmd2_unbiased']);

  function parseMmdCsv(text, name) {
    const table = parseCsv(text);
    if (!table.length) throw new DataError(`${name}: empty file`);
    const header = table[0].map((h) => h.trim());
    const missing = MMD_COLUMNS.filter((c) => c !== 'planners' && !header.includes(c));
    if (missing.length)
      throw new DataError(`${name}: not an MMD table (columns missing: ${missing.join(', ')})`);
    const warnings = [];
    const rows = [];
    table.slice(1).forEach((cells, n) => {
      if (cells.length !== header.length) {
        warnings.push(`line ${n + 2}: ${cells.length} fields, expected ${header.length}; left out`);
        return;
      }
      const r = {};
      header.forEach((h, k) => {
        r[h] = MMD_NUMERIC.has(h) ? (cells[k] === '' ? null : Number(cells[k])) : cells[k];
      });
      rows.push(r);
    });
    return { rows, warnings };
  }

  // The claims table of a study's report (drcmpc report DIR writes DIR/report/report.md, its
  // "Claims of the paper" section: claim | statement | evidence | verdict).
  function parseClaimsMarkdown(text, name) {
    const lines = String(text).split('\n');
    const start = lines.findIndex((l) => /^##\s+Claims/.test(l));
    if (start < 0) throw new DataError(`${name}: no "## Claims" section (expected report.md of drcmpc report)`);
    const rows = [];
    let header = null;
    for (let n = start + 1; n < lines.length; ++n) {
      const l = lines[n].trim();
      if (/^##\s/.test(l)) break;
      if (!l.startsWith('|')) {
        if (header && rows.length) break;
        continue;
      }
      // Cells split on | not escaped as \|.
      const cells = l.replace(/^\||\|$/g, '').split(/(?<!\\)\|/).map((c) => c.trim().replace(/\\\|/g, '|'));
      if (!header) header = cells;
      else if (!cells.every((c) => /^:?-+:?$/.test(c))) rows.push({ id: cells[0], statement: cells[1] || '', evidence: cells[2] || '', verdict: cells[3] || '' });
    }
    if (!rows.length) throw new DataError(`${name}: the Claims section has no table rows`);
    return rows;
  }

  // The epsilon dial: DRCMPC runs by epsilon (per scenario when asked), each run's minimum
  // distance and the share of its steps that fell back to braking. null when fewer than two
  // epsilons.
  function epsilonDial(rows) {
    const dr = rows.filter((r) => r.planner === 'drcmpc' && isNum(r.epsilon) && !r.ns_sweep);
    const eps = [...new Set(dr.map((r) => r.epsilon))].sort((a, b) => a - b);
    if (eps.length < 2) return null;
    const share = (r) => {
      const st = isObject(r.statuses) ? r.statuses : {};
      const total = Object.values(st).reduce((a, b) => a + (isNum(b) ? b : 0), 0) || r.steps || 0;
      return total ? (isNum(st.fallback) ? st.fallback : 0) / total : null;
    };
    return {
      epsilons: eps,
      runs: dr.map((r) => ({ key: r.key, epsilon: r.epsilon, behavior: r.behavior, distance: r.min_distance_any_m, fallbackShare: share(r) })),
      perEpsilon: eps.map((e) => {
        const mine = dr.filter((r) => r.epsilon === e);
        const shares = mine.map(share).filter(isNum);
        return { epsilon: e, runs: mine.length, medianDistance: median(mine.map((r) => r.min_distance_any_m)),
          fallbackShare: shares.length ? shares.reduce((a, b) => a + b, 0) / shares.length : null };
      }),
    };
  }

  // --- models ----------------------------------------------------------------------------------

  // Per-step facts of a model file: the file's own steps (N_s, length scales, epsilon) joined
  // with its training report (metadata.steps: held-out errors and the calibrated epsilon).
  function modelSteps(model) {
    if (!isObject(model) || !Array.isArray(model.steps))
      throw new DataError('the model file has no "steps" array (not a drcmpc-ckme/1 model?)');
    const meta = isObject(model.metadata) && Array.isArray(model.metadata.steps) ? model.metadata.steps : null;
    const metaByI = new Map();
    for (const m of meta || []) if (isObject(m) && isNum(m.i)) metaByI.set(m.i, m);
    const steps = model.steps.map((s, k) => {
      const i = isNum(s.i) ? s.i : k + 1;
      const m = metaByI.get(i) || {};
      return {
        i,
        ns: Array.isArray(s.Z) ? s.Z.length : null,
        inputLengthScale: s.input_length_scale,
        outputLengthScale: s.output_length_scale,
        epsilon: isNum(s.epsilon) ? s.epsilon : null,
        pairs: m.pairs ?? null,
        testPairs: m.test_pairs ?? null,
        mseSelected: isNum(m.mse_selected_m2) ? m.mse_selected_m2 : null,
        mseRandomMedian: isNum(m.mse_random_median_m2) ? m.mse_random_median_m2 : null,
        mseConstantVelocity: isNum(m.mse_constant_velocity_m2) ? m.mse_constant_velocity_m2 : null,
        epsilonCalibrated: isNum(m.epsilon) ? m.epsilon : null,
      };
    });
    return { steps, hasReport: meta !== null && metaByI.size > 0, metadata: isObject(model.metadata) ? model.metadata : null };
  }

  return {
    DEFAULT_D_SAFE_M2,
    DEFAULT_DT_S,
    DataError,
    parseJson,
    parseJsonLines,
    predictorLabel,
    planView,
    stepRows,
    isPlanRecord,
    logSummary,
    episodesFromEpisodeRecords,
    sessionsFromLog,
    episodesFromFile,
    episodeDistances,
    setTimeBase,
    parseJsonExact,
    studyRerunCommand,
    episodeRerunCommand,
    parseStudySummary,
    settingOf,
    studyAxes,
    scenariosOf,
    median,
    violationTable,
    parseCsv,
    parseMmdCsv,
    modelSteps,
    attemptsOf,
    finalRung,
    rungFamily,
    shortLabels,
    stepCsv,
    episodeKey,
    nearestFrame,
    episodeMinDistances,
    parseClaimsMarkdown,
    epsilonDial,
  };
});
