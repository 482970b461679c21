// Browser tests of the dashboard as a planning debugger (issue 28): offline playback of real
// `drcmpc simulate` and study run files, the solve ladder, the horizon scrubber, state in the URL,
// study runs opened in playback, the claims table and the epsilon dial, downloads, comparing two
// runs, tables that fit with four obstacles and 64-character ids, keyboard, dark mode. Debian's
// Chromium (headless, playwright-core) against a real drcmpc-service; every fixture is made here
// by the built binaries. Run by ctest as browser.dashboard_debugger, or by hand:
//   node --test tests/browser/debugger.test.mjs
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { Service, cliBin, launchBrowser, run, screenshotDir, sourceDir, studyWithReport, tearDown, watchConsole } from './harness.mjs';

const HORIZON = JSON.parse(fs.readFileSync(path.join(sourceDir, 'config/planner.json'), 'utf8')).horizon; // N
const fixtures = path.join(sourceDir, 'tests/browser/fixtures');
const SIZES = [{ width: 1280, height: 800 }, { width: 1920, height: 1080 }];

let service;
let browser;
let work;
let dashboard;
const timings = {};
fs.mkdirSync(screenshotDir, { recursive: true });

async function openPage(hash = '#live', viewport = { width: 1400, height: 900 }) {
  const page = await browser.newPage();
  await page.setViewportSize(viewport);
  const errors = watchConsole(page);
  await page.goto(`${service.url}/${hash}`);
  await page.waitForSelector('body[data-ready="1"]');
  return { page, errors };
}
// The screenshots of docs/dashboard.md (docs/images/dashboard-*.png are copies).
async function docShot(page, name, selector = null) {
  // Two animation frames: what the page has drawn is painted (a frame, not a guessed sleep).
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const file = path.join(screenshotDir, `doc-${name}.png`);
  if (selector) await page.locator(selector).screenshot({ path: file });
  else await page.screenshot({ path: file });
}

// The series of an SVG chart: role, label, points (gaps included), drawn (finite points), the
// attributes of the solve-time markers, and the marker tips.
const series = (page, id) =>
  page.evaluate((id) => [...document.querySelectorAll(`#${id} svg.chart g.series`)].map((g) => ({
    role: g.dataset.role, label: g.dataset.label, n: Number(g.dataset.points), drawn: Number(g.dataset.drawn),
    status: g.dataset.status || null, rung: g.dataset.rung || null, color: g.dataset.color,
    markers: g.querySelectorAll(':scope > circle, :scope > rect, :scope > path').length,
    polyline: [...g.querySelectorAll('polyline:not(.halo)')].reduce((n, p) => n + p.getAttribute('points').trim().split(/\s+/).length, 0),
    tips: [...g.querySelectorAll('title')].map((t) => t.textContent),
    sizes: [...g.querySelectorAll(':scope > circle')].map((c) => Number(c.getAttribute('r'))),
  })), id);
const drawnOf = (list, role) => list.filter((s) => s.role === role).reduce((n, s) => n + s.drawn, 0);

// Horizontal scrolling inside a panel, content wider than its panel, or a page wider than the
// window: [] when nothing of the kind.
const overflowing = (page) =>
  page.evaluate(() => {
    const bad = [];
    for (const panel of document.querySelectorAll('.view:not([hidden]) .panel')) {
      if (panel.offsetParent === null) continue;
      const p = panel.getBoundingClientRect();
      for (const e of [panel, ...panel.querySelectorAll('*')]) {
        if (e.offsetParent === null && e !== panel) continue;
        const ox = getComputedStyle(e).overflowX;
        if (['auto', 'scroll'].includes(ox) && e.scrollWidth > e.clientWidth + 1)
          bad.push(`${e.id || e.className || e.tagName} scrolls: ${e.scrollWidth} > ${e.clientWidth} px`);
        if (e.tagName === 'TABLE' || e.tagName === 'TH' || e.tagName === 'TD') {
          const r = e.getBoundingClientRect();
          if (r.width && (r.right > p.right + 1 || r.left < p.left - 1)) bad.push(`${e.tagName} "${e.textContent.slice(0, 30)}" leaves its panel: ${Math.round(r.right)} > ${Math.round(p.right)} px`);
        }
      }
    }
    const w = document.documentElement.scrollWidth;
    if (w > innerWidth + 1) {
      // Name the outermost elements that stick out, for the message.
      const out = [...document.querySelectorAll('body *')].filter((e) => e.getBoundingClientRect().right > innerWidth + 1 &&
        !(e.parentElement && e.parentElement.getBoundingClientRect().right > innerWidth + 1));
      bad.push(`the page is ${w} px wide in a ${innerWidth} px window: ${out.slice(0, 3).map((e) => e.id || e.className || e.tagName).join(', ')}`);
    }
    return [...new Set(bad)].slice(0, 10);
  });

const LONG = (n) => `obstacle-${n}-` + 'x'.repeat(64 - `obstacle-${n}-`.length - 4) + `-id${n}`; // 64 characters
const LONG_CLIENT = 'client-with-a-sixty-four-character-identifier-for-layout-checks-';
const fourLong = [
  { id: LONG(1), px: 9, py: 0.5, theta: 0, v: 1 },
  { id: LONG(2), px: 16, py: 1.5, theta: 0, v: 1 },
  { id: LONG(3), px: 24, py: 0.5, theta: 0, v: 1 },
  { id: LONG(4), px: 30, py: 1.5, theta: 0, v: 1 },
];

// A short closed loop through the service, as drcmpc-client drive runs it (request ids <client>-<k>).
async function drive(client, planner, steps, obstacles, extra = {}) {
  let ego = { px: 0, py: 0.5, theta: 0, v: 10 };
  let u = { a: 0, delta: 0 };
  const out = [];
  for (let k = 0; k < steps; ++k) {
    const r = await service.plan({ client_id: client, request_id: `${client}-${k}`, planner, ego, obstacles, u_prev: u, v_ref: 15, ...extra });
    out.push(r);
    const [px, py, theta, v] = r.states[1];
    ego = { px, py, theta: ((theta % (2 * Math.PI)) + 2 * Math.PI) % (2 * Math.PI), v: Math.min(15, Math.max(0, v)) };
    u = { a: r.controls[0][0], delta: r.controls[0][1] };
    obstacles = obstacles.map((o) => ({ ...o, px: o.px + 0.1 * o.v }));
  }
  return out;
}

// A study of its own, small enough for a test: Scenario I, NMPC and DRCMPC at two radii (the
// dial needs an epsilon sweep), one behaviour, two runs of 8 steps, then its report (the claims).
// Written into the served dashboard's demo/study/ when complete, as scripts/run.sh does.
let study;
function startStudy() {
  const started = Date.now();
  const config = {
    format: 'drcmpc-study/1', name: 'dashboard-debugger', description: 'browser test (tests/browser/debugger.test.mjs)',
    seed: 11, runs: 2, steps: 8, nominal_runs: false,
    scenarios: [{ label: 'I', file: path.join(sourceDir, 'config/scenarios/scenario1.json'), figure_behavior: 'adversarial',
      randomize: { obstacles: [{ px_m: { normal: { mean: 10, std: 1 } }, v_mps: { normal: { mean: 1, std: 0.5 }, min: 0 } }] } }],
    planners: ['nmpc', 'drcmpc'], epsilons: [0.05, 0.4], behaviors: ['adversarial'],
    model: { fixture: { samples: 8, seed: 7 } }, mmd: { planners: ['nmpc'] },
  };
  const configPath = path.join(work, 'study.json');
  fs.writeFileSync(configPath, JSON.stringify(config, null, 2));
  study = studyWithReport(configPath, path.join(dashboard, 'demo/study')).then((out) => {
    timings.study_ms = Date.now() - started;
    return out;
  });
  study.catch(() => {}); // awaited (and reported) by the tests that need it
}

