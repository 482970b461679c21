#!/usr/bin/env node
'use strict';
// The request side of the contract, against a running service (--url): every example the
// document gives for a request body is sent; then, for each POST operation, --count requests
// generated from its request schema (and --count / 2 queries for each GET with query parameters) (each checked valid by ajv before it is sent), and for each
// of them one mutation the schema refuses (an unknown field, a bound crossed, a wrong type, a
// required field missing, a length or count over its limit, a pattern broken; checked invalid by
// ajv). Every answer must carry a status the operation declares, with its content type and
// schema; no refused mutation may be accepted (2xx). Deterministic (--seed). Exits 1 on any
// violation. The service's own recording checks the same responses once more
// (openapi_validate.cjs).
const {Contract, cliArg} = require('./openapi_contract.cjs');

const arg = (name, fallback) => cliArg('openapi_requests.cjs --spec FILE --url URL [--count N] [--seed S] [--min N]', name, fallback);

// A small deterministic generator (mulberry32).
function rng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

const kAlphabet = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.:-';
// Values for fields whose meaning a generator cannot guess from the schema: models that exist
// and do not, and sizes that keep a plan quick (the count limit itself is tried by a mutation).
const kModels = ['fixture', 'fixture@1', 'fixture@7', 'no-such-model', 'x.y_z-1@2'];
const kMaxGeneratedItems = 3;

class Generator {
  constructor(random) {
    this.r = random;
  }
  pick(list) {
    return list[Math.floor(this.r() * list.length)];
  }
  chance(p) {
    return this.r() < p;
  }

  // A value valid against an OpenAPI schema (dereferenced). key: the property it is for.
  value(s, key) {
    if (s.nullable && this.chance(0.08)) return null;
    if (s.allOf) return this.value(mergeAll(s.allOf), key);
    if (s.oneOf) return this.value(this.pick(s.oneOf), key);
    if (s.enum) return this.pick(s.enum.filter((v) => v !== null));
    if (key === 'model' && s.type === 'string') return this.pick(kModels);
    switch (s.type) {
      case 'object': {
        const out = {};
        const required = new Set(s.required || []);
        for (const [name, p] of Object.entries(s.properties || {}))
          if (required.has(name) || this.chance(0.5)) {
            if (!required.has(name) && Object.keys(p).length <= 1 && !p.type) continue;  // "any": leave out
            out[name] = this.value(p, name);
          }
        return out;
      }
      case 'array': {
        const lo = s.minItems || 0;
        const hi = Math.min(s.maxItems === undefined ? lo + kMaxGeneratedItems : s.maxItems, lo + kMaxGeneratedItems);
        const n = lo + Math.floor(this.r() * (hi - lo + 1));
        return Array.from({length: n}, () => this.value(s.items, key));
      }
      case 'number':
      case 'integer':
        return this.number(s);
      case 'string':
        return this.string(s);
      case 'boolean':
        return this.chance(0.5);
      default:
        return {};
    }
  }

  number(s) {
    // Wide bounds (px: +-1e19) are narrowed to a road's worth; the bounds themselves are tried.
    let lo = s.minimum === undefined ? -50 : Math.max(s.minimum, -50);
    let hi = s.maximum === undefined ? 50 : Math.min(s.maximum, 50);
    if (lo > hi) [lo, hi] = [s.minimum, s.maximum];
    const exclusiveLo = s.exclusiveMinimum === true && lo === s.minimum;
    const exclusiveHi = s.exclusiveMaximum === true && hi === s.maximum;
    let v;
    const u = this.r();
    if (u < 0.1 && !exclusiveLo) v = lo;
    else if (u < 0.2 && !exclusiveHi) v = hi;
    else v = lo + (hi - lo) * this.r();
    if (exclusiveLo && v <= lo) v = lo + (hi - lo) * 1e-3;
    if (exclusiveHi && v >= hi) v = hi - (hi - lo) * 1e-3;
    if (s.type === 'integer') {
      v = Math.round(v);
      if (v < lo || (exclusiveLo && v === lo)) v = Math.ceil(lo + (exclusiveLo ? 1 : 0));
      if (v > hi || (exclusiveHi && v === hi)) v = Math.floor(hi - (exclusiveHi ? 1 : 0));
    }
    return v;
  }

