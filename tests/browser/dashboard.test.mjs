// Browser tests of the dashboard: Debian's Chromium (headless, driven by playwright-core)
// against a real drcmpc-service that has answered plans. Run by ctest as browser.dashboard
// (tests/browser/CMakeLists.txt) or by hand: node --test tests/browser/dashboard.test.mjs
// Screenshots: build/screenshots/*.png (DRCMPC_SCREENSHOT_DIR).
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { Service, cliBin, launchBrowser, run, screenshotDir, sourceDir, studyWithReport, tearDown, watchConsole } from './harness.mjs';

const TOKEN = 'dashboard-test-token';
const HORIZON = JSON.parse(fs.readFileSync(path.join(sourceDir, 'config/planner.json'), 'utf8')).horizon; // N
// How long the page takes to render is printed, never asserted: ctest runs this test beside the
// container, Slurm and service load tests on 2 cores, so a time limit would fail for the load,
// not for the dashboard. The target (1 s) and the measurements are in docs/dashboard.md. The
// waits below have generous timeouts that only catch a hang.
const fixtures = path.join(sourceDir, 'tests/browser/fixtures');

let service;
let browser;
let work;
const timings = {};

fs.mkdirSync(screenshotDir, { recursive: true });
const shot = (page, name) => page.screenshot({ path: path.join(screenshotDir, `${name}.png`), fullPage: true });

async function openPage(hash = '#live') {
  const page = await browser.newPage();
  const errors = watchConsole(page);
  await page.goto(`${service.url}/${hash}`);
  await page.waitForSelector('body[data-ready="1"]');
  return { page, errors };
}

// The series drawn in an SVG chart (dashboard/js/svg.js) as {role, label, n, x}: n is the number
// of points of the series, x the pixel x of its markers.
const series = (page, id) =>
  page.evaluate((id) => [...document.querySelectorAll(`#${id} svg.chart g.series`)].map((g) => ({
    role: g.dataset.role, label: g.dataset.label, n: Number(g.dataset.points),
    x: [...g.querySelectorAll('circle, rect, path')].map((m) => m.getBBox().x),
  })), id);
// The traces of a Plotly graph div as {role, name, n, type}.
const traces = (page, id) =>
  page.evaluate((id) => {
    const gd = document.getElementById(id);
    return (gd && gd.data ? gd.data : []).map((t) => ({ role: t.meta && t.meta.role, name: t.name, n: t.x ? t.x.length : 0, type: t.type }));
  }, id);

// Tables that leave their panel (or the page wider than the window): [] when all fit. A table
// may scroll inside a container of its own within the panel; the per-step tables must fit whole.
const tablesOutsidePanels = (page) =>
  page.evaluate(() => {
    const bad = [];
    for (const t of document.querySelectorAll('.view:not([hidden]) table')) {
      const panel = t.closest('.panel');
      const a = t.getBoundingClientRect();
      if (!panel || a.width === 0) continue;
      let box = t;
      if (!t.classList.contains('steps-table'))
        for (let e = t.parentElement; e && e !== panel; e = e.parentElement)
          if (['auto', 'scroll'].includes(getComputedStyle(e).overflowX)) box = e;
      const r = box.getBoundingClientRect();
      const p = panel.getBoundingClientRect();
      if (r.left < p.left - 1 || r.right > p.right + 1)
        bad.push(`${t.id || t.dataset.obstacle || t.className}: ${Math.round(r.left)}-${Math.round(r.right)} px, its panel ${Math.round(p.left)}-${Math.round(p.right)} px`);
    }
    const w = document.documentElement.scrollWidth;
    if (w > innerWidth + 1) bad.push(`the page is ${w} px wide in a ${innerWidth} px window`);
    return bad;
  });
// Numeric cells (td.num) under headers that are not right-aligned as they are: [] when none.
const misalignedHeaders = (page) =>
  page.evaluate(() => {
    const bad = [];
    for (const t of document.querySelectorAll('.view:not([hidden]) table')) {
      const ths = [...t.querySelectorAll('thead th')];
      const row = t.querySelector('tbody tr');
      if (!row) continue;
      [...row.children].forEach((td, k) => {
        if (td.classList.contains('num') && ths[k] && getComputedStyle(ths[k]).textAlign !== 'right')
          bad.push(`${t.id || t.className}: "${ths[k].textContent}"`);
      });
    }
    return bad;
  });
// Clicks the live list's row of the response to request_id.
async function selectLive(page, requestId) {
  await page.evaluate((id) => {
    const tr = [...document.querySelectorAll('#live-list tr[data-seq]')].find((t) =>
      window.Dash.app.views.live.state.bySeq.get(Number(t.dataset.seq)).response.request_id === id);
    tr.click();
  }, requestId);
  await page.waitForFunction((id) => document.querySelector('#live-facts dd[data-key="request id"]').textContent === id, requestId);
}
// The colour drawn at a road series' third-last point ([r, g, b, a]; in view, away from the
// markers at the end): the road's SVG rendered into a canvas, so that what is on top, and how
// opaque, counts.
const roadColour = (page, id, role) =>
  page.evaluate(async ([id, role]) => {
    const svg = document.querySelector(`#${id} svg.chart`);
    const line = svg.querySelector(`g.series[data-role="${role}"] polyline:not(.halo)`);
    const pts = line.getAttribute('points').trim().split(' ').map((p) => p.split(',').map(Number));
    const [x, y] = pts[pts.length - 3];
    const vb = svg.viewBox.baseVal;
    const clone = svg.cloneNode(true);
    clone.setAttribute('width', vb.width);
    clone.setAttribute('height', vb.height);
    const img = new Image();
    img.src = 'data:image/svg+xml;charset=utf-8,' + encodeURIComponent(new XMLSerializer().serializeToString(clone));
    await img.decode();
    const c = document.createElement('canvas');
    [c.width, c.height] = [vb.width, vb.height];
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0, vb.width, vb.height);
    return [...ctx.getImageData(Math.round(x), Math.round(y), 1, 1).data];
  }, [id, role]);