let simFile;
before(async () => {
  work = fs.mkdtempSync(path.join(os.tmpdir(), 'drcmpc-dashboard-debugger-'));
  dashboard = path.join(work, 'dashboard');
  // DRCMPC_DASHBOARD_SRC: another checkout's dashboard/ (to see these tests fail on an older page).
  fs.cpSync(process.env.DRCMPC_DASHBOARD_SRC || path.join(sourceDir, 'dashboard'), dashboard, { recursive: true });
  fs.rmSync(path.join(dashboard, 'demo'), { recursive: true, force: true });
  startStudy();
  service = new Service({ dashboardDir: dashboard });
  await service.start();
  browser = await launchBrowser();
  // A real `drcmpc simulate` episode: DRCMPC (its responses carry bounds and attempts), 12 steps.
  simFile = path.join(work, 'simulate-drcmpc.jsonl');
  run([cliBin, 'simulate', '--scenario', path.join(sourceDir, 'config/scenarios/scenario1.json'), '--planner', 'drcmpc',
    '--behavior', 'adversarial', '--model', path.join(service.dir, 'fixture.json'), '--steps', '12', '--out', simFile]);
});

after(async () => {
  await tearDown(browser, service, work);
  if (Object.keys(timings).length) console.log(`# dashboard debugger timings: ${JSON.stringify(timings)}`);
});

// Chooses the episode (or, with select '#pb-compare', the compared one) whose label starts with prefix.
async function chooseSession(page, prefix, select = '#pb-session') {
  await page.waitForFunction(([sel, c]) => [...document.querySelectorAll(`${sel} option`)].some((o) => o.text.startsWith(c)), [select, prefix]);
  await page.selectOption(select, await page.$eval(select, (s, c) => [...s.options].find((o) => o.text.startsWith(c)).value, prefix));
}
// Live, filtered to the four-obstacle client, its newest plan shown.
async function openFourObstacles(viewport) {
  const opened = await openPage(`#live?client=${LONG_CLIENT}`, viewport);
  await opened.page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length === 3);
  await opened.page.waitForFunction((id) => document.querySelector('#live-facts dd[data-key="request id"]')?.textContent === id, `${LONG_CLIENT}-2`);
  return opened;
}

// The step label's time and every playback chart's drawn points, for the frame at the slider.
async function playbackCharts(page) {
  return {
    label: await page.textContent('#pb-step'),
    road: await series(page, 'pb-road'),
    distance: await series(page, 'pb-series'),
    solve: await series(page, 'pb-solve'),
  };
}
// Checks that every chart of the playback view has its data for an episode of `frames` frames
// with `obstacles` obstacles, at the first and the last step.
async function checkPlaybackData(page, frames, obstacles, dt = 0.1) {
  await page.waitForFunction((n) => new RegExp(`1 of ${n}\\b`).test(document.getElementById('pb-step').textContent), frames);
  let c = await playbackCharts(page);
  assert.match(c.label, /t = 0\.00 s/, `t is shown at the first step: ${c.label}`);
  assert.equal(drawnOf(c.distance, 'distance'), frames * obstacles, 'the distance chart draws a point per frame and obstacle');
  assert.equal(c.distance.filter((s) => s.role === 'distance').reduce((n, s) => n + s.polyline, 0), frames * obstacles, 'and its lines go through them');
  assert.equal(drawnOf(c.solve, 'solve-ms'), frames, 'the solve-time chart draws a marker per step');
  assert.equal(c.solve.filter((s) => s.role === 'solve-ms').reduce((n, s) => n + s.markers, 0), frames);
  assert.equal(drawnOf(c.road, 'ego-path'), 1);
  assert.equal(drawnOf(c.road, 'ego-plan'), HORIZON + 1);
  assert.equal(drawnOf(c.road, 'prediction'), obstacles * HORIZON);
  // The time cursor is drawn (a finite t).
  assert.equal(await page.locator('#pb-series line.vline').count(), 1);
  await page.focus('#pb-slider');
  await page.keyboard.press('End');
  await page.waitForFunction((n) => new RegExp(`${n} of ${n}\\b`).test(document.getElementById('pb-step').textContent), frames);
  c = await playbackCharts(page);
  assert.match(c.label, new RegExp(`t = ${((frames - 1) * dt).toFixed(2).replace('.', '\\.')} s`), c.label);
  assert.equal(drawnOf(c.road, 'ego-path'), frames);
  assert.equal(drawnOf(c.road, 'obstacle-path'), frames * obstacles);
  assert.equal(await page.locator('#pb-series line.vline').count(), 1);
  return c;
}