  string(s) {
    const lo = s.minLength || 0;
    const max = s.maxLength === undefined ? 12 : s.maxLength;
    const pattern = s.pattern ? new RegExp(s.pattern, 'u') : null;
    for (let tries = 0; tries < 200; ++tries) {
      // Now and then exactly the longest string allowed.
      const n = this.chance(0.1) ? max : lo + Math.floor(this.r() * (Math.min(max, lo + 12) - lo + 1));
      let out = '';
      for (let k = 0; k < n; ++k) out += this.pick(kAlphabet);
      if (!pattern || pattern.test(out)) return out;
    }
    throw new Error(`cannot generate a string for pattern ${s.pattern}`);
  }
}

function mergeAll(list) {
  const out = {type: 'object', properties: {}, required: []};
  for (const s of list) {
    Object.assign(out.properties, s.properties || {});
    out.required.push(...(s.required || []));
    if (s.additionalProperties === false) out.additionalProperties = false;
  }
  return out;
}

// Every way to make value (valid against s) invalid against s: [{path, apply(value) -> value}].
function mutations(s, value, path = '') {
  const out = [];
  if (value === null || value === undefined) return out;
  if (s.allOf) return mutations(mergeAll(s.allOf), value, path);
  if (s.oneOf) {
    const branch = s.oneOf.find((b) => typeOf(value) === b.type || (b.type === 'number' && typeof value === 'number'));
    out.push({path: `${path} (in no branch)`, apply: () => true});
    if (branch && !branch.enum) out.push(...mutations(branch, value, path));
    return out;
  }
  if (s.enum) {
    out.push({path: `${path} (not in the enum)`, apply: () => 'not-one-of-them'});
    return out;
  }
  const set = (v, kind) => ({path: `${path} (${kind})`, apply: () => v});
  switch (s.type) {
    case 'object': {
      out.push({path: `${path}.unknown_field (unknown)`, apply: (o) => ({...o, unknown_field: 1})});
      out.push(set('an object was expected', 'wrong type'));
      for (const name of s.required || [])
        out.push({path: `${path}.${name} (missing)`, apply: (o) => {
          const c = {...o};
          delete c[name];
          return c;
        }});
      for (const [name, p] of Object.entries(s.properties || {}))
        if (name in value)
          for (const m of mutations(p, value[name], `${path}.${name}`))
            out.push({path: m.path, apply: (o) => ({...o, [name]: m.apply(o[name])})});
      break;
    }
    case 'array':
      out.push(set({not: 'an array'}, 'wrong type'));
      if (s.maxItems !== undefined && value.length > 0)
        out.push({path: `${path} (${s.maxItems + 1} items)`, apply: (a) => Array.from({length: s.maxItems + 1}, (_, k) => a[k % a.length])});
      if (s.minItems > 0) out.push({path: `${path} (${s.minItems - 1} items)`, apply: (a) => a.slice(0, s.minItems - 1)});
      if (value.length > 0)
        for (const m of mutations(s.items, value[0], `${path}[0]`))
          out.push({path: m.path, apply: (a) => [m.apply(a[0]), ...a.slice(1)]});
      break;
    case 'number':
    case 'integer':
      out.push(set(String(value), 'wrong type'));
      if (s.maximum !== undefined) out.push(set(s.exclusiveMaximum ? s.maximum : beyond(s.maximum, +1), 'over maximum'));
      if (s.minimum !== undefined) out.push(set(s.exclusiveMinimum ? s.minimum : beyond(s.minimum, -1), 'under minimum'));
      if (s.type === 'integer') out.push(set(value + 0.5, 'not whole'));
      break;
    case 'string':
      out.push(set(7, 'wrong type'));
      if (s.maxLength !== undefined) out.push(set('a'.repeat(s.maxLength + 1), 'over maxLength'));
      if (s.minLength > 0) out.push(set('', 'under minLength'));
      if (s.pattern) out.push(set(`${value} !`, 'pattern'));
      break;
    case 'boolean':
      out.push(set('true', 'wrong type'));
      break;
    default:
      break;
  }
  return out;
}

