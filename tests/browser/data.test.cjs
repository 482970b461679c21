// Unit tests of dashboard/js/data.js (pure functions, no browser): node --test.
'use strict';
const test = require('node:test');
const assert = require('node:assert/strict');
const path = require('node:path');
const fs = require('node:fs');
const D = require(path.join(__dirname, '../../dashboard/js/data.js'));
const F = require(path.join(__dirname, '../../dashboard/js/figures.js'));
const S = require(path.join(__dirname, '../../dashboard/js/svg.js'));

const N = 3;
function response(planner = 'cmpc') {
  return {
    request_id: 'r', status: 'solved', planner, message: 'ok', model: { name: 'fixture', version: 1 },
    controls: [[0, 0], [0, 0], [0, 0]],
    states: [[0, 0.5, 0, 10], [1, 0.5, 0, 10], [2, 0.6, 0, 10], [3, 0.7, 0, 10]],
    obstacles: [{ id: 'obstacle-1', predictor: 'ckme', predicted: [[10.1, 0.5], [10.2, 0.5], [10.3, 0.5]] }],
    risk: [[-1, null, 0.5]], iterations: 12, solve_ms: 4.2, cost: 0.1, solver_status: 'solved', warm_started: false,
  };
}
const request = { ego: { px: 0, py: 0.5, theta: 0, v: 10 }, obstacles: [{ id: 'obstacle-1', px: 10, py: 0.5, theta: 0, v: 1 }] };

test('planView: ego plan of N+1 states, one prediction of N points per obstacle', () => {
  const v = D.planView(request, response());
  assert.equal(v.plan.length, N + 1);
  assert.equal(v.obstacles.length, 1);
  assert.equal(v.obstacles[0].predicted.length, N);
  assert.deepEqual(v.obstacles[0].now.slice(0, 2), [10, 0.5]);
  assert.equal(v.obstacles[0].predictorLabel, 'CKME');
  assert.equal(v.dSafe, 0.5); // the planner default when the request has none
  assert.deepEqual(v.problems, []);
});

test('planView never throws on junk and says what is missing', () => {
  const v = D.planView(null, { states: [[1, 2], 'x'], obstacles: [7] });
  assert.ok(v.problems.includes('request missing'));
  assert.ok(v.problems.some((p) => p.includes('states')));
  assert.equal(v.plan.length, 1);
});

test('stepRows: planned distance and bounds per step; null bound is -inf', () => {
  const rows = D.stepRows(D.planView(request, response('drcmpc')));
  assert.equal(rows.length, N);
  // step 1: ego (1, 0.5), obstacle (10.1, 0.5): 9.1 m apart
  assert.ok(Math.abs(rows[0].obs[0].distance - 9.1) < 1e-12);
  assert.equal(rows[1].obs[0].risk, null);
});

test('liveRoadSpec and its SVG: roles and point counts', () => {
  const spec = F.liveRoadSpec(D.planView(request, response()));
  const ego = spec.series.filter((t) => t.role === 'ego-plan');
  const pred = spec.series.filter((t) => t.role === 'prediction');
  assert.equal(ego.length, 1);
  assert.equal(ego[0].points.length, N + 1);
  assert.equal(pred.length, 1);
  assert.equal(pred[0].points.length, N);
  // 1 circle now + N predicted circles, radius sqrt(0.5)
  assert.equal(spec.circles.length, 1 + N);
  assert.ok(spec.circles.every((c) => Math.abs(c.r - Math.sqrt(0.5)) < 1e-12));
  const svg = S.road(spec, 900);
  assert.match(svg, /data-role="ego-plan" data-points="4"/);
  assert.match(svg, /data-role="prediction" data-points="3"/);
  assert.equal((svg.match(/class="safety"/g) || []).length, 1 + N);
  // Equal scales: one metre is as many pixels across as up (data-scale).
  const scale = Number(/data-scale="([\d.]+)"/.exec(svg)[1]);
  const circle = /class="safety" cx="[\d.]+" cy="[\d.]+" rx="([\d.]+)" ry="([\d.]+)"/.exec(svg);
  assert.ok(Math.abs(Number(circle[1]) - Math.sqrt(0.5) * scale) < 0.01);
  assert.equal(circle[1], circle[2], 'round');
  // Unequal scales: y fills the height asked for; zoom 2 halves the x range about its centre.
  const wide = { ...spec, xRange: [0, 90] };
  const u = S.road(wide, 900, { equal: false, height: 260, view: { zoom: 2, dx: 5, dy: 0 } });
  assert.match(u, /data-x-range="27.5,72.5"/);
  assert.match(u, /data-equal="false"/);
  const surface = Number(/class="road-surface" x="[\d.]+" y="[-\d.]+" width="[\d.]+" height="([\d.]+)"/.exec(u)[1]);
  assert.ok(surface > 100, `the road is ${surface} px high, not a sliver`);
});

