'use strict';
// service/openapi.json as a checker: the document validated and dereferenced by swagger-parser,
// its OpenAPI 3.0 schemas turned into JSON Schema (nullable, boolean exclusiveMinimum/Maximum),
// compiled by ajv; the operation a recorded request belongs to; and one check of a response
// (status declared, content type, body against its schema). Used by openapi_validate.cjs (every
// response the service tests received) and openapi_requests.cjs (generated requests).
const SwaggerParser = require('@apidevtools/swagger-parser');
const Ajv = require('ajv');

// OpenAPI 3.0.3 Schema Object -> JSON Schema (draft-07), recursively, on a copy.
function toJsonSchema(s) {
  if (Array.isArray(s)) return s.map(toJsonSchema);
  if (s === null || typeof s !== 'object') return s;
  const out = {};
  for (const [k, v] of Object.entries(s)) {
    if (k === 'nullable' || k === 'example' || k === 'xml' || k === 'externalDocs' ||
        k === 'discriminator' || k === 'readOnly' || k === 'writeOnly' || k === 'deprecated')
      continue;
    if (k === 'properties') {
      out.properties = {};
      for (const [name, p] of Object.entries(v)) out.properties[name] = toJsonSchema(p);
    } else if (k === 'exclusiveMinimum' || k === 'exclusiveMaximum') {
      continue;  // below, with minimum/maximum
    } else {
      out[k] = toJsonSchema(v);
    }
  }
  for (const [flag, bound] of [['exclusiveMinimum', 'minimum'], ['exclusiveMaximum', 'maximum']]) {
    if (s[flag] === true && typeof s[bound] === 'number') {
      out[flag] = s[bound];
      delete out[bound];
    }
  }
  if (s.nullable === true) {
    if (typeof out.type === 'string') {
      out.type = [out.type, 'null'];
      if (Array.isArray(out.enum) && !out.enum.includes(null)) out.enum = [...out.enum, null];
      return out;
    }
    return {anyOf: [out, {type: 'null'}]};
  }
  return out;
}

function baseType(contentType) {
  return String(contentType || '').split(';')[0].trim().toLowerCase();
}

// Whether a path matches an OpenAPI path template, segment by segment ({x}: one non-empty one).
function matchesTemplate(template, path) {
  if (template === '/') return path === '/';
  const t = template.split('/'), p = path.split('/');
  if (t.length !== p.length) return false;
  return t.every((seg, k) => (/^\{.+\}$/.test(seg) ? p[k].length > 0 : seg === p[k]));
}

class Contract {
  static async load(specPath) {
    const raw = JSON.parse(require('fs').readFileSync(specPath, 'utf8'));
    await SwaggerParser.validate(JSON.parse(JSON.stringify(raw)));  // throws on an invalid document
    const doc = await SwaggerParser.dereference(JSON.parse(JSON.stringify(raw)));
    return new Contract(raw, doc);
  }

  constructor(raw, doc) {
    this.raw = raw;
    this.doc = doc;
    this.ajv = new Ajv({strict: false, allErrors: true, validateFormats: false});
    this.compiled = new Map();
  }

  validator(schema) {
    if (!this.compiled.has(schema)) this.compiled.set(schema, this.ajv.compile(toJsonSchema(schema)));
    return this.compiled.get(schema);
  }

  // {template, method, op} for a request, or null when the document has no such operation.
  // Exact paths before templates; HEAD is GET; any other GET outside /v1 and /metrics is a file
  // of the dashboard, the operation of "/".
  operation(method, path) {
    const m = (method === 'HEAD' ? 'get' : String(method).toLowerCase());
    const paths = this.doc.paths;
    const templates = Object.keys(paths).sort((a, b) => a.includes('{') - b.includes('{'));
    for (const t of templates)
      if (matchesTemplate(t, path) && paths[t][m]) return {template: t, method: m, op: paths[t][m]};
    if (templates.some((t) => matchesTemplate(t, path))) return null;  // a 405
    if (m === 'get' && path.startsWith('/') && !path.startsWith('/v1/') && path !== '/metrics')
      return {template: '/', method: 'get', op: paths['/'].get};
    return null;
  }

  // The problems of one response to an operation ([] when it keeps the contract).
  checkResponse(op, status, contentType, body, isHead) {
    const declared = op.responses[String(status)] || op.responses.default;
    if (!declared) return [`status ${status} is not declared (declared: ${Object.keys(op.responses).join(', ')})`];
    const content = declared.content || {};
    const types = Object.keys(content);
    if (types.length === 0) return body ? [`status ${status} declares no body, got ${body.length} bytes`] : [];
    const type = baseType(contentType);
    if (!content[type]) return [`content type '${contentType}' is not declared for ${status} (declared: ${types.join(', ')})`];
    if (isHead || body === undefined || type !== 'application/json') return [];
    let value;
    try {
      value = JSON.parse(body);
    } catch (e) {
      return [`body is not JSON: ${e.message}`];
    }
    const schema = content[type].schema;
    if (!schema) return [];
    const validate = this.validator(schema);
    if (validate(value)) return [];
    return validate.errors.slice(0, 5).map((e) => `body${e.instancePath} ${e.message} ${JSON.stringify(e.params)}`);
  }

  // The error format's check for a response outside any operation (other methods and paths).
  checkError(body) {
    let value;
    try {
      value = JSON.parse(body);
    } catch (e) {
      return [`body is not JSON: ${e.message}`];
    }
    const validate = this.validator(this.doc.components.schemas.Error);
    return validate(value) ? [] : validate.errors.slice(0, 5).map((e) => `body${e.instancePath} ${e.message}`);
  }
}

// The value after --name on the command line; without one, fallback, or the usage and exit 2.
function cliArg(usage, name, fallback) {
  const k = process.argv.indexOf(`--${name}`);
  if (k >= 0 && k + 1 < process.argv.length) return process.argv[k + 1];
  if (fallback !== undefined) return fallback;
  console.error(`usage: ${usage} (missing --${name})`);
  process.exit(2);
}

module.exports = {Contract, toJsonSchema, baseType, matchesTemplate, cliArg};
