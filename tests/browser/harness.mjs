// The browser tests' harness: the real drcmpc-service started as a process (as
// tests/service/service_process.h does for the C++ tests: a temporary folder with its
// configuration, a store seeded by `drcmpc fixture-model --out`, a log folder, HTTP on a free
// loopback port that the service writes to its ready file, DDS off) and Debian's Chromium driven
// by playwright-core with the flags of chromiumArgs below.
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const sourceDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
export const serviceBin = process.env.DRCMPC_SERVICE_BIN || path.join(sourceDir, 'build/bin/drcmpc-service');
export const cliBin = process.env.DRCMPC_CLI_BIN || path.join(sourceDir, 'build/bin/drcmpc');
export const screenshotDir = process.env.DRCMPC_SCREENSHOT_DIR || path.join(sourceDir, 'build/screenshots');
export const chromiumPath = process.env.DRCMPC_CHROMIUM || '/usr/bin/chromium';

// Chromium as it runs on these machines: no sandbox (root), no GPU, nothing on the network
// but 127.0.0.1 (every other host name resolves to nothing).
export const chromiumArgs = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  '--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1',
];

const live = new Set();
process.on('exit', () => {
  for (const p of live) {
    try {
      process.kill(p.pid, 'SIGKILL');
    } catch {}
  }
});

function checkFile(file, what) {
  if (!fs.existsSync(file)) throw new Error(`${what} not found at ${file} (build it: scripts/build.sh)`);
}