// The window at size, once the charts have been redrawn for it (they redraw 150 ms after a
// resize, and count it in body[data-resize-redraws]: waited on, not slept for).
async function resizeAndRedraw(page, size) {
  const now = page.viewportSize();
  if (now.width === size.width && now.height === size.height) return;
  const before = Number(await page.evaluate(() => document.body.dataset.resizeRedraws || 0));
  await page.setViewportSize(size);
  await page.waitForFunction((n) => Number(document.body.dataset.resizeRedraws || 0) > n, before);
}
// The screenshots of docs/dashboard.md: the window at 1200 x 760 (files under 200 KB), then back.
async function docShot(page, name) {
  const size = page.viewportSize();
  await resizeAndRedraw(page, { width: 1200, height: 760 });
  await page.screenshot({ path: path.join(screenshotDir, `doc-${name}.png`) });
  await resizeAndRedraw(page, size);
}

// Four obstacles, two per lane.
const fourObstacles = [
  { id: 'obstacle-1', px: 9, py: 0.5, theta: 0, v: 1 },
  { id: 'obstacle-2', px: 16, py: 1.5, theta: 0, v: 1 },
  { id: 'obstacle-3', px: 24, py: 0.5, theta: 0, v: 1 },
  { id: 'obstacle-4', px: 30, py: 1.5, theta: 0, v: 1 },
];

const scenario2Obstacles = [
  { id: 'obstacle-1', px: 10, py: 0.5, theta: 0, v: 1 },
  { id: 'obstacle-2', px: 20, py: 1.5, theta: 0, v: 1 },
];

// A client that drives a short closed loop through the service: each step starts where the
// previous plan's first step ended; the obstacle moves at constant velocity.
async function drive(client, planner, steps, obstacles = [{ id: 'obstacle-1', px: 10, py: 0.5, theta: 0, v: 1 }], extra = {}) {
  let ego = { px: 0, py: 0.5, theta: 0, v: 10 };
  let u = { a: 0, delta: 0 };
  for (let k = 0; k < steps; ++k) {
    const r = await service.plan({ client_id: client, request_id: `${client}-${k}`, planner, ego, obstacles, u_prev: u, v_ref: 15, ...extra });
    const [px, py, theta, v] = r.states[1];
    ego = { px, py, theta: ((theta % (2 * Math.PI)) + 2 * Math.PI) % (2 * Math.PI), v: Math.min(15, Math.max(0, v)) };
    u = { a: r.controls[0][0], delta: r.controls[0][1] };
    obstacles = obstacles.map((o) => ({ ...o, px: o.px + 0.1 * o.v }));
  }
}

// A second model version with a real training report (metadata.steps), trained by the service
// while the first tests run: the smoke configuration cut to a few seconds of work.
let trainJob;
async function startTraining() {
  const config = JSON.parse(fs.readFileSync(path.join(sourceDir, 'config/train/smoke.json'), 'utf8'));
  config.data.episodes = 4;
  config.data.steps = 20;
  Object.assign(config.fit, { search_budget: 40, random_subsets: 3 });
  Object.assign(config.fit.epsilon, { resamples: 10, contexts: 10 });
  const r = await service.request('POST', '/v1/train', { model: 'fixture', config }, { Authorization: `Bearer ${TOKEN}` });
  assert.equal(r.status, 202, r.text);
  trainJob = { id: r.json.job.id, started: Date.now() };
}
async function trainingDone() {
  for (;;) {
    const j = (await service.request('GET', `/v1/jobs/${trainJob.id}`)).json.job;
    if (j.state === 'succeeded') break;
    assert.notEqual(j.state, 'failed', `training job failed: ${j.error}`);
    // A hang check, not a speed limit (the job takes seconds; its time is printed with the others).
    assert.ok(Date.now() - trainJob.started < 240000, 'the small training job has not finished in 240 s');
    await new Promise((r) => setTimeout(r, 200));
  }
  timings.training_ms = Date.now() - trainJob.started;
}

// The smoke study (config/studies/smoke.json) run for real by `drcmpc study` (and its report,
// whose claims the Study view shows), in the background while the first tests run: the study view
// is tested on its actual summary.json and mmd.csv.
let smokeStudy;
function startSmokeStudy(out) {
  const started = Date.now();
  smokeStudy = studyWithReport(path.join(sourceDir, 'config/studies/smoke.json'), out).then((dir) => {
    timings.smoke_study_ms = Date.now() - started;
    return dir;
  });
  smokeStudy.catch(() => {}); // awaited (and reported) by the study test
}

before(async () => {
  work = fs.mkdtempSync(path.join(os.tmpdir(), 'drcmpc-dashboard-files-'));
  // The service serves a copy of the dashboard, into which the smoke study writes the demo study
  // the Study view's button loads (what scripts/run.sh does with dashboard/demo/study/).
  const dashboard = path.join(work, 'dashboard');
  fs.cpSync(path.join(sourceDir, 'dashboard'), dashboard, { recursive: true });
  fs.rmSync(path.join(dashboard, 'demo'), { recursive: true, force: true });
  startSmokeStudy(path.join(dashboard, 'demo/study'));
  service = new Service({ token: TOKEN, dashboardDir: dashboard });
  await service.start();
  browser = await launchBrowser();
});

after(async () => {
  await tearDown(browser, service, work);
  if (Object.keys(timings).length) console.log(`# dashboard timings: ${JSON.stringify(timings)}`);
});