function typeOf(v) {
  if (Array.isArray(v)) return 'array';
  if (v === null) return 'null';
  if (typeof v === 'number') return Number.isInteger(v) ? 'integer' : 'number';
  return typeof v;
}

// Clearly past a bound, whatever its size (1e19 + 1 is 1e19 in a double).
function beyond(bound, sign) {
  return bound + sign * Math.max(1, Math.abs(bound) * 1e-3);
}

async function send(url, method, path, body) {
  const res = await fetch(url + path, body === undefined ? {method} : {
    method,
    headers: {'Content-Type': 'application/json'},
    body: JSON.stringify(body),
  });
  return {status: res.status, contentType: res.headers.get('content-type'), body: await res.text()};
}

// The concrete path of an operation (the fixture model for {name}).
function concrete(template) {
  return template.replace('{name}', 'fixture').replace('{id}', 'job-1');
}

async function main() {
  const contract = await Contract.load(arg('spec'));
  const url = arg('url');
  const count = Number(arg('count', '60'));
  const minGenerated = Number(arg('min', '200'));
  const gen = new Generator(rng(Number(arg('seed', '30'))));
  const violations = [];
  const tally = {examples: 0, valid: 0, accepted: 0, refused: 0, invalid: 0, invalidSkipped: 0};
  const statuses = new Map();
  const tried = new Map();  // mutation (operation and path) -> times sent

  const check = async (template, op, body, what, query = '') => {
    const method = body === undefined ? 'GET' : 'POST';
    const r = await send(url, method, concrete(template) + query, body);
    const key = `${method} ${template} ${r.status}`;
    statuses.set(key, (statuses.get(key) || 0) + 1);
    for (const p of contract.checkResponse(op, r.status, r.contentType, r.body, false))
      violations.push(`${what}: ${r.status}: ${p}: ${String(JSON.stringify(body)).slice(0, 300)}`);
    return r;
  };

  const posts = Object.entries(contract.doc.paths).filter(([, item]) => item.post && item.post.requestBody);
  for (const [template, item] of posts) {
    const media = item.post.requestBody.content['application/json'];
    const validate = contract.validator(media.schema);
    // The documented examples: valid against their own schema, and accepted.
    for (const [name, ex] of Object.entries(media.examples || {})) {
      ++tally.examples;
      if (!validate(ex.value)) violations.push(`${template} example ${name} is refused by its own schema: ${JSON.stringify(validate.errors)}`);
      const r = await check(template, item.post, ex.value, `${template} example ${name}`);
      if (r.status < 200 || r.status > 299) violations.push(`${template} example ${name} was not accepted: ${r.status} ${r.body.slice(0, 300)}`);
    }
    // Training jobs take seconds each: its examples are enough; the rest get --count each.
    if (template === '/v1/train') continue;
    const n = template === '/v1/plan' ? count * 2 : count;
    for (let k = 0; k < n; ++k) {
      const body = gen.value(media.schema);
      if (!validate(body)) {
        violations.push(`generator: ${template}: a generated request is invalid: ${JSON.stringify(validate.errors)}: ${JSON.stringify(body)}`);
        continue;
      }
      ++tally.valid;
      const r = await check(template, item.post, body, `${template} generated #${k}`);
      if (r.status >= 200 && r.status <= 299) ++tally.accepted;
      else ++tally.refused;
      // One mutation of it that the document refuses: the server must refuse it too.
      // The least tried kind of mutation first, so that every field and limit gets its turn.
      const options = mutations(media.schema, body);
      const least = Math.min(...options.map((o) => tried.get(`${template}${o.path}`) || 0));
      const m = gen.pick(options.filter((o) => (tried.get(`${template}${o.path}`) || 0) === least));
      tried.set(`${template}${m.path}`, least + 1);
      const bad = m.apply(body);
      if (validate(bad)) {
        ++tally.invalidSkipped;  // the mutation happened to stay valid (e.g. a oneOf branch)
        continue;
      }
      ++tally.invalid;
      const rb = await check(template, item.post, bad, `${template} mutation ${m.path}`);
      if (rb.status >= 200 && rb.status <= 299)
        violations.push(`${template}: accepted (${rb.status}) a request the document refuses (${m.path}): ${JSON.stringify(bad).slice(0, 300)}`);
    }
  }

  // The query parameters of the GET operations: generated values, and values past their schema.
  const gets = Object.entries(contract.doc.paths).filter(([, item]) => item.get && (item.get.parameters || []).some((p) => p.in === 'query'));
  for (const [template, item] of gets) {
    const query = item.get.parameters.filter((p) => p.in === 'query');
    const text = (values) => Object.entries(values).map(([k, v]) => `${k}=${encodeURIComponent(v)}`).join('&');
    for (let k = 0; k < count / 2; ++k) {
      const values = {};
      for (const p of query) if (p.required || gen.chance(0.7)) values[p.name] = gen.value(p.schema, p.name);
      ++tally.valid;
      const r = await check(template, item.get, undefined, `${template}?${text(values)}`, `?${text(values)}`);
      if (r.status >= 200 && r.status <= 299) ++tally.accepted;
      else ++tally.refused;
      // On the wire every value is text: a wrong type is text that is not a number.
      const options = [];
      for (const p of query) {
        const s = p.schema;
        const set = (v, kind) => options.push({path: `?${p.name} (${kind})`, value: v, param: p});
        if (s.maximum !== undefined) set(beyond(s.maximum, +1), 'over maximum');
        if (s.minimum !== undefined) set(beyond(s.minimum, -1), 'under minimum');
        if (s.type === 'integer') set(1.5, 'not whole');
        if (s.type === 'integer' || s.type === 'number') set('abc', 'not a number');
      }
      const least = Math.min(...options.map((o) => tried.get(`${template}${o.path}`) || 0));
      const m = gen.pick(options.filter((o) => (tried.get(`${template}${o.path}`) || 0) === least));
      tried.set(`${template}${m.path}`, least + 1);
      if (contract.validator(m.param.schema)(m.value)) {
        ++tally.invalidSkipped;
        continue;
      }
      ++tally.invalid;
      const bad = text({...values, [m.param.name]: m.value});
      const rb = await check(template, item.get, undefined, `${template}?${bad}`, `?${bad}`);
      if (rb.status >= 200 && rb.status <= 299)
        violations.push(`${template}: accepted (${rb.status}) a query the document refuses (${m.path}): ?${bad}`);
    }
  }
  console.log(`${tried.size} distinct mutations (field and kind)`);
  console.log(`openapi_requests: ${tally.examples} documented examples, ${tally.valid} generated schema-valid requests ` +
              `(${tally.accepted} accepted, ${tally.refused} refused with a declared status), ` +
              `${tally.invalid} generated requests the document refuses (${tally.invalidSkipped} mutations that stayed valid not sent)`);
  for (const [key, n] of [...statuses.entries()].sort()) console.log(`  ${String(n).padStart(5)}  ${key}`);
  if (violations.length) {
    console.log(`${violations.length} violations:`);
    for (const v of violations.slice(0, 100)) console.log(`  ${v}`);
    process.exit(1);
  }
  if (tally.valid < minGenerated) {
    console.log(`only ${tally.valid} generated schema-valid requests, fewer than --min ${minGenerated}`);
    process.exit(1);
  }
  console.log('0 undeclared statuses, 0 schema violations, 0 requests accepted that the document refuses');
}

main().catch((e) => {
  console.error(`openapi_requests: ${e.stack || e}`);
  process.exit(1);
});
