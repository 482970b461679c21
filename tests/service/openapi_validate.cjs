#!/usr/bin/env node
'use strict';
// Checks every HTTP response the service tests received (the files of --captures, one JSON line
// a response: method, path, status, content_type, body; service/response_capture.h) against
// --spec: for a request of a documented operation, its status is declared for that operation,
// its content type is one the status declares, and a JSON body matches that schema; a request
// outside every operation (another method, an unknown path, a request line that never arrived)
// must get an error status in the one error format. Prints the counts; exits 1 on any violation
// or when fewer than --min responses were checked.
const fs = require('fs');
const path = require('path');
const {Contract, cliArg} = require('./openapi_contract.cjs');

const arg = (name, fallback) => cliArg('openapi_validate.cjs --spec FILE --captures DIR [--min N]', name, fallback);

// Statuses a request outside the document's operations may get: no route (404), another method
// (405), a broken request (400), or a limit of the connection gate.
const kOutsideStatuses = new Set([400, 404, 405, 408, 411, 413, 431, 500, 503]);

async function main() {
  const contract = await Contract.load(arg('spec'));
  const dir = arg('captures');
  const min = Number(arg('min', '1'));
  const files = fs.existsSync(dir) ? fs.readdirSync(dir).filter((f) => f.endsWith('.jsonl')).sort() : [];
  const byOperation = new Map();
  const violations = [];
  let checked = 0, outside = 0, torn = 0;
  for (const f of files) {
    const text = fs.readFileSync(path.join(dir, f), 'utf8');
    const lines = text.split('\n');
    lines.forEach((line, k) => {
      if (!line) return;
      let r;
      try {
        r = JSON.parse(line);
      } catch (e) {
        // Only the last line of a file can be torn (a service killed while writing it).
        if (k === lines.length - 1) return void ++torn;
        return void violations.push(`${f}:${k + 1}: not a JSON line`);
      }
      ++checked;
      const where = `${f}:${k + 1}: ${r.method} ${r.path} -> ${r.status} (${r.content_type})`;
      const found = r.path ? contract.operation(r.method, r.path) : null;
      let problems;
      if (found) {
        const key = `${found.method.toUpperCase()} ${found.template} ${r.status}`;
        byOperation.set(key, (byOperation.get(key) || 0) + 1);
        problems = contract.checkResponse(found.op, r.status, r.content_type, r.body, r.method === 'HEAD');
      } else {
        ++outside;
        problems = [];
        if (!kOutsideStatuses.has(r.status)) problems.push(`status ${r.status} for a request outside every operation`);
        if (r.method !== 'HEAD') problems.push(...contract.checkError(r.body === undefined ? '' : r.body));
      }
      for (const p of problems) violations.push(`${where}: ${p}`);
    });
  }
  console.log(`openapi_validate: ${checked} responses in ${files.length} capture files checked against ${arg('spec')}`);
  console.log(`  ${checked - outside} to documented operations, ${outside} outside them (other methods, unknown paths, no request line), ${torn} torn last lines skipped`);
  for (const [key, n] of [...byOperation.entries()].sort()) console.log(`  ${String(n).padStart(6)}  ${key}`);
  if (violations.length) {
    console.log(`${violations.length} violations:`);
    for (const v of violations.slice(0, 100)) console.log(`  ${v}`);
    process.exit(1);
  }
  if (checked < min) {
    console.log(`only ${checked} responses checked, fewer than --min ${min}: were the service tests run (ctest fixture service_traffic)?`);
    process.exit(1);
  }
  console.log('0 undeclared statuses, 0 content-type or schema violations');
}

main().catch((e) => {
  console.error(`openapi_validate: ${e.stack || e}`);
  process.exit(1);
});