describe('dashboard', { concurrency: false }, () => {
  let livePage;

  test('live view: an empty log is a message, not a blank page', async () => {
    livePage = await openPage('#live');
    const { page, errors } = livePage;
    await page.waitForSelector('#live-road .msg');
    assert.match(await page.textContent('#live-road'), /No plans logged yet/);
    assert.match(await page.textContent('#status'), /service ok/);
    // No demo study yet (the smoke study is still running): no button for it, and no probe.
    await page.waitForFunction(() => window.Dash.ui.serviceFacts() !== null);
    assert.equal(await page.$eval('#study-demo', (b) => b.hidden), true, 'the demo-study button is hidden without a demo study');
    await shot(page, 'live-empty');
    assert.deepEqual(errors, []);
    // Served uncompressed even to a client that accepts Brotli (service/http_api.cpp, setBody).
    const r = await fetch(`${service.url}/vendor/plotly-cartesian.min.js`, { headers: { 'Accept-Encoding': 'br, gzip' } });
    assert.equal(r.status, 200);
    assert.equal(r.headers.get('content-encoding'), null);
    assert.ok((await r.arrayBuffer()).byteLength > 1e6);
  });

  test('live view: refreshes as plans arrive; one ego trace of N+1 points, one N-point prediction per obstacle', async () => {
    const t0 = Date.now();
    await drive('test-drive', 'cmpc', 12);
    await service.plan({ client_id: 'test-mix', request_id: 'mix-nmpc', planner: 'nmpc', ego: { px: 0, py: 0.5, theta: 0, v: 10 }, obstacles: scenario2Obstacles });
    await service.plan({ client_id: 'test-mix', request_id: 'mix-cmpc', planner: 'cmpc', ego: { px: 0, py: 0.5, theta: 0, v: 10 }, obstacles: scenario2Obstacles });
    // Four obstacles, three consecutive DRCMPC steps (the layout test's live and playback tables).
    await drive('test-four', 'drcmpc', 3, fourObstacles, { epsilon: 0.1 });
    const last = await service.plan({ client_id: 'test-mix', request_id: 'mix-drcmpc', planner: 'drcmpc', ego: { px: 0, py: 0.5, theta: 0, v: 10 }, obstacles: scenario2Obstacles, epsilon: 0.1 });
    timings.plans_posted_ms = Date.now() - t0;
    assert.equal(last.states.length, HORIZON + 1);
    await startTraining();

    const { page, errors } = livePage;
    // The page opened on the empty log picks the plans up by itself (it polls /v1/log).
    await page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length >= 18, null, { timeout: 15000 });
    await page.waitForFunction(() => /mix-drcmpc/.test(document.getElementById('live-facts').textContent));
    const t = await series(page, 'live-road');
    const ego = t.filter((x) => x.role === 'ego-plan');
    const pred = t.filter((x) => x.role === 'prediction');
    assert.equal(ego.length, 1, 'one ego plan trace');
    assert.equal(ego[0].n, HORIZON + 1, 'the ego plan has N+1 points');
    assert.equal(pred.length, 2, 'one predicted trace per obstacle');
    for (const p of pred) {
      assert.equal(p.n, HORIZON, `${p.label} has N points`);
      assert.match(p.label, /CKME|constant velocity/);
    }
    assert.equal(t.filter((x) => x.role === 'obstacle-now').length, 2);
    // Safety circles: one around each obstacle now and at each predicted point.
    assert.equal(await page.locator('#live-road .safety:not(.scrub)').count(), 2 * (1 + HORIZON));
    // The legend says what the circles and the lane lines are.
    const key = await page.$$eval('#live-road .legend-key', (xs) => xs.map((x) => x.textContent));
    assert.ok(key.some((x) => /solid circle: radius √d_safe = 0\.71 m around an obstacle now/.test(x)), key.join(' | '));
    assert.ok(key.some((x) => /dotted circles: the same around each predicted position/.test(x)));
    assert.ok(key.some((x) => /lane centres/.test(x)) && key.some((x) => /road edges/.test(x)) && key.some((x) => /lane divider/.test(x)));
    // A radius used above the one asked for is explained: the planner widened it.
    const widened = last.epsilon_effective.flat().some((e, k) => e > 1.01 * last.epsilon[k % HORIZON] + 1e-9);
    assert.equal(await page.locator('#live-steps .epsilon-note').count(), widened ? 1 : 0);
    if (widened) assert.match(await page.textContent('#live-steps .epsilon-note'), /widened the MMD radius to ε asked \+ the distance/);
    timings.epsilon_widened = widened;
    // DR bounds of the DRCMPC response, status, iterations and solve time.
    const risk = await series(page, 'live-risk');
    assert.equal(risk.filter((x) => x.role === 'risk').length, 2);
    const facts = await page.textContent('#live-facts');
    assert.match(facts, /statussolved/);
    assert.match(facts, /iterations\d+/);
    assert.match(facts, /solve time[\d.]+ ms/);
    // One per-step table per obstacle, N rows each.
    assert.equal(await page.locator('#live-steps-table table.steps-table').count(), 2);
    assert.equal(await page.locator('#live-steps-table tbody tr').count(), 2 * HORIZON);
    assert.deepEqual(await misalignedHeaders(page), []);
    await shot(page, 'live');

    // Selecting an NMPC response: constant-velocity predictions, no DR bounds.
    await page.click('#live-list tr:has-text("nmpc")');
    await page.waitForFunction(() => /mix-nmpc/.test(document.getElementById('live-facts').textContent));
    const n = await series(page, 'live-road');
    assert.ok(n.filter((x) => x.role === 'prediction').every((x) => /constant velocity/.test(x.label)));
    assert.match(await page.textContent('#live-risk'), /Only DRCMPC responses carry them/);
    await shot(page, 'live-nmpc');

    // The DR-CVaR chart of the DRCMPC response with a nearly active bound (-0.0018 m^2) beside a
    // far obstacle's -80 m^2: the near one is drawn well clear of the 0 line, the unit is said.
    await selectLive(page, 'mix-drcmpc');
    const gap = await page.evaluate(() => {
      const live = window.Dash.app.views.live.state;
      const r = live.records.find((x) => x.response.request_id === 'mix-drcmpc');
      const view = window.Dash.data.planView(r.request, r.response);
      view.risk = [view.risk[0].map(() => -0.0018), view.risk[1].map(() => -80)];
      const div = document.getElementById('live-risk');
      window.Dash.ui.drawLine(div, window.Dash.figures.riskSpec(view), 230);
      const zero = div.querySelector('line.hline').getBoundingClientRect();
      const near = div.querySelector('g.series[data-role="risk"] circle').getBoundingClientRect();
      const label = [...div.querySelectorAll('.axis-label')].map((t) => t.textContent).join(' ');
      return { px: near.top + near.height / 2 - zero.top, label };
    });
    assert.ok(gap.px >= 10, `-0.0018 is drawn ${gap.px.toFixed(1)} px from the 0 line`);
    assert.match(gap.label, /DR-CVaR bound \[m²\]/);
    assert.deepEqual(errors, []);
  });

  test('layout: every table stays inside its panel with 1, 2 and 4 obstacles at 900 and 1920 px', async () => {
    const page = await browser.newPage();
    const errors = watchConsole(page);
    await page.goto(`${service.url}/#live`);
    await page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length >= 18);
    for (const width of [900, 1920]) {
      await page.setViewportSize({ width, height: 900 });
      for (const id of ['test-drive-11', 'mix-drcmpc', 'test-four-2']) {
        await selectLive(page, id);
        assert.deepEqual(await tablesOutsidePanels(page), [], `live, ${id}, ${width} px`);
      }
    }
    await page.setViewportSize({ width: 1400, height: 900 });
    await page.selectOption('#live-client', 'test-four'); // a short list: a smaller screenshot
    await page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length === 3);
    await docShot(page, 'live');
    // Playback of the four-obstacle session: the step's tables beside the distance chart.
    await page.goto(`${service.url}/#playback`);
    await page.waitForFunction(() => [...document.querySelectorAll('#pb-session option')].some((o) => o.text.startsWith('test-four')));
    for (const client of ['test-four', 'test-drive']) {
      const value = await page.$eval('#pb-session', (s, c) => [...s.options].find((o) => o.text.startsWith(c)).value, client);
      await page.selectOption('#pb-session', value);
      await page.waitForFunction(() => document.querySelector('#pb-steps-table'));
      for (const width of [1920, 900]) {
        await page.setViewportSize({ width, height: 900 });
        assert.deepEqual(await tablesOutsidePanels(page), [], `playback, ${client}, ${width} px`);
      }
    }
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('playback: a client session of the service log; the slider changes the displayed step', async () => {
    const { page, errors } = await openPage('#playback');
    await page.waitForFunction(() => document.querySelectorAll('#pb-session option').length >= 2);
    const value = await page.$eval('#pb-session', (s) => [...s.options].find((o) => o.text.startsWith('test-drive')).value);
    await page.selectOption('#pb-session', value);
    await page.waitForFunction(() => /1 of 12/.test(document.getElementById('pb-step').textContent));
    // The ego's marker does not move on screen (the view follows the ego); its path grows.
    const egoX = async () => (await page.$eval('#pb-road svg.chart', (svg) => Number(svg.dataset.xRange.split(',')[0])));
    const before = { step: await page.textContent('#pb-step'), x: await egoX() };
    await page.focus('#pb-slider');
    for (let k = 0; k < 5; ++k) await page.keyboard.press('ArrowRight');
    await page.waitForFunction(() => /6 of 12/.test(document.getElementById('pb-step').textContent));
    const after = { step: await page.textContent('#pb-step'), x: await egoX() };
    // Simulated time: the drive's request ids number consecutive steps, so step 5 is t = 0.5 s.
    assert.match(after.step, /step 5 \(6 of 12\) · t = 0\.50 s \(simulated\)/);
    assert.equal(await page.$eval('#pb-time', (s) => s.value), 'sim');
    assert.match(await page.textContent('#pb-series'), /t = k·dt \[s\] \(simulated time\)/);
    const xMax = await page.$eval('#pb-series svg.chart', (svg) => Number(svg.dataset.x1));
    assert.ok(xMax > 1.1 && xMax < 1.2, `the distance chart ends at t = 1.1 s (+2 %): ${xMax}`);
    assert.notEqual(after.step, before.step);
    assert.ok(after.x > before.x + 1, `the ego moved on (${before.x} -> ${after.x})`);
    // Paths so far: 6 points each; the plan of that step: N+1 points.
    const t = await series(page, 'pb-road');
    assert.equal(t.find((x) => x.role === 'ego-path').n, 6);
    assert.equal(t.find((x) => x.role === 'ego-plan').n, HORIZON + 1);
    assert.equal(t.filter((x) => x.role === 'prediction').length, 1);
    await shot(page, 'playback-session');
    // Wall time is the other choice.
    await page.selectOption('#pb-time', 'wall');
    await page.waitForFunction(() => /log time/.test(document.getElementById('pb-step').textContent));
    assert.match(await page.textContent('#pb-series'), /log time, wall clock/);
    await page.selectOption('#pb-time', 'sim');

    // The whole episode's road: zoom, pan and unequal axis scales.
    await page.check('#pb-whole');
    const range = () => page.$eval('#pb-road svg.chart', (svg) => ({ x: svg.dataset.xRange.split(',').map(Number), equal: svg.dataset.equal,
      road: svg.querySelector('rect.road-surface').getBoundingClientRect().height }));
    const whole = await range();
    await page.click('#view-playback .road-zoom-in');
    const zoomed = await range();
    const span = (r) => r.x[1] - r.x[0];
    assert.ok(Math.abs(span(whole) / span(zoomed) - 1.5) < 0.05, `zoom in: ${span(whole)} m -> ${span(zoomed)} m`);
    const box = await page.locator('#pb-road svg.chart').boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width / 2 - 200, box.y + box.height / 2, { steps: 4 });
    await page.mouse.up();
    const panned = await range();
    assert.ok(panned.x[0] > zoomed.x[0] + 1, `dragging left pans right: ${zoomed.x[0]} -> ${panned.x[0]}`);
    await page.click('#view-playback .road-reset');
    await page.uncheck('#view-playback .road-equal');
    const unequal = await range();
    assert.equal(unequal.equal, 'false');
    assert.ok(unequal.road >= 150 && unequal.road > whole.road, `the road is ${whole.road.toFixed(0)} px high with equal scales, ${unequal.road.toFixed(0)} px without`);
    await docShot(page, 'playback');
    await page.check('#view-playback .road-equal');
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('playback: an episode file of drcmpc simulate, opened in the browser; play advances', async () => {
    const file = path.join(work, 'episode.jsonl');
    run([cliBin, 'simulate', '--scenario', path.join(sourceDir, 'config/scenarios/scenario1.json'), '--planner', 'cmpc',
      '--behavior', 'adversarial', '--model', path.join(service.dir, 'fixture.json'), '--steps', '30', '--out', file]);
    const { page, errors } = await openPage('#playback');
    await page.setInputFiles('#pb-file', file);
    await page.waitForFunction(() => /1 of 30/.test(document.getElementById('pb-step').textContent));
    assert.match(await page.textContent('#pb-source-msg'), /episode\.jsonl: 1 episode/);
    assert.match(await page.textContent('#pb-summary'), /min distance/);
    await page.selectOption('#pb-speed', '4');
    await page.click('#pb-play');
    await page.waitForFunction(() => Number(document.getElementById('view-playback').dataset.step) >= 5, null, { timeout: 10000 });
    await page.click('#pb-play'); // pause
    await page.focus('#pb-slider');
    await page.keyboard.press('End');
    await page.waitForFunction(() => /30 of 30/.test(document.getElementById('pb-step').textContent));
    const t = await series(page, 'pb-road');
    assert.equal(t.find((x) => x.role === 'ego-path').n, 30);
    assert.equal(t.find((x) => x.role === 'obstacle-path').n, 30);
    assert.equal(t.find((x) => x.role === 'ego-plan').n, HORIZON + 1);
    const d = await series(page, 'pb-series');
    assert.equal(d.find((x) => x.role === 'distance').n, 30);
    await shot(page, 'playback-file');
    const header = JSON.parse(fs.readFileSync(file, 'utf8').split('\n')[0]);
    assert.equal(await page.textContent('#pb-rerun-command'),
      `build/bin/drcmpc simulate --scenario config/scenarios/scenario1.json --planner cmpc --behavior adversarial --seed ${header.seed} --steps 30` +
      (header.model ? ` --store models --model ${header.model.name}@${header.model.version}` : '') + ' --out rerun.jsonl');

    // A study's run file: its 64-bit seed shown exactly, and the study's command re-runs it.
    const runFile = path.join(work, 'scenario1.cmpc.adversarial.r007.jsonl');
    fs.writeFileSync(runFile, fs.readFileSync(file, 'utf8').replace(/"seed":\s*\d+/, '"seed": 5948829012792328039'));
    await page.setInputFiles('#pb-file', runFile);
    await page.waitForFunction(() => /r007/.test(document.getElementById('pb-session').textContent));
    assert.match(await page.textContent('#pb-summary'), /seed 5948829012792328039,/);
    assert.match(await page.textContent('#pb-rerun-command'),
      /^rm STUDY_DIR\/rows\/scenario1\.cmpc\.adversarial\.r007\.json && build\/bin\/drcmpc study --config STUDY\.json --out STUDY_DIR$/);

    // An ego driving on the road's edge (y = 2 m) stays visible on the edge line: its path is
    // drawn light blue there, not in the line's dark grey.
    const edgeFile = path.join(work, 'edge.jsonl');
    fs.writeFileSync(edgeFile, fs.readFileSync(file, 'utf8').split('\n').map((l) => {
      if (!l.includes('"record":"step"') && !l.includes('"record": "step"')) return l;
      const r = JSON.parse(l);
      r.states.ego[1] = 2;
      return JSON.stringify(r);
    }).join('\n'));
    await page.setInputFiles('#pb-file', edgeFile);
    await page.waitForFunction(() => /edge\.jsonl/.test(document.getElementById('pb-session').textContent));
    await page.focus('#pb-slider');
    await page.keyboard.press('End');
    await page.waitForFunction(() => /30 of 30/.test(document.getElementById('pb-step').textContent));
    const [r, g, b] = await roadColour(page, 'pb-road', 'ego-path');
    assert.ok((r + g + b) / 3 > 120 && b > r + 30, `the ego path on the road edge is drawn rgb(${r}, ${g}, ${b})`);

    // Malformed files: a message, the page stays.
    const bad = path.join(work, 'broken.jsonl');
    fs.writeFileSync(bad, 'this is not json\n{"also": "no episode"}\n');
    await page.setInputFiles('#pb-file', bad);
    await page.waitForSelector('#pb-source-msg .msg-error');
    assert.match(await page.textContent('#pb-source-msg'), /Cannot play broken\.jsonl/);
    assert.match(await page.textContent('#pb-source-msg'), /neither an episode log/);
    await shot(page, 'playback-malformed');
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('study: the smoke study\'s own summary.json and mmd.csv (drcmpc study, served as the demo study) as box plots and tables', async () => {
    const out = await smokeStudy;
    const summary = JSON.parse(fs.readFileSync(path.join(out, 'summary.json'), 'utf8'));
    const mmdLines = fs.readFileSync(path.join(out, 'mmd.csv'), 'utf8').trim().split('\n');
    const scenarioI = summary.rows.filter((r) => r.scenario === 'scenario1' && !r.failed && !r.ns_sweep);
    const label = (r) => (r.planner === 'drcmpc' ? `drcmpc ε=${r.epsilon}` : r.planner);
    const settings = [...new Set(scenarioI.map(label))].sort();
    const cells = new Set(scenarioI.map((r) => `${label(r)}|${r.behavior}`));
    assert.ok(settings.length >= 3 && mmdLines.length > 1, `the smoke study has rows (${settings}) and an MMD table`);

    const { page, errors } = await openPage('#study');
    // The service's health now says there is a demo study: the button shows.
    await page.waitForSelector('#study-demo:not([hidden])', { timeout: 10000 });
    await page.click('#study-demo'); // served by the service: demo/study/{summary.json,mmd.csv}
    await page.waitForFunction(() => document.getElementById('study-distance').data && document.getElementById('study-time').data, null, { timeout: 30000 });
    assert.match(await page.textContent('#study-msg'), /summary\.json: study "smoke"/);
    await page.selectOption('#study-scenario', 'scenario1');
    await page.waitForFunction(() => /^I$/.test(document.querySelector('#study-violations-table tbody tr td').textContent.trim()));
    for (const id of ['study-distance', 'study-time']) {
      const t = await traces(page, id);
      assert.equal(t.length, new Set(scenarioI.map((r) => r.behavior)).size, `${id}: one box trace per behaviour`);
      assert.ok(t.every((x) => x.type === 'box' && x.n > 0));
    }
    const cats = await page.evaluate(() => [...new Set(document.getElementById('study-distance').data.flatMap((t) => t.x))]);
    assert.deepEqual(cats.sort(), settings);
    // Every box's points are the rows' minimum distances: the plotted values are the file's.
    const plotted = await page.evaluate(() => document.getElementById('study-distance').data.flatMap((t) => t.y).sort((a, b) => a - b));
    assert.deepEqual(plotted, scenarioI.map((r) => r.min_distance_any_m).sort((a, b) => a - b));
    assert.ok((await page.locator('#study-distance g.trace.boxes path.box').count()) >= cells.size);
    assert.equal(await page.locator('#study-violations-table tbody tr').count(), cells.size);
    assert.equal(await page.locator('#study-mmd-table tbody tr').count(), mmdLines.length - 1);
    await shot(page, 'study-smoke');
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('study (fixture with three epsilons and a failed run): box plots by planner x behaviour x epsilon with the threshold; violations and MMD tables', async () => {
    const { page, errors } = await openPage('#study');
    await page.setInputFiles('#study-files', [path.join(fixtures, 'study/summary.json'), path.join(fixtures, 'study/mmd.csv')]);
    await page.waitForFunction(() => document.getElementById('study-distance').data && document.getElementById('study-time').data, null, { timeout: 30000 });
    for (const id of ['study-distance', 'study-time']) {
      const t = await traces(page, id);
      assert.equal(t.length, 3, `${id}: one box trace per behaviour`);
      assert.ok(t.every((x) => x.type === 'box' && x.n > 0));
    }
    const cats = await page.evaluate(() => [...new Set(document.getElementById('study-distance').data.flatMap((t) => t.x))]);
    assert.deepEqual(cats.sort(), ['cmpc', 'drcmpc ε=0.05', 'drcmpc ε=0.1', 'drcmpc ε=0.2', 'nmpc']);
    const line = await page.evaluate(() => document.getElementById('study-distance').layout.shapes.find((s) => s.type === 'line'));
    assert.ok(Math.abs(line.y0 - Math.sqrt(0.5)) < 1e-9, 'threshold line at sqrt(d_safe)');
    // Boxes are drawn (SVG paths of the box traces), not only configured.
    assert.ok((await page.locator('#study-distance g.trace.boxes path.box').count()) >= 15);
    assert.equal(await page.locator('#study-violations-table tbody tr').count(), 15); // 5 settings x 3 behaviours, scenario I
    assert.ok((await page.locator('#study-mmd-table tbody tr').count()) === 12);
    await shot(page, 'study');
    await docShot(page, 'study');
    assert.deepEqual(await misalignedHeaders(page), []);
    // Seeds exactly as the file has them (64-bit: JSON.parse alone rounds them), and the command
    // that re-runs a selected run.
    const text = fs.readFileSync(path.join(fixtures, 'study/summary.json'), 'utf8');
    const seedOf = (key) => new RegExp(`"key": "${key.replace(/\./g, '\\.')}"[^}]*?"seed": (\\d+)`).exec(text)[1];
    const shown = await page.$$eval('#study-violating-runs tbody tr', (trs) => trs.map((tr) => [tr.dataset.key, tr.querySelector('td.seed').textContent]));
    assert.ok(shown.length >= 2);
    for (const [key, seed] of shown) assert.equal(seed, seedOf(key), key);
    assert.ok(shown.some(([, seed]) => BigInt(seed) > BigInt(Number.MAX_SAFE_INTEGER)), 'a seed beyond 2^53 is among them');
    await page.click(`#study-violating-runs tr[data-key="${shown[0][0]}"]`);
    assert.equal(await page.textContent('#study-rerun-command'),
      `rm STUDY_DIR/rows/${shown[0][0]}.json && build/bin/drcmpc study --config config/studies/dashboard-fixture.json --out STUDY_DIR`);
    assert.match(await page.textContent('#study-rerun'), new RegExp(`seed ${shown[0][1]}`));
    // All scenarios: I and II in boxes of their own.
    await page.selectOption('#study-scenario', '');
    await page.waitForFunction(() => document.getElementById('study-distance').data.some((t) => t.x.some((c) => c.startsWith('II · '))));
    const all = await page.evaluate(() => [...new Set(document.getElementById('study-distance').data.flatMap((t) => t.x))]);
    assert.deepEqual(all.sort(), ['I', 'II'].flatMap((sc) => ['cmpc', 'drcmpc ε=0.05', 'drcmpc ε=0.1', 'drcmpc ε=0.2', 'nmpc'].map((x) => `${sc} · ${x}`)).sort());
    await page.selectOption('#study-scenario', 'scenario2');
    await page.waitForFunction(() => /II/.test(document.querySelector('#study-violations-table tbody tr td').textContent));
    assert.match(await page.textContent('#study-failed'), /a run that failed/);

    const bad = path.join(work, 'summary.json');
    fs.writeFileSync(bad, '{"format": "drcmpc-study-summary/1", "rows": ');
    await page.setInputFiles('#study-files', bad);
    await page.waitForSelector('#study-msg .msg-error');
    assert.match(await page.textContent('#study-msg'), /summary\.json: not JSON/);
    await shot(page, 'study-malformed');
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('models: versions with per-step held-out error and epsilon; activation asks for the token', async () => {
    await trainingDone();

    const { page, errors } = await openPage('#models');
    await page.waitForSelector('#versions-table');
    assert.equal(await page.locator('#versions-table tbody tr').count(), 2);
    assert.match(await page.textContent('#models-table'), /fixture/);
    // The active version (2, just trained) has a report: held-out errors and epsilon per step.
    await page.waitForSelector('#model-steps-table');
    assert.equal(await page.locator('#model-steps-table tbody tr').count(), HORIZON);
    await page.waitForFunction(() => document.getElementById('models-error-plot').data, null, { timeout: 30000 });
    const e = await traces(page, 'models-error-plot');
    assert.equal(e.filter((x) => x.role === 'model-error').length, 3);
    assert.ok(e.every((x) => x.n === HORIZON));
    // Errors on a log axis; every axis says its unit; the radius axis has round ticks.
    const axes = await page.evaluate(() => {
      const L = document.getElementById('models-error-plot')._fullLayout;
      return { type: L.yaxis.type, titles: [L.xaxis, L.yaxis, L.yaxis2].map((a) => a.title.text),
        y2ticks: [...document.querySelectorAll('#models-error-plot .y2tick text')].map((t) => t.textContent) };
    });
    assert.equal(axes.type, 'log');
    for (const t of axes.titles) assert.match(t, /\[.+\]/, `axis title with a unit: ${t}`);
    assert.ok(axes.y2ticks.length >= 2);
    for (const t of axes.y2ticks) assert.ok(/^\d+(\.\d\d?)?$/.test(t) && String(Number(t)).replace(/^0\.0*|\./g, '').length <= 2, `round ε tick: ${t}`);
    await shot(page, 'models');
    await docShot(page, 'models');

    // Version 1 (the fixture) has none: a message says so.
    await page.click('#versions-table tr[data-version="1"] td:first-child');
    await page.waitForFunction(() => /v1: per-step/.test(document.getElementById('models-detail-title').textContent));
    await page.waitForSelector('#models-detail .msg-warn');
    assert.match(await page.textContent('#models-detail'), /no training report/);

    // Activate version 1: the service has a token, so the dashboard asks for it.
    await page.click('#versions-table button[data-version="1"]');
    await page.waitForSelector('#models-token-form:not([hidden])');
    await page.fill('#models-token', 'wrong-token-123');
    await page.click('#models-token-submit');
    await page.waitForFunction(() => /refused this token/.test(document.getElementById('models-token-prompt').textContent));
    await page.fill('#models-token', TOKEN);
    await page.click('#models-token-submit');
    await page.waitForFunction(() => /version 1 is active \(was 2\)/.test(document.getElementById('models-activate-msg').textContent));
    const v = await service.request('GET', '/v1/models/fixture/versions');
    assert.equal(v.json.active_version, 1);
    await page.waitForSelector('#versions-table tr[data-version="1"] .pill-solved');
    await shot(page, 'models-activated');
    // Expected 401s are answers the dashboard handles; Chromium still logs them as failed loads.
    assert.deepEqual(errors.filter((x) => !/status of 401/.test(x)), []);
    await page.close();
  });

  test('plotting library missing (a checkout before scripts/dashboard-deps.sh): said once per view, never fetched, no console errors', async () => {
    const vendor = path.join(work, 'dashboard/vendor');
    fs.renameSync(vendor, `${vendor}.off`);
    try {
      const { page, errors } = await openPage('#study');
      const asked = [];
      page.on('request', (r) => /vendor\//.test(r.url()) && asked.push(r.url()));
      await page.setInputFiles('#study-files', [path.join(fixtures, 'study/summary.json'), path.join(fixtures, 'study/mmd.csv')]);
      await page.waitForSelector('#view-study > .plotly-missing');
      await page.waitForFunction(() => /Chart not drawn/.test(document.getElementById('study-time').textContent));
      assert.match(await page.textContent('#view-study > .plotly-missing'), /run scripts\/dashboard-deps\.sh/);
      assert.match(await page.textContent('#study-distance'), /Chart not drawn/);
      await page.selectOption('#study-scenario', 'scenario2'); // redraws: still one message
      await page.goto(`${service.url}/#models`);
      await page.waitForSelector('#versions-table');
      await page.click('#versions-table tr[data-version="2"] td:first-child');
      await page.waitForSelector('#view-models > .plotly-missing');
      for (const view of ['#view-study', '#view-models']) assert.equal(await page.locator(`${view} .plotly-missing`).count(), 1, view);
      assert.deepEqual(asked, [], 'the missing library is never asked for');
      assert.deepEqual(errors, []);
      await page.close();
    } finally {
      fs.renameSync(`${vendor}.off`, vendor);
    }
  });

  test('live view: first render with 1,000 logged responses', async () => {
    // 1,000 more responses in the log: the service is stopped, the plans it logged so far are
    // copied round robin with new seq numbers into a new log file, and it is started again (it
    // recovers seq from the newest line). Real responses, without 1,000 solves on a shared machine.
    await service.stop();
    service.seedLog(1000);
    await service.start();

    // First render: the newest responses drawn (list, road, status); then the older ones of the
    // newest 1,000 are fetched and listed too.
    const measure = async (name) => {
      const page = await browser.newPage();
      const errors = watchConsole(page);
      await page.goto(`${service.url}/#live`);
      await page.waitForFunction(() => document.getElementById('view-live').dataset.firstRenderMs, null, { timeout: 20000 });
      await page.waitForFunction(() => document.querySelectorAll('#live-list tr[data-seq]').length === 1000, null, { timeout: 20000 });
      const r = await page.evaluate(() => ({
        first: Number(document.getElementById('view-live').dataset.firstRenderMs),
        count: Number(document.getElementById('view-live').dataset.firstRenderCount),
        all: performance.now(),
      }));
      const history = (await series(page, 'live-history')).reduce((n, x) => n + x.n, 0);
      assert.equal(history, 1000, 'the solve-time chart shows the 1,000 responses');
      assert.ok((await series(page, 'live-road')).some((x) => x.role === 'ego-plan'));
      if (name) {
        await shot(page, name);
        // A click on the solve-time chart's left end selects an old response: the list scrolls
        // to it. Then the arrow keys move the selection.
        const before = await page.$eval('#view-live', (v) => v.dataset.selectedSeq);
        await page.locator('#live-history svg.chart').scrollIntoViewIfNeeded();
        const box = await page.locator('#live-history svg.chart').boundingBox();
        await page.mouse.click(box.x + 70, box.y + 60);
        await page.waitForFunction((b) => document.getElementById('view-live').dataset.selectedSeq !== b, before);
        const seen = await page.evaluate(() => {
          const list = document.getElementById('live-list').getBoundingClientRect();
          const tr = document.querySelector('#live-list tr.selected').getBoundingClientRect();
          return { seq: Number(document.getElementById('view-live').dataset.selectedSeq), inside: tr.top >= list.top && tr.bottom <= list.bottom + 1 };
        });
        assert.ok(seen.inside, `the selected row (seq ${seen.seq}) is scrolled into the list's view`);
        const rows = await page.$$eval('#live-list tr[data-seq]', (trs) => trs.map((t) => Number(t.dataset.seq)));
        const at = rows.indexOf(seen.seq);
        assert.ok(at > 500, `an old response was selected (row ${at})`);
        await page.focus('#live-list');
        await page.keyboard.press('ArrowUp');
        await page.waitForFunction((s) => document.getElementById('view-live').dataset.selectedSeq === String(s), rows[at - 1]);
        await page.keyboard.press('ArrowDown');
        await page.waitForFunction((s) => document.getElementById('view-live').dataset.selectedSeq === String(s), rows[at]);
        await page.keyboard.press('Home');
        await page.waitForFunction((s) => document.getElementById('view-live').dataset.selectedSeq === String(s), rows[0]);
        assert.ok(await page.$eval('#live-list', (l) => l.scrollTop < 5), 'Home scrolls the list back to the top');
      }
      assert.deepEqual(errors, []);
      await page.close();
      return r;
    };
    const runs = [await measure('live-1000'), await measure(null), await measure(null)];
    const first = runs.map((r) => r.first);
    timings.live_1000 = { first_render_ms: first, all_1000_listed_ms: runs.map((r) => Math.round(r.all)) };
    for (const r of runs) assert.ok(r.count >= 1 && r.count <= 100, `the first render draws the newest page (${r.count})`);
    // Reported (timings, printed at the end), not asserted: see the note at the top.
    console.log(`# first render with 1,000 responses logged: ${first.join(', ')} ms (target 1 s, not asserted)`);
  });

  test('unreachable service and a page opened from a file: clear messages, never a blank page', async () => {
    await livePage.page.close();
    const { page } = await openPage('#live');
    await page.waitForSelector('#live-list tr[data-seq]');
    await service.stop();
    // While it stops the service answers 503 shutting_down (http.shutdown_grace_ms), then nothing:
    // the page says each in turn, ending at "does not answer".
    await page.waitForFunction(() => /does not answer/.test(document.getElementById('live-feed-msg')?.textContent ?? ''),
      null, { timeout: 15000 });
    assert.ok(await page.locator('#live-feed-msg .msg-error').count() > 0);
    await page.waitForFunction(() => /unreachable/.test(document.getElementById('status').textContent), null, { timeout: 15000 });
    // The responses loaded before stay on screen.
    assert.ok((await page.locator('#live-list tr[data-seq]').count()) > 0);
    await shot(page, 'live-unreachable');
    await page.close();

    // Offline: index.html from disk; no service, files still open.
    const off = await browser.newPage();
    const errors = watchConsole(off);
    await off.goto('file://' + path.join(sourceDir, 'dashboard/index.html') + '#playback');
    await off.waitForSelector('body[data-ready="1"]');
    assert.match(await off.textContent('#status'), /no service/);
    await off.setInputFiles('#pb-file', path.join(work, 'episode.jsonl'));
    await off.waitForFunction(() => /1 of 30/.test(document.getElementById('pb-step').textContent));
    assert.equal((await series(off, 'pb-road')).find((x) => x.role === 'ego-plan').n, HORIZON + 1);
    await off.goto('file://' + path.join(sourceDir, 'dashboard/index.html') + '#live');
    await off.waitForSelector('#live-feed-msg .msg-error');
    assert.match(await off.textContent('#live-feed-msg'), /opened from a file/);
    await shot(off, 'offline-file');
    assert.deepEqual(errors, []);
    await off.close();
  });
});