test('parseJsonExact: 64-bit integers survive as their digits; doubles and strings unchanged', () => {
  const j = D.parseJsonExact('{"seed": 5948829012792328039, "small": 12, "x": [0.30000000000000004, 1e300], "s": "9007199254740993,"}');
  assert.equal(j.seed, '5948829012792328039');
  assert.equal(j.small, 12);
  assert.deepEqual(j.x, [0.30000000000000004, 1e300]);
  assert.equal(j.s, '9007199254740993,');
  const ep = D.episodesFromFile('{"record":"header","scenario":"scenario1","planner":"cmpc","agents":["ego","o"],"behaviors":["neutral"],' +
    '"epsilon":null,"seed":999999999999999999,"steps":2}\n{"record":"step","k":0,"states":{"ego":[0,0.5,0,10],"o":[5,0.5,0,1]}}\n', 'sim.jsonl');
  assert.equal(ep.episodes[0].header.seed, '999999999999999999');
  assert.equal(D.episodeRerunCommand(ep.episodes[0].header, 'sim.jsonl'),
    'build/bin/drcmpc simulate --scenario config/scenarios/scenario1.json --planner cmpc --behavior neutral --seed 999999999999999999 --steps 2 --out rerun.jsonl');
  // A study's run seed is beyond simulate's --seed: the study re-runs it.
  assert.match(D.episodeRerunCommand({ ...ep.episodes[0].header, seed: '5948829012792328039' }, 'scenario1.cmpc.neutral.r003.jsonl'),
    /^rm STUDY_DIR\/rows\/scenario1\.cmpc\.neutral\.r003\.json && build\/bin\/drcmpc study /);
});

test('riskSpec: a symmetric log axis sets a nearly active bound apart from 0 next to -80', () => {
  const view = { risk: [[-0.0018, -0.002], [-80, -60]], obstacles: [{ id: 'a' }, { id: 'b' }] };
  const spec = F.riskSpec(view);
  assert.match(spec.yLabel, /m²/);
  const svg = S.lineChart(spec, 600, 230);
  assert.match(svg, /data-y-scale="symlog"/);
  const zero = Number(/class="hline" x1="[\d.]+" x2="[\d.]+" y1="([\d.]+)"/.exec(svg)[1]);
  const near = /data-obstacle="a"[^>]*>.*?<circle cx="[\d.]+" cy="([\d.]+)"/.exec(svg);
  assert.ok(Number(near[1]) - zero > 15, `-0.0018 is ${Number(near[1]) - zero} px below the 0 line`);
});

test('sessions: simulated time for consecutive steps, the log time as the other choice', () => {
  const rec = (seq, k, px) => ({ record: 'plan', seq, time: `2025-01-01T00:00:0${seq}.000Z`, client_id: 'c',
    request: { ...request, request_id: `drive-${k}`, ego: { ...request.ego, px } }, response: response() });
  const [ep] = D.sessionsFromLog([rec(1, 4, 0), rec(2, 5, 1), rec(3, 6, 2)]);
  assert.deepEqual(ep.timeBases, ['sim', 'wall']);
  assert.deepEqual(ep.frames.map((f) => Number(f.t.toFixed(6))), [0.4, 0.5, 0.6]);
  D.setTimeBase(ep, 'wall');
  assert.deepEqual(ep.frames.map((f) => f.t), [0, 1, 2]);
});

test('study settings: with all scenarios, per scenario', () => {
  const r = { planner: 'cmpc', scenario: 'scenario2', scenario_label: 'II', behavior: 'neutral' };
  assert.equal(D.settingOf(r).label, 'cmpc');
  assert.equal(D.settingOf(r, true).label, 'II · cmpc');
});

test('lineChart: null points break the line; ticks are round numbers', () => {
  const svg = S.lineChart({ series: [{ role: 'r', color: '#000', line: 'solid', points: [[1, 1], [2, 2], null, [4, 1], [5, 3]] }] }, 400, 200);
  assert.equal((svg.match(/<polyline/g) || []).length, 2);
  assert.deepEqual(S.ticks(0, 1, 5), [0, 0.2, 0.4, 0.6, 0.8, 1]);
  assert.deepEqual(S.ticks(-0.35, 1.1, 3), [0, 0.5, 1]);
});