export function run(argv, opts = {}) {
  const r = spawnSync(argv[0], argv.slice(1), { encoding: 'utf8', ...opts });
  if (r.status !== 0) throw new Error(`${argv.join(' ')} exited ${r.status}: ${r.stderr || r.stdout}`);
  return r.stdout;
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

export class Service {
  constructor({ token = null, workers = 2, dashboardDir = path.join(sourceDir, 'dashboard') } = {}) {
    checkFile(serviceBin, 'drcmpc-service');
    checkFile(cliBin, 'drcmpc');
    this.dir = fs.mkdtempSync(path.join(os.tmpdir(), 'drcmpc-dashboard-test-'));
    this.token = token;
    run([cliBin, 'fixture-model', '--out', path.join(this.dir, 'fixture.json')]);
    const config = {
      http: { host: '127.0.0.1', port: 0, threads: 24, token },
      dds: { enabled: false, domain: 0, profile: path.join(sourceDir, 'config/dds/loopback.xml') },
      models: { store: 'store', default: 'fixture', seed_file: 'fixture.json' },
      log: { dir: 'log', rotate_bytes: 16 << 20 },
      workers,
      queue_capacity: 256,
      planner_config: path.join(sourceDir, 'config/planner.json'),
      dashboard_dir: dashboardDir,
      training_base_dir: path.join(sourceDir, 'config/train'),
      training_files_dir: path.join(sourceDir, 'config'),
    };
    this.configPath = path.join(this.dir, 'service.json');
    fs.writeFileSync(this.configPath, JSON.stringify(config, null, 2) + '\n');
    this.proc = null;
  }

  get url() {
    return `http://127.0.0.1:${this.port}`;
  }

  stderr() {
    try {
      return fs.readFileSync(path.join(this.dir, 'stderr.txt'), 'utf8');
    } catch {
      return '';
    }
  }

  async start(timeoutMs = 60000) {
    const ready = path.join(this.dir, 'ready.json');
    fs.rmSync(ready, { force: true });
    const err = fs.openSync(path.join(this.dir, 'stderr.txt'), 'a');
    // setpriv --pdeathsig: the service dies with this process even when it is killed outright
    // (a ctest timeout), as tests/service/service_process.cpp arranges with PR_SET_PDEATHSIG.
    const argv = [serviceBin, '--config', this.configPath, '--ready-file', ready];
    const wrapped = fs.existsSync('/usr/bin/setpriv') ? ['/usr/bin/setpriv', '--pdeathsig', 'KILL', '--', ...argv] : argv;
    this.proc = spawn(wrapped[0], wrapped.slice(1), { stdio: ['ignore', 'ignore', err] });
    fs.closeSync(err);
    live.add(this.proc);
    this.exited = new Promise((resolve) => this.proc.on('exit', (code, sig) => {
      live.delete(this.proc);
      resolve(code ?? 128);
      void sig;
    }));
    const until = Date.now() + timeoutMs;
    while (!fs.existsSync(ready)) {
      if (this.proc.exitCode !== null) throw new Error(`drcmpc-service exited at start: ${this.stderr()}`);
      if (Date.now() > until) throw new Error(`drcmpc-service did not start: ${this.stderr()}`);
      await sleep(20);
    }
    this.port = JSON.parse(fs.readFileSync(ready, 'utf8')).http_port;
    for (;;) {
      try {
        const r = await fetch(`${this.url}/v1/health`);
        if (r.ok) break;
      } catch {}
      if (Date.now() > until) throw new Error(`drcmpc-service does not answer /v1/health: ${this.stderr()}`);
      await sleep(20);
    }
  }

  async stop() {
    if (!this.proc || this.proc.exitCode !== null) return;
    this.proc.kill('SIGTERM');
    const code = await Promise.race([this.exited, sleep(20000).then(() => null)]);
    if (code === null) {
      this.proc.kill('SIGKILL');
      await this.exited;
    }
  }

  remove() {
    fs.rmSync(this.dir, { recursive: true, force: true });
  }

  // Appends count plan records to the response log of a stopped service: copies, round robin,
  // of the records it logged, with seq numbers and times that continue the log, in a new log file
  // (service/response_log.h: drcmpc-log.NNNNNN.jsonl; the service recovers seq at start).
  seedLog(count) {
    const dir = path.join(this.dir, 'log');
    const files = fs.readdirSync(dir).filter((f) => /^drcmpc-log\.\d{6}\.jsonl$/.test(f)).sort();
    const lines = files.flatMap((f) => fs.readFileSync(path.join(dir, f), 'utf8').split('\n').filter(Boolean)).map((l) => JSON.parse(l));
    if (!lines.length) throw new Error('seedLog: the log has no records to copy');
    let seq = lines[lines.length - 1].seq;
    const t0 = Date.now() - count * 50;
    const out = [];
    for (let k = 0; k < count; ++k) {
      const r = structuredClone(lines[k % lines.length]);
      r.seq = ++seq;
      r.time = new Date(t0 + 50 * k).toISOString();
      out.push(JSON.stringify(r));
    }
    const index = files.length ? Number(files[files.length - 1].slice(11, 17)) + 1 : 1;
    fs.writeFileSync(path.join(dir, `drcmpc-log.${String(index).padStart(6, '0')}.jsonl`), out.join('\n') + '\n');
    return seq;
  }

  async request(method, route, body, headers = {}) {
    const r = await fetch(this.url + route, {
      method,
      headers: body === undefined ? headers : { 'Content-Type': 'application/json', ...headers },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    const text = await r.text();
    let json = null;
    try {
      json = JSON.parse(text);
    } catch {}
    return { status: r.status, json, text };
  }

  async plan(body) {
    const r = await this.request('POST', '/v1/plan', body);
    if (r.status !== 200) throw new Error(`POST /v1/plan: ${r.status} ${r.text}`);
    return r.json;
  }
}

// A fresh Chromium profile per call; the caller closes the context.
export async function launchBrowser() {
  checkFile(chromiumPath, 'Chromium (apt-get install chromium; scripts/install-deps.sh does)');
  let chromium;
  try {
    ({ chromium } = await import('playwright-core'));
  } catch (e) {
    throw new Error(`playwright-core is not installed (scripts/dashboard-deps.sh runs npm ci): ${e.message}`);
  }
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'drcmpc-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    args: chromiumArgs,
    headless: true,
    viewport: { width: 1400, height: 900 },
  });
  const close = context.close.bind(context);
  context.close = async () => {
    await close();
    fs.rmSync(profile, { recursive: true, force: true });
  };
  return context;
}

// Every console error and uncaught page error of a page, for the "no console errors" checks.
export function watchConsole(page) {
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console: ${m.text()} (${m.location().url || ''})`);
  });
  page.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
  return errors;
}

// A process to its end: resolves on exit status 0, rejects with the end of its stderr otherwise.
export function runAsync(argv) {
  return new Promise((resolve, reject) => {
    const p = spawn(argv[0], argv.slice(1), { stdio: ['ignore', 'ignore', 'pipe'] });
    let err = '';
    p.stderr.on('data', (d) => { err += d; });
    p.on('error', reject);
    p.on('exit', (code) => (code === 0 ? resolve() : reject(new Error(`${argv.join(' ')} exited ${code}: ${err.slice(-2000)}`))));
  });
}

// `drcmpc study` and then `drcmpc report` into a folder of their own, moved to out when both are
// done (as scripts/run.sh makes the demo study): a page never sees a summary without its report.
export async function studyWithReport(configPath, out) {
  const partial = `${out}.partial`;
  fs.rmSync(partial, { recursive: true, force: true });
  await runAsync([cliBin, 'study', '--config', configPath, '--out', partial, '--jobs', '1']);
  await runAsync([cliBin, 'report', partial]);
  fs.mkdirSync(path.dirname(out), { recursive: true });
  fs.renameSync(partial, out);
  return out;
}

// The end of a test file: the browser closed, the service stopped and its folder removed, the
// test's own folder removed (each may be missing when the start failed).
export async function tearDown(browser, service, work) {
  if (browser) await browser.close();
  if (service) {
    await service.stop();
    service.remove();
  }
  if (work) fs.rmSync(work, { recursive: true, force: true });
}