describe('dashboard as a planning debugger', { concurrency: false }, () => {
  test('empty log: the hint names this service\'s own address, not PORT', async () => {
    const { page, errors } = await openPage('#live');
    await page.waitForSelector('#live-road .msg');
    const text = await page.textContent('#live-road');
    assert.match(text, /No plans logged yet/);
    assert.ok(text.includes(`--http ${service.url} `), text);
    assert.doesNotMatch(text, /PORT/);
    assert.deepEqual(errors, []);
    await page.close();
  });

  let responses;
  test('plans for the following tests: four obstacles with 64-character ids, and CMPC and NMPC drives', async () => {
    const t0 = Date.now();
    responses = {
      four: await drive(LONG_CLIENT, 'drcmpc', 3, fourLong, { epsilon: 0.1 }),
      cmpc: await drive('dbg-cmpc', 'cmpc', 10, [{ id: 'obstacle-1', px: 10, py: 0.5, theta: 0, v: 1 }]),
      nmpc: await drive('dbg-nmpc', 'nmpc', 10, [{ id: 'obstacle-1', px: 10, py: 0.5, theta: 0, v: 1 }]),
    };
    timings.plans_ms = Date.now() - t0;
    assert.ok(responses.four.every((r) => Array.isArray(r.attempts) && r.attempts.length >= 1));
  });

  test('1. offline playback: a drcmpc simulate file and a study run file have data in every chart, and t is shown', async () => {
    const { page, errors } = await openPage('#playback');
    const simFrames = fs.readFileSync(simFile, 'utf8').split('\n').filter((l) => /"record":\s*"step"/.test(l)).length;
    assert.equal(simFrames, 12);
    await page.setInputFiles('#pb-file', simFile);
    await checkPlaybackData(page, simFrames, 1);
    await page.screenshot({ path: path.join(screenshotDir, 'debugger-simulate.png'), fullPage: true });

    // A study's run log, runs/KEY.jsonl, as `drcmpc study` wrote it.
    const out = await study;
    const runs = fs.readdirSync(path.join(out, 'runs')).filter((f) => f.endsWith('.jsonl')).sort();
    const runFile = path.join(out, 'runs', runs.find((f) => f.includes('drcmpc')));
    const runFrames = fs.readFileSync(runFile, 'utf8').split('\n').filter((l) => /"record":\s*"step"/.test(l)).length;
    await page.setInputFiles('#pb-file', runFile);
    await page.waitForFunction((name) => document.getElementById('pb-session').textContent.includes(name), path.basename(runFile));
    await checkPlaybackData(page, runFrames, 1);
    assert.match(await page.textContent('#pb-rerun-command'), /drcmpc study/);
    // The minimum distance is the run's own (its summary record, and so the study's row): the
    // frames and the final state, where a short run that still closes in is nearest.
    const runSummary = fs.readFileSync(runFile, 'utf8').split('\n').filter((l) => /"record":\s*"summary"/.test(l)).map((l) => JSON.parse(l))[0];
    const [[runObstacle, runMin]] = Object.entries(runSummary.min_distance_m);
    assert.match(await page.textContent('#pb-min-distance'), new RegExp(`${runObstacle}: ${runMin.toFixed(3).replace('.', '\\.')} m`));

    // And a service session (simulated time from its request ids).
    await chooseSession(page, 'dbg-cmpc');
    await checkPlaybackData(page, 10, 1);
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('2. the solve ladder: attempts in Live and Playback, the fallback cause when there is one; solve-time markers by status and rung; a log axis in playback', async () => {
    const { page, errors } = await openPage('#live');
    await page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length >= 23);
    // The newest response (NMPC's last) is selected: its attempts as the response lists them.
    const last = responses.nmpc[responses.nmpc.length - 1];
    await page.waitForFunction((id) => document.querySelector('#live-facts dd[data-key="request id"]')?.textContent === id, last.request_id);
    const rows = () => page.$$eval('#live-attempts tbody tr:not(.cause-row)', (trs) => trs.map((tr) => [...tr.children].map((td) => td.textContent)));
    const causes = () => page.$$eval('#live-attempts tbody tr.cause-row', (trs) => trs.map((tr) => [tr.dataset.attempt, tr.textContent]));
    let shown = await rows();
    assert.equal(shown.length, last.attempts.length);
    last.attempts.forEach((a, n) => {
      assert.equal(shown[n][1], a.kind);
      assert.equal(shown[n][2], a.status);
      assert.equal(shown[n][3], String(a.iterations));
      assert.equal(shown[n][4], a.ms.toFixed(1));
    });
    // A response with a fallback cause (the field the planner adds to the response and its
    // attempts): a column of the ladder and a line of the status panel.
    await page.evaluate(() => {
      const live = window.Dash.app.views.live.state;
      const r = live.records[live.records.length - 1];
      r.response.attempts = [
        { kind: 'cold', status: 'time_limit', iterations: 138, ms: 505.2, fallback_cause: 'time_limit after 138 iterations' },
        { kind: 'soft', status: 'infeasible', iterations: 20, ms: 40.1 },
        { kind: 'braking', status: 'ok', iterations: 0, ms: 0.1 },
      ];
      r.response.status = 'fallback';
      r.response.fallback_cause = 'soft problem infeasible';
      document.querySelector(`#live-list tr[data-seq="${r.seq}"]`).click();
    });
    await page.waitForFunction(() => document.querySelectorAll('#live-attempts tbody tr:not(.cause-row)').length === 3);
    shown = await rows();
    assert.deepEqual(shown.map((r) => r[1]), ['cold', 'soft', 'braking']);
    assert.deepEqual(await causes(), [['1', 'fallback cause: time_limit after 138 iterations']], 'the cause under its attempt, only there');
    assert.equal(await page.textContent('#live-facts dd[data-key="fallback cause"]'), 'soft problem infeasible');
    assert.equal(await page.textContent('#live-facts dd[data-key="final rung"]'), 'braking');
    // The solve-time history: markers coloured by the final status, shaped by the rung.
    await page.click('#live-follow'); // follow again, so the history is redrawn with the change
    await page.click('#live-follow');
    const h = await series(page, 'live-history');
    const STATUS = await page.evaluate(() => window.Dash.figures.STATUS_COLORS);
    assert.ok(h.length >= 2, 'several (status, rung) groups');
    for (const s of h) {
      assert.ok(s.status && s.rung, `${s.label}: status and rung`);
      if (STATUS[s.status]) assert.equal(s.color, STATUS[s.status], `${s.label}: coloured by its status`);
    }
    assert.ok(h.some((s) => s.status === 'fallback' && s.rung === 'braking'), 'the changed response is a fallback via braking');
    assert.equal(h.reduce((n, s) => n + s.drawn, 0), await page.locator('#live-list tr[data-seq]').count());
    await docShot(page, 'ladder', '#view-live .live-lower');
    // Playback: the ladder of the step, and the solve time on a log axis, markers by status.
    await page.goto(`${service.url}/#playback`);
    await chooseSession(page, 'dbg-cmpc');
    await page.waitForSelector('#pb-attempts');
    assert.equal(await page.locator('#pb-attempts tbody tr:not(.cause-row)').count(), responses.cmpc[0].attempts.length);
    assert.equal(await page.$eval('#pb-solve svg.chart', (s) => s.dataset.yScale), 'log');
    const ps = await series(page, 'pb-solve');
    assert.ok(ps.filter((s) => s.role === 'solve-ms').every((s) => s.status && s.rung && (!STATUS[s.status] || s.color === STATUS[s.status])));
    assert.ok(ps.some((s) => s.tips.some((t) => /via \w+/.test(t))), 'the marker tips name the rung');
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('3. horizon scrubber: step i highlights x(i), each prediction i and its circle, that step\'s bound and radii; samples and the reachable box when the response has them; hover readouts', async () => {
    const { page, errors } = await openFourObstacles();
    const r = responses.four[2];
    const scrub = async (i) => {
      await page.$eval('#live-scrub', (s, i) => { s.value = String(i); s.dispatchEvent(new Event('input')); }, i);
      await page.waitForFunction((i) => document.getElementById('live-scrub-label').textContent.startsWith(`i = ${i} `), i);
    };
    const i1 = Math.min(5, HORIZON - 1);
    const i2 = HORIZON;
    await scrub(i1);
    const t = await series(page, 'live-road');
    const ego = t.filter((s) => s.role === 'scrub-ego');
    assert.equal(ego.length, 1);
    assert.match(ego[0].tips[0], new RegExp(`ego plan step ${i1}: \\(${r.states[i1][0].toFixed(2)}, ${r.states[i1][1].toFixed(2)}\\)`));
    const pred = t.filter((s) => s.role === 'scrub-prediction');
    assert.equal(pred.length, 4, 'one highlighted prediction per obstacle');
    r.obstacles.forEach((o, k) => assert.match(pred[k].tips[0], new RegExp(`predicted step ${i1}: \\(${o.predicted[i1 - 1][0].toFixed(2)}, ${o.predicted[i1 - 1][1].toFixed(2)}\\)`)));
    assert.equal(await page.locator('#live-road ellipse.safety.scrub').count(), 4, 'its circles drawn bold');
    const facts = await page.textContent('#live-scrub-facts');
    assert.match(facts, new RegExp(`step ${i1}`));
    assert.equal((facts.match(/bound /g) || []).length, 4);
    assert.equal((facts.match(/ε asked /g) || []).length, 4);
    assert.equal((facts.match(/ε used /g) || []).length, 4);
    assert.equal(await page.locator(`#live-steps tr.scrubbed[data-i="${i1}"]`).count(), 4, 'the step\'s row in each table');
    await scrub(i2);
    assert.equal(await page.locator(`#live-steps tr.scrubbed[data-i="${i2}"]`).count(), 4);
    assert.match((await series(page, 'live-road')).find((s) => s.role === 'scrub-ego').tips[0], new RegExp(`ego plan step ${i2}:`));
    await docShot(page, 'scrubber', '#live-road');

    // Hover readouts: over a marker of the ego's plan, the readout says what it is.
    const spot = await page.evaluate(() => {
      const m = document.querySelector('#live-road g.series[data-role="ego-plan"] circle:nth-of-type(4)');
      const b = m.getBoundingClientRect();
      return { x: b.left + b.width / 2, y: b.top + b.height / 2, tip: m.querySelector('title').textContent };
    });
    await page.mouse.move(spot.x, spot.y);
    await page.waitForFunction((tip) => document.getElementById('live-road-readout').textContent.includes(tip), spot.tip);
    assert.match(await page.textContent('#live-road-readout'), /pointer \(-?[\d.]+, -?[\d.]+\) m/);
    await page.locator('#live-history').scrollIntoViewIfNeeded();
    const chartSpot = await page.evaluate(() => {
      const m = document.querySelector('#live-history g.series circle, #live-history g.series rect, #live-history g.series path');
      const b = m.getBoundingClientRect();
      return { x: b.left + b.width / 2, y: b.top + b.height / 2 };
    });
    await page.mouse.move(chartSpot.x, chartSpot.y);
    await page.waitForFunction(() => /seq \d+ · /.test(document.getElementById('live-history-readout').textContent));

    // The support of the DR row, when the response carries it: samples sized by their nominal
    // weights, the reachable box and its cells.
    await page.evaluate(() => {
      const live = window.Dash.app.views.live.state;
      const rec = live.bySeq.get(live.selected);
      rec.response.obstacles[0].support = rec.response.obstacles[0].predicted.map(([x, y]) => ({
        samples: [[x - 0.3, y], [x, y + 0.1], [x + 0.3, y]], weights: [0.1, 0.8, 0.1],
        box: [[x - 0.6, y - 0.3], [x + 0.6, y + 0.3]], cells: [[x - 0.5, y - 0.2], [x + 0.5, y + 0.2]],
      }));
      document.querySelector(`#live-list tr[data-seq="${rec.seq}"]`).click();
    });
    await page.waitForSelector('#live-road g.series[data-role="scrub-samples"]');
    const sup = await series(page, 'live-road');
    const samples = sup.find((s) => s.role === 'scrub-samples');
    assert.equal(samples.drawn, 3);
    assert.ok(samples.sizes[1] > samples.sizes[0] * 1.5, `the heavier sample is drawn larger (${samples.sizes})`);
    assert.equal(sup.find((s) => s.role === 'scrub-cells').drawn, 2);
    assert.equal(await page.locator('#live-road rect.reach-box').count(), 1);

    // Playback has the scrubber too, for the plan made at the step shown.
    await page.goto(`${service.url}/#playback`);
    await chooseSession(page, LONG_CLIENT);
    await page.waitForSelector('#pb-road svg.chart');
    await page.$eval('#pb-scrub', (s, i) => { s.value = String(i); s.dispatchEvent(new Event('input')); }, i1);
    await page.waitForFunction((i) => document.getElementById('pb-scrub-label').textContent.startsWith(`i = ${i} `), i1);
    const pb = await series(page, 'pb-road');
    assert.equal(pb.filter((s) => s.role === 'scrub-prediction').length, 4);
    assert.match(pb.find((s) => s.role === 'scrub-ego').tips[0], new RegExp(`ego plan step ${i1}: \\(${responses.four[0].states[i1][0].toFixed(2)}, `));
    assert.equal(await page.locator(`#pb-steps tr.scrubbed[data-i="${i1}"], #pb-steps-table tr.scrubbed[data-i="${i1}"]`).count(), 4);
    assert.equal(((await page.textContent('#pb-scrub-facts')).match(/ε used /g) || []).length, 4);
    assert.deepEqual(errors, []);
    await page.close();
  });

  // The per-step support, the dial's range and the evaluation errors, drawn from a response's
  // own fields. FIXTURE: until the core fills these fields, the response is a real `drcmpc
  // simulate` step whose response this test extends with them (every field as docs/dashboard.md
  // and docs/api.md describe it); the test below it asks the real service for them.
  test('3b. support, dial range and evaluation errors from the response: N_s sample markers, the readout, the tables, the ladder (fixture response)', async () => {
    const NS = 24;
    const records = fs.readFileSync(simFile, 'utf8').split('\n').filter((l) => l.trim()).map((l) => JSON.parse(l));
    const steps = records.filter((r) => r.record === 'step');
    const sat = (i) => 0.512 + 0.0137 * i; // three significant digits, as real values have
    const dist = (i) => 0.0213 * i;
    for (const r of steps) {
      const res = r.response;
      res.obstacles.forEach((o) => {
        o.support = o.predicted.map(([x, y], i) => ({
          samples: Array.from({ length: NS }, (_, n) => [x + 0.8 * Math.cos(n), y + 0.3 * Math.sin(n)]),
          weights: Array.from({ length: NS }, (_, n) => (n === 0 ? 0.5 : 0.5 / (NS - 1))),
          ...(i % 2 ? { box: [[x - 1, y - 0.5], [x + 1, y + 0.5]] } : {}),
          cells: i % 2 ? [[x - 0.5, y], [x + 0.5, y]] : [],
        }));
      });
      res.saturation_radius = res.obstacles.map((o) => o.predicted.map((_, i) => (i === 0 ? null : sat(i + 1))));
      res.distance_to_distributions = res.obstacles.map((o) => o.predicted.map((_, i) => dist(i + 1)));
      res.dr_centre = 'distribution';
      res.dr_kernel_length = 1.25;
      res.attempts[0].evaluation_errors = 3;
    }
    const fixture = path.join(work, 'fixture-support.jsonl');
    fs.writeFileSync(fixture, records.map((r) => JSON.stringify(r)).join('\n') + '\n');

    const { page, errors } = await openPage('#playback', SIZES[0]);
    await page.setInputFiles('#pb-file', fixture);
    await page.waitForFunction(() => /fixture-support/.test(document.getElementById('pb-session').textContent));
    await page.waitForSelector('#pb-road svg.chart');
    const i = Math.min(4, HORIZON); // an even step: its index i - 1 is odd, so it has a box and cells
    await page.$eval('#pb-scrub', (s, i) => { s.value = String(i); s.dispatchEvent(new Event('input')); }, i);
    await page.waitForFunction((i) => document.getElementById('pb-scrub-label').textContent.startsWith(`i = ${i} `), i);
    const road = await series(page, 'pb-road');
    const samples = road.find((s) => s.role === 'scrub-samples');
    assert.ok(samples, 'the scrubber draws the step\'s samples');
    assert.equal(samples.drawn, NS, 'one marker per sample of the support');
    assert.equal(samples.markers, NS);
    assert.ok(samples.sizes[0] > samples.sizes[1] * 1.5, `the heavier sample is drawn larger (${samples.sizes.slice(0, 3)})`);
    assert.equal(road.find((s) => s.role === 'scrub-cells').drawn, 2, 'and the reachable cells at an odd step');
    const facts = await page.textContent('#pb-scrub-facts');
    assert.match(facts, new RegExp(`ε saturates at ${Number(sat(i).toPrecision(3))}\\b`), facts);
    assert.match(facts, new RegExp(`ε reaches a distribution at ${Number(dist(i).toPrecision(3))}\\b`), facts);
    assert.match(facts, new RegExp(`support ${NS} samples \\+ 2 cells`), facts);
    // The per-step table: the dial's column, the scrubbed row with this step's values (the
    // saturation radius above the distance), infinity where the response has null.
    const table = '#pb-steps-table table';
    const head = await page.$$eval(`${table} th`, (t) => t.map((x) => x.textContent));
    assert.ok(head.includes('ε sat.ε dist.'), head.join(' | '));
    const cell = (i, cls) => page.textContent(`${table} tr[data-i="${i}"] td.dial span.${cls}`);
    assert.equal(await cell(i, 'saturation'), String(Number(sat(i).toPrecision(2))));
    assert.equal(await cell(i, 'distance-to-distributions'), String(Number(dist(i).toPrecision(2))));
    assert.equal(await cell(1, 'saturation'), '∞');
    // The ladder: an evaluation-errors column with the attempt's count.
    assert.ok((await page.$$eval('#pb-attempts th', (t) => t.map((x) => x.textContent))).includes('eval. err.'));
    assert.equal(await page.textContent('#pb-attempts tr[data-kind] td.evaluation-errors'), '3');
    // The wider tables still fit the panels at 1280 px.
    assert.deepEqual(await overflowing(page), []);
    await page.locator('#pb-scrub').scrollIntoViewIfNeeded();
    await page.evaluate(() => window.scrollBy(0, 260));
    await docShot(page, 'support');
    assert.deepEqual(errors, []);
    await page.close();
  });

  // The same against the real service: a DRCMPC request with report_support: true, whose
  // response's support the scrubber draws, N_s markers (the fixture model's samples per step).
  test('3c. a report_support: true DRCMPC request to the service: the scrubber draws its N_s samples', async () => {
    const client = 'dbg-support';
    const r = await service.plan({ client_id: client, request_id: `${client}-0`, planner: 'drcmpc', report_support: true,
      ego: { px: 0, py: 0.5, theta: 0, v: 10 }, obstacles: [{ id: 'obstacle-1', px: 10, py: 0.5, theta: 0, v: 1 }], v_ref: 15, epsilon: 0.1 });
    const model = JSON.parse(fs.readFileSync(path.join(service.dir, 'fixture.json'), 'utf8'));
    const i = Math.min(3, HORIZON);
    assert.equal(r.obstacles[0].support.length, HORIZON, 'a support per step');
    const ns = r.obstacles[0].support[i - 1].samples.length;
    // The DR samples: the model's N_s, and in the residual output form the virtual sample at the
    // constant-velocity point that completes the CKME weights to one.
    const virtual = (model.output ?? 'residual_cv') === 'residual_cv' ? 1 : 0;
    assert.equal(ns, model.steps[i - 1].P.length + virtual, 'N_s samples (and the virtual one): the model\'s');
    const { page, errors } = await openPage(`#live?client=${client}`);
    await page.waitForFunction((id) => document.querySelector('#live-facts dd[data-key="request id"]')?.textContent === id, `${client}-0`);
    await page.$eval('#live-scrub', (s, i) => { s.value = String(i); s.dispatchEvent(new Event('input')); }, i);
    await page.waitForFunction((i) => document.getElementById('live-scrub-label').textContent.startsWith(`i = ${i} `), i);
    const samples = (await series(page, 'live-road')).find((s) => s.role === 'scrub-samples');
    assert.equal(samples.drawn, ns);
    assert.match(await page.textContent('#live-scrub-facts'), /ε saturates at /);
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('4. state in the URL: a copied link opens the same view; a study point or row opens its run in playback; the claims table; the epsilon dial', async () => {
    // Live: the selection and the client filter.
    let { page, errors } = await openPage('#live');
    await page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length >= 23);
    const seq = await page.$eval('#live-list tr[data-seq]:nth-child(7)', (tr) => tr.dataset.seq);
    await page.click(`#live-list tr[data-seq="${seq}"]`);
    await page.waitForFunction((s) => /[?&]seq=(\d+)/.exec(location.hash)?.[1] === s, seq);
    const liveUrl = page.url();
    assert.match(liveUrl, new RegExp(`#live\\?seq=${seq}$`));
    const second = await openPage(liveUrl.slice(service.url.length + 1));
    await second.page.waitForFunction((s) => document.getElementById('view-live').dataset.selectedSeq === s, seq);
    assert.equal(await second.page.$eval('#live-follow', (b) => b.checked), false);
    assert.deepEqual(second.errors, []);
    await second.page.close();

    // Playback: the session and the step (and the compared session).
    await page.goto(`${service.url}/#playback`);
    await chooseSession(page, 'dbg-nmpc');
    await page.focus('#pb-slider');
    for (let k = 0; k < 4; ++k) await page.keyboard.press('ArrowRight');
    await page.waitForFunction(() => /[?&]k=4\b/.test(location.hash));
    const pbUrl = page.url();
    assert.match(pbUrl, /#playback\?session=dbg-nmpc%40\d+&k=4/);
    const label = await page.textContent('#pb-step');
    const third = await openPage(pbUrl.slice(service.url.length + 1));
    await third.page.waitForFunction((l) => document.getElementById('pb-step').textContent === l, label);
    assert.match(await third.page.$eval('#pb-session', (s) => s.options[s.selectedIndex].text), /^dbg-nmpc/);
    assert.deepEqual(third.errors, []);
    await third.page.close();
    await page.close();

    // Study (the demo study, served): the claims table of its report, the dial of its two radii,
    // and a click on a point opens its run in playback, by a link that can be shared.
    const out = await study;
    const report = fs.readFileSync(path.join(out, 'report/report.md'), 'utf8');
    const claimRows = report.slice(report.indexOf('## Claims')).split('\n## ')[0].split('\n').filter((l) => /^\| \d/.test(l)).length;
    ({ page, errors } = await openPage('#study'));
    await page.waitForSelector('#study-demo:not([hidden])', { timeout: 10000 });
    await page.click('#study-demo');
    await page.waitForSelector('#study-claims-table');
    assert.equal(await page.locator('#study-claims-table tbody tr').count(), claimRows);
    assert.ok(claimRows >= 5);
    await page.waitForFunction(() => document.getElementById('study-dial').data, null, { timeout: 30000 });
    const dial = await page.evaluate(() => document.getElementById('study-dial').data.map((t) => ({ role: t.meta.role, x: t.x, keys: t.customdata || null })));
    assert.deepEqual(dial.find((t) => t.role === 'dial-median').x, [0.05, 0.4]);
    assert.deepEqual(dial.find((t) => t.role === 'dial-fallback').x, [0.05, 0.4]);
    await docShot(page, 'study-dial', '#study-dial-panel');
    // The demo study and its scenario are in the URL: a new page opens them.
    await page.waitForFunction(() => location.hash === '#study?demo=1&scenario=scenario1');
    const sixth = await openPage('#study?demo=1&scenario=all');
    await sixth.page.waitForSelector('#study-claims-table');
    await sixth.page.waitForFunction(() => document.getElementById('study-scenario').value === '' && document.getElementById('study-distance').data);
    assert.deepEqual(sixth.errors, []);
    await sixth.page.close();
    // A click on a run's point: Plotly's own click event (a real click on the drawn marker).
    const point = await page.evaluate(() => {
      const p = document.querySelector('#study-dial .scatterlayer .trace:first-child .points path');
      const b = p.getBoundingClientRect();
      return { x: b.left + b.width / 2, y: b.top + b.height / 2 };
    });
    await page.mouse.move(point.x, point.y);
    await page.mouse.click(point.x, point.y);
    await page.waitForFunction(() => /^#playback\?run=/.test(location.hash), null, { timeout: 10000 });
    await page.waitForFunction(() => /\.jsonl/.test(document.getElementById('pb-session').textContent));
    const runUrl = page.url();
    const key = decodeURIComponent(/run=([^&]+)/.exec(runUrl)[1]).split('/').pop().replace(/\.jsonl$/, '');
    assert.ok(dial.find((t) => t.role === 'dial-distance').keys.includes(key) || dial.some((t) => (t.keys || []).includes(key)), key);
    assert.ok(drawnOf(await series(page, 'pb-series'), 'distance') > 0);
    const fourth = await openPage(runUrl.slice(service.url.length + 1));
    await fourth.page.waitForFunction((k) => document.getElementById('pb-session').textContent.includes(k), key);
    assert.deepEqual(fourth.errors, []);
    await fourth.page.close();
    assert.deepEqual(errors, []);
    await page.close();

    // A study opened from files with one of its run logs: the run's link in the violations table
    // plays it. The fixture study's three radii draw the dial too.
    ({ page, errors } = await openPage('#study'));
    const text = fs.readFileSync(path.join(fixtures, 'study/summary.json'), 'utf8');
    const violating = JSON.parse(text).rows.find((r) => r.violation && r.scenario === 'scenario1' && !r.failed).key;
    const runCopy = path.join(work, `${violating}.jsonl`);
    fs.copyFileSync(simFile, runCopy);
    await page.setInputFiles('#study-files', [path.join(fixtures, 'study/summary.json'), runCopy]);
    await page.waitForFunction(() => document.getElementById('study-dial').data, null, { timeout: 30000 });
    assert.deepEqual((await page.evaluate(() => document.getElementById('study-dial').data.find((t) => t.meta.role === 'dial-median').x)), [0.05, 0.1, 0.2]);
    await page.click(`#study-violating-runs a.open-run[data-key="${violating}"]`);
    await page.waitForFunction(() => location.hash.startsWith('#playback'));
    await page.waitForFunction((k) => document.getElementById('pb-session').textContent.includes(k), violating);
    await page.waitForFunction(() => /1 of 12\b/.test(document.getElementById('pb-step').textContent));
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('5. downloads: the plan as JSON, the per-step table as CSV, road and charts as SVG', async () => {
    const { page, errors } = await openFourObstacles();
    const r = responses.four[2];
    const fetchDownload = async (selector) => {
      const [d] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
      const file = path.join(work, d.suggestedFilename());
      await d.saveAs(file);
      return { name: d.suggestedFilename(), text: fs.readFileSync(file, 'utf8') };
    };
    const json = await fetchDownload('#live-download-json');
    const rec = JSON.parse(json.text);
    assert.equal(rec.response.request_id, r.request_id);
    assert.equal(rec.response.states.length, HORIZON + 1);
    assert.match(json.name, /^plan-seq\d+\.json$/);
    const csv = await fetchDownload('#live-download-csv');
    const lines = csv.text.trim().split('\n');
    assert.equal(lines[0], 'i,ego_x_m,ego_y_m,obstacle,predicted_x_m,predicted_y_m,distance_m,dr_bound_m2,epsilon_used,epsilon_asked,saturation_radius,distance_to_distributions');
    assert.equal(lines.length, 1 + 4 * HORIZON, 'a line per step and obstacle');
    const first = lines[1].split(',');
    assert.equal(first[3], LONG(1));
    assert.ok(Math.abs(Number(first[1]) - r.states[1][0]) < 1e-9);
    const roadSvg = await fetchDownload('#live-road + .chart-tools .svg-download');
    assert.match(roadSvg.text, /^<\?xml/);
    assert.match(roadSvg.text, /<svg[^>]*class="chart road"/);
    assert.ok((roadSvg.text.match(/data-role="prediction"/g) || []).length === 4);
    const historySvg = await fetchDownload('#live-history + .chart-tools .svg-download');
    assert.match(historySvg.text, /data-role="history"/);
    // Playback's charts too.
    await page.goto(`${service.url}/#playback`);
    await chooseSession(page, 'dbg-cmpc');
    const dist = await fetchDownload('#pb-series + .chart-tools .svg-download');
    assert.match(dist.text, /data-role="distance"/);
    const step = JSON.parse((await fetchDownload('#pb-download-json')).text);
    assert.equal(step.response.request_id, 'dbg-cmpc-0');
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('6. compare: two runs overlaid with one time cursor, two plans on one road', async () => {
    const { page, errors } = await openPage('#playback');
    await chooseSession(page, 'dbg-cmpc');
    await chooseSession(page, 'dbg-nmpc', '#pb-compare');
    await page.focus('#pb-slider');
    for (let k = 0; k < 6; ++k) await page.keyboard.press('ArrowRight');
    await page.waitForFunction(() => /7 of 10/.test(document.getElementById('pb-step').textContent));
    assert.equal(await page.$eval('#view-playback', (v) => v.dataset.compareStep), '6', 'the compared run at the same time');
    const road = await series(page, 'pb-road');
    assert.equal(drawnOf(road, 'compare-ego-path'), 7);
    assert.equal(drawnOf(road, 'compare-ego-plan'), HORIZON + 1);
    assert.equal(drawnOf(road, 'ego-path'), 7);
    const dist = await series(page, 'pb-series');
    assert.equal(drawnOf(dist, 'compare-distance'), 10);
    assert.equal(drawnOf(dist, 'distance'), 10);
    assert.equal(await page.locator('#pb-series line.vline').count(), 1, 'one time cursor');
    assert.ok(drawnOf(await series(page, 'pb-solve'), 'compare-solve-ms') === 10);
    // The compared plan is NMPC's at step 6, not CMPC's.
    const nmpcPlan = responses.nmpc[6].states;
    assert.match(road.find((s) => s.role === 'compare-ego-plan').tips[1], new RegExp(`\\(${nmpcPlan[1][0].toFixed(2)}, ${nmpcPlan[1][1].toFixed(2)}\\)`));
    assert.match(page.url(), /compare=dbg-nmpc%40\d+/);
    await docShot(page, 'compare');

    // Two plans in Live: the CMPC plan at step 3 pinned, the NMPC plan at step 3 selected.
    await page.goto(`${service.url}/#live`);
    await page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length >= 23);
    const seqOf = (id) => page.evaluate((id) => window.Dash.app.views.live.state.records.find((r) => r.response.request_id === id).seq, id);
    const [a, b] = [await seqOf('dbg-cmpc-3'), await seqOf('dbg-nmpc-3')];
    await page.click(`#live-list tr[data-seq="${a}"]`);
    await page.click('#live-pin');
    await page.click(`#live-list tr[data-seq="${b}"]`);
    await page.waitForFunction((b) => document.getElementById('view-live').dataset.selectedSeq === String(b), b);
    const live = await series(page, 'live-road');
    const pinned = live.find((s) => s.role === 'compare-ego-plan');
    assert.equal(pinned.drawn, HORIZON + 1);
    const cp = responses.cmpc[3].states[2];
    assert.match(pinned.tips[2], new RegExp(`seq ${a}, cmpc\\) step 2: \\(${cp[0].toFixed(2)}, ${cp[1].toFixed(2)}\\)`));
    assert.equal(drawnOf(live, 'ego-plan'), HORIZON + 1);
    assert.equal(drawnOf(live, 'compare-prediction'), HORIZON);
    assert.match(page.url(), new RegExp(`#live\\?seq=${b}&compare=${a}$`));
    const again = await openPage(page.url().slice(service.url.length + 1));
    await again.page.waitForFunction(() => document.querySelector('#live-road g.series[data-role="compare-ego-plan"]'));
    assert.equal(await again.page.textContent('#live-pin'), `unpin seq ${a}`);
    assert.deepEqual(again.errors, []);
    await again.page.close();
    await page.click('#live-pin');
    assert.equal(drawnOf(await series(page, 'live-road'), 'compare-ego-plan'), 0, 'unpinned: no compared plan');
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('7. tables fit at 1280x800 and 1920x1080 with four obstacles and 64-character ids; full ids on hover', async () => {
    for (const size of SIZES) {
      const { page, errors } = await openPage('#live', size);
      await page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length >= 23);
      const seq = await page.evaluate((id) => window.Dash.app.views.live.state.records.find((r) => r.response.request_id === id).seq, responses.four[2].request_id);
      await page.click(`#live-list tr[data-seq="${seq}"]`);
      await page.waitForSelector('#live-steps-table table.steps-table');
      assert.equal(await page.locator('#live-steps-table table.steps-table').count(), 4);
      assert.deepEqual(await overflowing(page), [], `live at ${size.width}x${size.height}`);
      // A ladder with long statuses and a long fallback cause stays in the status panel too.
      await page.evaluate((seq) => {
        const rec = window.Dash.app.views.live.state.bySeq.get(seq);
        rec.response.attempts = [{ kind: 'cold', status: 'rejected: the plan check found a safety row violated by 0.0123 m² at step 7',
          iterations: 138, ms: 505.2, fallback_cause: 'time_limit: Maximum_CpuTime_Exceeded after 138 iterations in the cold start of the hard problem' },
        { kind: 'widened_radius_cold', status: 'ok', iterations: 36, ms: 121.6 }];
        document.querySelector('#live-list tr[data-seq]:not(.selected)').click();
        document.querySelector(`#live-list tr[data-seq="${seq}"]`).click();
      }, seq);
      await page.waitForFunction(() => document.querySelectorAll('#live-attempts tbody tr:not(.cause-row)').length === 2);
      assert.deepEqual(await overflowing(page), [], `live, a long ladder, at ${size.width}x${size.height}`);
      const titles = await page.$$eval('#live-steps h4.obstacle-title', (hs) => hs.map((h) => [h.textContent, h.title]));
      assert.deepEqual(titles.map((t) => t[1]), fourLong.map((o) => o.id), 'the full id on hover');
      assert.ok(titles.every((t) => t[0].length < 40), 'short labels');
      // The list's solve-time column is whole inside its panel.
      const solve = await page.evaluate(() => {
        const td = document.querySelector('#live-list tbody tr td:last-child').getBoundingClientRect();
        const p = document.querySelector('.live-list-panel').getBoundingClientRect();
        return { right: td.right, panel: p.right };
      });
      assert.ok(solve.right <= solve.panel, `solve ms column ends at ${solve.right} px, its panel at ${solve.panel} px`);
      if (size.width === 1280) await docShot(page, 'live-1280');
      await page.goto(`${service.url}/#playback`);
      await chooseSession(page, LONG_CLIENT);
      await page.waitForSelector('#pb-steps-table table.steps-table');
      await page.focus('#pb-slider');
      await page.keyboard.press('End');
      await page.waitForFunction(() => /3 of 3/.test(document.getElementById('pb-step').textContent));
      assert.deepEqual(await overflowing(page), [], `playback at ${size.width}x${size.height}`);
      if (size.width === 1280) await docShot(page, 'playback-1280');
      assert.deepEqual(errors, []);
      await page.close();
    }
  });

  test('7. smaller items: DR chart labels apart, history follows the client filter, tab keys, Space, click to seek, dark mode, distinct obstacle colours', async () => {
    const { page, errors } = await openPage('#live');
    await page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length >= 23);
    // The DR chart's tick labels never overlap (bounds of +-1e-4 and 0 gave 1e-4 / 0 / -1e-4 on top of each other).
    const overlaps = await page.evaluate(() => {
      const live = window.Dash.app.views.live.state;
      const r = live.records.find((x) => x.response.planner === 'drcmpc');
      const view = window.Dash.data.planView(r.request, r.response);
      view.risk = view.risk.map((b, k) => b.map((_, i) => [1e-4, 0, -1e-4, -2e-4][(i + k) % 4]));
      const div = document.getElementById('live-risk');
      window.Dash.ui.drawLine(div, window.Dash.figures.riskSpec(view), 230);
      const boxes = [...div.querySelectorAll('text.tick')].map((t) => ({ x: t.getAttribute('x'), b: t.getBoundingClientRect(), s: t.textContent }))
        .filter((t) => Number(t.x) < 60); // the y axis's labels
      const bad = [];
      for (let a = 0; a < boxes.length; ++a)
        for (let b = a + 1; b < boxes.length; ++b)
          if (boxes[a].b.bottom > boxes[b].b.top && boxes[b].b.bottom > boxes[a].b.top) bad.push(`${boxes[a].s} / ${boxes[b].s}`);
      return { bad, n: boxes.length };
    });
    assert.ok(overlaps.n >= 2, 'the y axis has labels');
    assert.deepEqual(overlaps.bad, []);
    // The solve-time history follows the client filter.
    await page.selectOption('#live-client', 'dbg-cmpc');
    await page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length === 10);
    assert.equal((await series(page, 'live-history')).reduce((n, s) => n + s.drawn, 0), 10);
    await page.selectOption('#live-client', '');
    await page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length >= 23);
    assert.ok((await series(page, 'live-history')).reduce((n, s) => n + s.drawn, 0) >= 23);
    // Distinct obstacle colours: the four predictions at least 90 apart in RGB, and from the ego.
    await page.selectOption('#live-client', LONG_CLIENT);
    await page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length === 3);
    const colours = await page.$$eval('#live-road g.series[data-role="prediction"]', (gs) => gs.map((g) => g.dataset.color));
    const rgb = (h) => [1, 3, 5].map((k) => parseInt(h.slice(k, k + 2), 16));
    const ego = await page.evaluate(() => window.Dash.figures.EGO_COLOR);
    assert.equal(colours.length, 4);
    const all = [...colours, ego].map(rgb);
    for (let a = 0; a < all.length; ++a)
      for (let b = a + 1; b < all.length; ++b) {
        const d = Math.hypot(...all[a].map((v, k) => v - all[b][k]));
        assert.ok(d >= 90, `colours ${a + 1} and ${b + 1} are ${d.toFixed(0)} apart in RGB`);
      }
    // Arrow keys move between the tabs (role=tab), and open them.
    await page.focus('#tab-live');
    await page.keyboard.press('ArrowRight');
    await page.waitForFunction(() => document.body.dataset.view === 'playback');
    assert.equal(await page.evaluate(() => document.activeElement.id), 'tab-playback');
    assert.equal(await page.getAttribute('#tab-playback', 'aria-selected'), 'true');
    assert.equal(await page.getAttribute('#tab-playback', 'tabindex'), '0');
    await page.keyboard.press('ArrowLeft');
    await page.waitForFunction(() => document.body.dataset.view === 'live');
    await page.keyboard.press('ArrowLeft');
    await page.waitForFunction(() => document.body.dataset.view === 'models');
    await page.keyboard.press('ArrowRight');
    await page.waitForFunction(() => document.body.dataset.view === 'live');
    // A view that writes its parameters between a URL change and its hashchange (the live feed's
    // poll, once a second) does not undo the change: under load it did, and the tab stayed on Live.
    // The interleaving is made by hand: both run in one task, so the hashchange is still queued.
    const written = await page.evaluate(() => {
      location.hash = '#models';
      window.Dash.app.setParams('live', { seq: 1 });
      return location.hash;
    });
    assert.equal(written, '#models');
    await page.waitForFunction(() => document.body.dataset.view === 'models');
    // The same within a tab: a pasted link's selection is not overwritten by the view's old one.
    await page.evaluate(() => { location.hash = '#live'; });
    await page.waitForFunction(() => document.body.dataset.view === 'live');
    const seqs = await page.$$eval('#live-list tr[data-seq]', (rows) => rows.map((tr) => Number(tr.dataset.seq)));
    const pasted = seqs.find((q) => q !== 1 && q !== seqs[0]) ?? seqs[0];
    const kept = await page.evaluate((q) => {
      location.hash = `#live?seq=${q}`;
      window.Dash.app.setParams('live', { seq: 1 });
      return location.hash;
    }, pasted);
    assert.equal(kept, `#live?seq=${pasted}`);
    await page.waitForFunction((q) => window.Dash.app.views.live.state.selected === q, pasted);
    // Space plays and pauses playback; a click on the distance chart seeks.
    await page.goto(`${service.url}/#playback`);
    await chooseSession(page, 'dbg-cmpc');
    await page.waitForFunction(() => /1 of 10/.test(document.getElementById('pb-step').textContent));
    await page.locator('#pb-road').click({ position: { x: 5, y: 5 } }); // focus away from the select
    await page.keyboard.press(' ');
    await page.waitForFunction(() => document.getElementById('view-playback').dataset.playing === '1');
    await page.keyboard.press(' ');
    await page.waitForFunction(() => document.getElementById('view-playback').dataset.playing === '');
    const target = await page.evaluate(() => {
      const svg = document.querySelector('#pb-series svg.chart');
      const b = svg.getBoundingClientRect();
      const unit = b.width / svg.viewBox.baseVal.width;
      const x0 = Number(svg.dataset.x0), x1 = Number(svg.dataset.x1);
      const px = (t) => b.left + (Number(svg.dataset.left) + ((t - x0) / (x1 - x0)) * Number(svg.dataset.plotWidth)) * unit;
      return { x: px(0.3), y: b.top + b.height / 2 };
    });
    await page.mouse.click(target.x, target.y);
    await page.waitForFunction(() => /step 3 \(4 of 10\) · t = 0\.30 s/.test(document.getElementById('pb-step').textContent));
    assert.deepEqual(errors, []);
    await page.close();

    // Dark mode: the system's preference.
    const dark = await openPage('#playback');
    await dark.page.emulateMedia({ colorScheme: 'dark' });
    await chooseSession(dark.page, 'dbg-cmpc');
    await dark.page.waitForSelector('#pb-road svg.chart');
    const lum = (c) => { const m = c.match(/\d+(\.\d+)?/g).map(Number); return (m[0] + m[1] + m[2]) / 3; };
    const look = await dark.page.evaluate(() => ({
      body: getComputedStyle(document.body).backgroundColor,
      panel: getComputedStyle(document.querySelector('.panel')).backgroundColor,
      text: getComputedStyle(document.querySelector('.panel')).color,
      road: getComputedStyle(document.querySelector('#pb-road rect.road-bg')).fill,
      tick: getComputedStyle(document.querySelector('#pb-series text.tick')).fill,
    }));
    assert.ok(lum(look.body) < 60 && lum(look.panel) < 60, `dark backgrounds: ${JSON.stringify(look)}`);
    assert.ok(lum(look.text) > 150 && lum(look.tick) > 150, `light text: ${JSON.stringify(look)}`);
    assert.ok(lum(look.road) < 60, `the road's background is dark: ${look.road}`);
    await docShot(dark.page, 'dark');
    assert.deepEqual(dark.errors, []);
    await dark.page.close();
  });

  test('page weight and first render with 1,000 logged plans (measured and printed; the target is 1 s)', async () => {
    await service.stop();
    service.seedLog(1000);
    await service.start();
    const first = [];
    let bytes = 0;
    for (let n = 0; n < 3; ++n) {
      const { page, errors } = await openPage('#live');
      await page.waitForFunction(() => document.getElementById('view-live').dataset.firstRenderMs, null, { timeout: 20000 });
      first.push(Number(await page.$eval('#view-live', (v) => v.dataset.firstRenderMs)));
      bytes = await page.evaluate(() => performance.getEntriesByType('resource').filter((e) => !/\/v1\//.test(e.name))
        .reduce((s, e) => s + (e.encodedBodySize || 0), performance.getEntriesByType('navigation')[0].encodedBodySize || 0));
      assert.deepEqual(errors, []);
      await page.close();
    }
    timings.live_first_render_1000_ms = first;
    timings.live_page_bytes = bytes;
    assert.ok(first.every((t) => t > 0));
    // What drawing with Plotly costs instead: the Study view's first figure (the library loaded
    // on first use), and the library's size.
    const { page, errors } = await openPage('#study');
    const t0 = await page.evaluate(() => performance.now());
    await page.setInputFiles('#study-files', path.join(fixtures, 'study/summary.json'));
    await page.waitForFunction(() => document.getElementById('study-distance').data, null, { timeout: 30000 });
    timings.study_first_plotly_figure_ms = Math.round((await page.evaluate(() => performance.now())) - t0);
    timings.plotly_bytes = await page.evaluate(() => performance.getEntriesByType('resource').filter((e) => /plotly/.test(e.name))
      .reduce((n, e) => n + (e.encodedBodySize || 0), 0));
    assert.ok(timings.plotly_bytes > 1e6);
    assert.deepEqual(errors, []);
    await page.close();
  });
});