test('parseJsonLines: torn last line skipped, bad middle line reported by number', () => {
  const r = D.parseJsonLines('{"a":1}\nnot json\n{"b":2}\n{"c":', 'f.jsonl');
  assert.equal(r.records.length, 2);
  assert.equal(r.torn, 1);
  assert.deepEqual(r.bad.map((b) => b.line), [2]);
});

test('episodesFromFile: episode log with header, steps and summary', () => {
  const lines = [
    { record: 'header', format: 'drcmpc-episode/1', scenario: 'scenario1', planner: 'nmpc', agents: ['ego', 'obstacle-1'],
      behaviors: ['neutral'], dt_s: 0.1, d_safe_m2: 0.5, steps: 2, seed: 1 },
    { record: 'step', k: 0, t_s: 0, states: { ego: [0, 0.5, 0, 10], 'obstacle-1': [10, 0.5, 0, 1] }, request, response: response() },
    { record: 'step', k: 1, t_s: 0.1, states: { ego: [1, 0.5, 0, 10], 'obstacle-1': [10.1, 0.5, 0, 1] }, request, response: response() },
    { record: 'summary', steps: 2, min_distance_m: { 'obstacle-1': 9.1 }, violation: false, statuses: { solved: 2 } },
  ];
  const { episodes, warnings } = D.episodesFromFile(lines.map((l) => JSON.stringify(l)).join('\n') + '\n', 'e.jsonl');
  assert.equal(episodes.length, 1);
  assert.deepEqual(warnings, []);
  assert.equal(episodes[0].frames.length, 2);
  assert.deepEqual(episodes[0].obstacleIds, ['obstacle-1']);
  assert.equal(episodes[0].summary.violation, false);
  const spec = F.playbackRoadSpec(episodes[0], 1, D.planView(request, response()));
  assert.equal(spec.series.find((t) => t.role === 'ego-path').points.length, 2);
});

test('episodesFromFile: malformed files give a message naming the file', () => {
  assert.throws(() => D.episodesFromFile('', 'empty.jsonl'), /empty.jsonl: no JSON records \(empty file\)/);
  assert.throws(() => D.episodesFromFile('hello\nworld\n', 'x.jsonl'), /x.jsonl: no JSON records: line 1: not JSON/);
  assert.throws(() => D.episodesFromFile('{"a":1}\n', 'y.jsonl'), /neither an episode log/);
  assert.throws(() => D.episodesFromFile('{"record":"header","agents":["ego"]}\n', 'z.jsonl'), /no episode with steps/);
});

test('sessionsFromLog: grouped by client, split where the ego jumps back', () => {
  const rec = (seq, client, px) => ({ record: 'plan', seq, time: `2025-01-01T00:00:0${seq}.000Z`, client_id: client,
    request: { ...request, ego: { ...request.ego, px } }, response: response() });
  const s = D.sessionsFromLog([rec(1, 'a', 0), rec(2, 'b', 0), rec(3, 'a', 5), rec(4, 'a', 0), rec(5, 'b', 1)]);
  assert.deepEqual(s.map((e) => [e.client, e.frames.map((f) => f.seq)]), [['a', [1, 3]], ['a', [4]], ['b', [2, 5]]]);
  assert.equal(s[0].frames[1].t, 2); // seconds since the session's first record
});

test('study summary: the fixture parses; settings ordered NMPC, CMPC, DRCMPC by epsilon', () => {
  const text = fs.readFileSync(path.join(__dirname, 'fixtures/study/summary.json'), 'utf8');
  const s = D.parseStudySummary(text, 'summary.json');
  assert.ok(s.rows.length > 0);
  const axes = D.studyAxes(s.rows);
  assert.deepEqual(axes.settings.slice(0, 2), ['nmpc', 'cmpc']);
  assert.ok(axes.settings[2].startsWith('drcmpc ε='));
  const eps = axes.settings.slice(2).map((l) => Number(l.split('=')[1]));
  assert.deepEqual(eps, [...eps].sort((a, b) => a - b));
  const v = D.violationTable(s.rows);
  assert.equal(v.reduce((n, g) => n + g.runs, 0), s.rows.length);
});

test('study summary: malformed input gives a message', () => {
  assert.throws(() => D.parseStudySummary('{', 's.json'), /s.json: not JSON/);
  assert.throws(() => D.parseStudySummary('[]', 's.json'), /not a study summary/);
  assert.throws(() => D.parseStudySummary('{"rows": [{"x": 1}]}', 's.json'), /no usable rows/);
});

test('mmd.csv: parsed with numbers; wrong columns refused', () => {
  const text = fs.readFileSync(path.join(__dirname, 'fixtures/study/mmd.csv'), 'utf8');
  const m = D.parseMmdCsv(text, 'mmd.csv');
  assert.ok(m.rows.length > 0);
  assert.equal(typeof m.rows[0].mmd2_unbiased, 'number');
  assert.throws(() => D.parseMmdCsv('a,b\n1,2\n', 'bad.csv'), /not an MMD table/);
  assert.deepEqual(D.parseCsv('a,"b,""c"""\r\n1,2\n'), [['a', 'b,"c"'], ['1', '2']]);
});

test('modelSteps: joins metadata.steps by step; a fixture model has no report', () => {
  const model = { steps: [{ i: 1, Z: [[0], [1]], epsilon: 0.1, input_length_scale: 1, output_length_scale: 0.1 }],
    metadata: { steps: [{ i: 1, pairs: 10, test_pairs: 3, mse_selected_m2: 0.2, mse_random_median_m2: 0.5, mse_constant_velocity_m2: 0.7, epsilon: 0.12 }] } };
  const s = D.modelSteps(model);
  assert.ok(s.hasReport);
  assert.equal(s.steps[0].ns, 2);
  assert.equal(s.steps[0].mseSelected, 0.2);
  assert.equal(D.modelSteps({ steps: [{ i: 1 }], metadata: { source: 'fixture' } }).hasReport, false);
  assert.throws(() => D.modelSteps({}), /no "steps" array/);
});

test('episode files keep their time under setTimeBase (issue 28: t was undefined for simulate and study files)', () => {
  const lines = [
    { record: 'header', agents: ['ego', 'obstacle-1'], dt_s: 0.1 },
    ...[0, 1, 2].map((k) => ({ record: 'step', k, t_s: k * 0.1, states: { ego: [k, 0.5, 0, 10], 'obstacle-1': [10, 0.5, 0, 1] } })),
  ].map((r) => JSON.stringify(r)).join('\n') + '\n';
  const { episodes } = D.episodesFromFile(lines, 'sim.jsonl');
  const ep = D.setTimeBase(episodes[0], 'sim');
  assert.deepEqual(ep.frames.map((f) => f.t), [0, 0.1, 0.2]);
  D.setTimeBase(ep, 'wall'); // a file has no wall time: the simulated one stays
  assert.deepEqual(ep.frames.map((f) => f.t), [0, 0.1, 0.2]);
  assert.equal(D.episodeKey(ep), 'sim.jsonl#1');
  assert.equal(D.nearestFrame(ep, 0.14), 1);
  const md = D.episodeMinDistances(ep);
  assert.ok(Math.abs(md.perObstacle[0].min - 8) < 1e-12 && md.violation === false);
});

test('the minimum distance counts the final states of the summary, as drcmpc simulate does (the playback showed more than the run row)', () => {
  // An episode that ends while the ego closes in: nearest after the last step, in final_states.
  const lines = [
    { record: 'header', agents: ['ego', 'obstacle-1'], dt_s: 0.1 },
    ...[0, 1, 2].map((k) => ({ record: 'step', k, t_s: k * 0.1, states: { ego: [k, 0.5, 0, 10], 'obstacle-1': [5, 0.5, 0, 0] } })),
    { record: 'summary', steps: 3, min_distance_m: { 'obstacle-1': 2 }, violation: false, statuses: { solved: 3 },
      final_states: { ego: [3, 0.5, 0, 10], 'obstacle-1': [5, 0.5, 0, 0] } },
  ].map((r) => JSON.stringify(r)).join('\n') + '\n';
  const ep = D.setTimeBase(D.episodesFromFile(lines, 'sim.jsonl').episodes[0], 'sim');
  const md = D.episodeMinDistances(ep);
  assert.equal(md.perObstacle[0].min, ep.summary.min_distance_m['obstacle-1']);
  assert.ok(md.perObstacle[0].atFinal && Math.abs(md.perObstacle[0].t - 0.3) < 1e-12);
  // Without a summary (a service session, an unfinished file), the frames alone.
  ep.summary = null;
  assert.equal(D.episodeMinDistances(ep).perObstacle[0].min, 3);
});

test('the dial\'s range and evaluation errors are read per obstacle and step', () => {
  const view = D.planView({ ego: { px: 0, py: 0.5, theta: 0, v: 10 }, obstacles: [{ id: 'a', px: 10, py: 0.5, theta: 0, v: 1 }] },
    { states: [[0, 0.5, 0, 10], [1, 0.5, 0, 10], [2, 0.5, 0, 10]], obstacles: [{ id: 'a', predictor: 'ckme', predicted: [[10.1, 0.5], [10.2, 0.5]] }],
      risk: [[-1, -2]], saturation_radius: [[0.75, null]], distance_to_distributions: [[0.125, 0.25]], dr_centre: 'embedding', dr_kernel_length: 1.5,
      attempts: [{ kind: 'cold', status: 'ok', iterations: 3, ms: 1, evaluation_errors: 4 }, { kind: 'warm', status: 'x', iterations: 1, ms: 1 }] });
  const rows = D.stepRows(view);
  assert.deepEqual(rows.map((r) => r.obs[0].saturationRadius), [0.75, null]);
  assert.deepEqual(rows.map((r) => r.obs[0].distanceToDistributions), [0.125, 0.25]);
  assert.equal(view.drCentre, 'embedding');
  assert.equal(view.drKernelLength, 1.5);
  assert.deepEqual(view.attempts.map((a) => a.evaluationErrors), [4, 0]);
  const csv = D.stepCsv(view).trim().split('\n');
  assert.ok(csv[0].endsWith(',saturation_radius,distance_to_distributions'));
  assert.ok(csv[1].endsWith(',0.75,0.125') && csv[2].endsWith(',,0.25'), csv.join(' | '));
});

test('attempts, final rung and its family', () => {
  const res = { attempts: [{ kind: 'cold', status: 'time_limit', iterations: 138, ms: 505, fallback_cause: { why: 'deadline' } },
    { kind: 'soft', status: 'ok', iterations: 30, ms: 100 }] };
  const a = D.attemptsOf(res);
  assert.equal(a.length, 2);
  assert.equal(a[0].fallbackCause, '{"why":"deadline"}');
  assert.equal(a[1].fallbackCause, null);
  assert.equal(D.finalRung(res), 'soft');
  assert.equal(D.finalRung({ attempts: [{ kind: 'cold', status: 'x' }] }), 'cold');
  assert.equal(D.finalRung({}), null);
  assert.deepEqual(['cold', 'warm_retry', 'widened_radius', 'soft_warm', 'braking', null].map(D.rungFamily),
    ['hard', 'hard', 'widened', 'soft', 'braking', 'unknown']);
});

test('shortLabels: short ids as they are, long ones cut and still distinct', () => {
  const long = 'x'.repeat(64);
  const l = D.shortLabels(['obstacle-1', long, long + 'y']);
  assert.equal(l[0], 'obstacle-1');
  assert.ok(l.every((s) => s.length <= 14));
  assert.equal(new Set(l).size, 3);
});

test('stepCsv: one line per step and obstacle; a vacuous bound is -inf', () => {
  const csv = D.stepCsv(D.planView(request, response('drcmpc'))).trim().split('\n');
  assert.equal(csv.length, 1 + N);
  assert.equal(csv[2].split(',')[7], '-inf');
  assert.equal(csv[1].split(',')[3], 'obstacle-1');
});

test('claims from report.md; the epsilon dial needs two radii', () => {
  const md = '# r\n\n## Claims of the paper\n\ntext\n\n| claim | statement | evidence (measured) | verdict |\n| --- | --- | --- | --- |\n' +
    '| 1a | NMPC collides | min 0.5 \\| 0.7 | holds |\n| 1b | CMPC barely | x | does not hold |\n\n## MMD\n| a | b |\n';
  const c = D.parseClaimsMarkdown(md, 'report.md');
  assert.deepEqual(c.map((r) => r.id), ['1a', '1b']);
  assert.equal(c[0].evidence, 'min 0.5 | 0.7');
  assert.throws(() => D.parseClaimsMarkdown('# nothing', 'r.md'), /no "## Claims" section/);
  const s = D.parseStudySummary(fs.readFileSync(path.join(__dirname, 'fixtures/study/summary.json'), 'utf8'), 'summary.json');
  const dial = D.epsilonDial(s.rows);
  assert.deepEqual(dial.epsilons, [0.05, 0.1, 0.2]);
  assert.ok(dial.perEpsilon.every((p) => p.runs > 0 && typeof p.medianDistance === 'number'));
  assert.equal(D.epsilonDial(s.rows.filter((r) => r.epsilon === 0.1 || r.planner !== 'drcmpc')), null);
});
