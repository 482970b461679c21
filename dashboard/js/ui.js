// DOM helpers, the HTTP client of the service's API and plotting with a clear message when the
// plotting library is missing. window.Dash.ui
(function (root) {
  'use strict';
  const Dash = (root.Dash = root.Dash || {});
  const D = () => Dash.data;

  function escapeHtml(s) {
    return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
  }

  // el('div', {class: 'x', onclick: f}, 'text', child, ...)
  function el(tag, attrs, ...children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v === undefined || v === null || v === false) continue;
      if (k.startsWith('on') && typeof v === 'function') e.addEventListener(k.slice(2), v);
      else if (k === 'class') e.className = v;
      else if (k === 'dataset') Object.assign(e.dataset, v);
      else if (v === true) e.setAttribute(k, '');
      else e.setAttribute(k, v);
    }
    for (const c of children.flat()) {
      if (c === undefined || c === null || c === false) continue;
      e.append(c instanceof Node ? c : document.createTextNode(String(c)));
    }
    return e;
  }

  // A message box in place of content: kind is info, warn or error.
  function message(container, kind, text, detail) {
    container.replaceChildren(
      el('div', { class: `msg msg-${kind}`, role: kind === 'error' ? 'alert' : 'status' },
        el('strong', {}, text), detail ? el('div', { class: 'msg-detail' }, detail) : null),
    );
  }
  function messageEl(kind, text, detail) {
    const d = el('div');
    message(d, kind, text, detail);
    return d.firstChild;
  }

  const fmt = {
    num(x, digits = 2) {
      return typeof x === 'number' && Number.isFinite(x) ? x.toFixed(digits) : '–';
    },
    sig(x, digits = 3) {
      return typeof x === 'number' && Number.isFinite(x) ? Number(x.toPrecision(digits)).toString() : '–';
    },
    // A certified DR-CVaR bound: null is -inf (the MMD ball holds no distribution).
    bound(x) {
      return x === null ? '−∞' : fmt.sig(x);
    },
    time(iso, digits = 3) {
      const d = new Date(iso);
      if (Number.isNaN(d.getTime())) return iso || '';
      return d.toISOString().slice(11, digits ? 20 + digits : 19);
    },
    bytes(n) {
      if (typeof n !== 'number') return '–';
      return n < 1024 ? `${n} B` : n < 1 << 20 ? `${(n / 1024).toFixed(1)} KiB` : `${(n / (1 << 20)).toFixed(1)} MiB`;
    },
  };

  // --- API -------------------------------------------------------------------------------------

  class ApiError extends Error {
    constructor(message, status, code) {
      super(message);
      this.status = status;
      this.code = code;
    }
  }

  const servedByService = () => root.location && /^https?:$/.test(root.location.protocol);

  // fetch JSON from the service (same origin). Errors are ApiError with a message for the user:
  // unreachable service, non-JSON answers and the API's {"error": {code, message, field}}.
  async function apiFetch(path, options = {}) {
    if (!servedByService())
      throw new ApiError('This page was opened from a file, not from drcmpc-service: there is no service to ask ' +
        '(open files in Playback and Study; for Live and Models open http://127.0.0.1:PORT/ of a running service, PORT its http.port).', 0, 'no_service');
    const ctl = new AbortController();
    const timer = setTimeout(() => ctl.abort(), options.timeoutMs || 10000);
    let res;
    let text;
    try {
      res = await fetch(path, { ...options, signal: ctl.signal, cache: 'no-store' });
      text = await res.text();
    } catch (e) {
      throw new ApiError(`The service does not answer (${path}: ${e.name === 'AbortError' ? 'timed out' : e.message}).`, 0, 'unreachable');
    } finally {
      clearTimeout(timer);
    }
    let body = null;
    try {
      body = text ? Dash.data.parseJsonExact(text) : null; // 64-bit integers (seeds) kept exactly
    } catch (e) {
      throw new ApiError(`${path}: HTTP ${res.status}, an answer that is not JSON`, res.status, 'not_json');
    }
    if (!res.ok) {
      const err = body && body.error ? body.error : {};
      throw new ApiError(`${path}: HTTP ${res.status} ${err.code || ''}${err.message ? ': ' + err.message : ''}`, res.status, err.code);
    }
    return body;
  }

  const api = {
    get: (path, opts) => apiFetch(path, opts),
    post: (path, body, headers = {}) =>
      apiFetch(path, { method: 'POST', headers: { 'Content-Type': 'application/json', ...headers }, body: JSON.stringify(body) }),
  };

  // --- plotting --------------------------------------------------------------------------------

  // SVG charts (dashboard/js/svg.js), drawn for the container's width. The width is measured
  // once and kept (reading it after each DOM change would force a layout per chart, which with a
  // 1,000-row list costs more than the drawing); the SVG scales to the container anyway
  // (width 100%, viewBox), and a resize redraws at the new width.
  function chartWidth(div) {
    if (!div.__width) div.__width = div.clientWidth || (div.closest('.view') || document.body).clientWidth - 40 || 900;
    return div.__width;
  }
  function drawSvg(div, render) {
    div.__draw = render;
    div.classList.add('svg-plot');
    if (!div.__tools) attachChartTools(div);
    div.innerHTML = render(chartWidth(div));
  }

  // Under every SVG chart: a hover readout (the nearest marker's description, and the pointer's
  // coordinates on the road) and a download of the chart as an SVG file.
  function attachChartTools(div) {
    const readout = el('div', { class: 'readout', id: div.id ? `${div.id}-readout` : null, 'aria-live': 'polite' }, '\u00a0');
    const save = el('button', { type: 'button', class: 'svg-download', title: 'download this chart as an SVG file' }, 'SVG');
    const bar = el('div', { class: 'chart-tools' }, readout, save);
    div.after(bar);
    div.__tools = bar;
    save.addEventListener('click', () => {
      const svg = div.querySelector('svg.chart');
      if (svg) download(`${div.id || 'chart'}.svg`, svgText(svg), 'image/svg+xml');
    });
    div.addEventListener('mousemove', (ev) => {
      const svg = ev.target.closest && ev.target.closest('svg.chart');
      if (!svg) return;
      let best = null;
      let bestD = 24; // px: markers farther than this from the pointer are not read out
      for (const m of svg.querySelectorAll('g.series > :is(circle, rect, path)')) {
        const t = m.querySelector('title');
        if (!t) continue;
        const b = m.getBoundingClientRect();
        const d = Math.hypot(b.left + b.width / 2 - ev.clientX, b.top + b.height / 2 - ev.clientY);
        if (d < bestD) [best, bestD] = [t.textContent, d];
      }
      let where = '';
      if (svg.classList.contains('road')) {
        const box = svg.getBoundingClientRect();
        const unit = svg.viewBox.baseVal.width / box.width;
        const [x0] = svg.dataset.xRange.split(',').map(Number);
        const [, y1] = svg.dataset.yRange.split(',').map(Number);
        const x = x0 + ((ev.clientX - box.left) * unit - Number(svg.dataset.left)) / Number(svg.dataset.scale);
        const y = y1 - ((ev.clientY - box.top) * unit - 8) / Number(svg.dataset.yScale);
        where = `pointer (${x.toFixed(2)}, ${y.toFixed(2)}) m`;
      }
      readout.textContent = [best, where].filter(Boolean).join(' · ') || '\u00a0';
      div.dataset.readout = best || '';
    });
  }
  // A standalone SVG file of a chart: the XML header, the namespace, and its size in pixels.
  function svgText(svg) {
    const clone = svg.cloneNode(true);
    const vb = svg.viewBox.baseVal;
    clone.setAttribute('width', vb.width);
    clone.setAttribute('height', vb.height);
    clone.setAttribute('font-family', 'sans-serif');
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + new XMLSerializer().serializeToString(clone);
  }
  // Saves text as a file through the browser (no server).
  function download(name, text, type) {
    const url = URL.createObjectURL(new Blob([text], { type }));
    const a = el('a', { href: url, download: name, hidden: true });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
  }
  // The road with zoom and pan (buttons, the wheel, dragging) and a switch for unequal axis
  // scales, kept per road across redraws (a new plan, the next playback step): zoom and pan are
  // relative to the view's own range, which in playback follows the ego.
  function drawRoad(div, spec, opts = {}) {
    const view = div.__roadView || (div.__roadView = { zoom: 1, dx: 0, dy: 0, equal: true });
    if (!div.__roadControls) attachRoadControls(div, view);
    drawSvg(div, (w) => Dash.svg.road(spec, w, { ...opts, view, equal: view.equal, height: opts.unequalHeight || 260 }) +
      Dash.svg.legend(spec.series, spec.legendExtras));
  }
  const ZOOM_STEP = 1.5;
  function attachRoadControls(div, view) {
    const redraw = () => {
      if (div.__draw) div.innerHTML = div.__draw(chartWidth(div));
    };
    const clampZoom = (z) => Math.min(200, Math.max(0.05, z));
    const equalBox = el('input', { type: 'checkbox', class: 'road-equal', checked: true });
    const bar = el('div', { class: 'road-controls' },
      el('button', { type: 'button', class: 'road-zoom-out', title: 'zoom out', 'aria-label': 'zoom out' }, '−'),
      el('button', { type: 'button', class: 'road-zoom-in', title: 'zoom in', 'aria-label': 'zoom in' }, '+'),
      el('button', { type: 'button', class: 'road-reset' }, 'reset view'),
      el('label', {}, equalBox, ' equal axis scales (round circles)'),
      el('span', { class: 'muted' }, 'drag to pan, wheel to zoom'));
    div.before(bar);
    div.__roadControls = bar;
    div.classList.add('road-plot');
    bar.addEventListener('click', (ev) => {
      const b = ev.target.closest('button');
      if (!b) return;
      if (b.classList.contains('road-zoom-in')) view.zoom = clampZoom(view.zoom * ZOOM_STEP);
      else if (b.classList.contains('road-zoom-out')) view.zoom = clampZoom(view.zoom / ZOOM_STEP);
      else Object.assign(view, { zoom: 1, dx: 0, dy: 0 });
      redraw();
    });
    equalBox.addEventListener('change', () => {
      view.equal = equalBox.checked;
      view.dy = 0;
      redraw();
    });
    // Pixel to metres: the SVG is drawn in viewBox units, shown scaled to the element's width.
    const geometry = () => {
      const svg = div.querySelector('svg.road');
      if (!svg) return null;
      const box = svg.getBoundingClientRect();
      const unit = svg.viewBox.baseVal.width / box.width;
      const [x0, x1] = svg.dataset.xRange.split(',').map(Number);
      return { box, unit, x0, x1, s: Number(svg.dataset.scale), sy: Number(svg.dataset.yScale), left: Number(svg.dataset.left) };
    };
    div.addEventListener('wheel', (ev) => {
      const g = geometry();
      if (!g) return;
      ev.preventDefault();
      const f = ev.deltaY < 0 ? 1.25 : 1 / 1.25;
      const z = clampZoom(view.zoom * f);
      // Zoom about the pointer: the x under it stays where it is.
      const x = g.x0 + ((ev.clientX - g.box.left) * g.unit - g.left) / g.s;
      const c = (g.x0 + g.x1) / 2;
      view.dx += (x - c) * (1 - view.zoom / z);
      view.zoom = z;
      redraw();
    }, { passive: false });
    let drag = null;
    div.addEventListener('pointerdown', (ev) => {
      const g = geometry();
      if (!g || ev.button !== 0) return;
      drag = { x: ev.clientX, y: ev.clientY, dx: view.dx, dy: view.dy, g };
      div.setPointerCapture(ev.pointerId);
    });
    div.addEventListener('pointermove', (ev) => {
      if (!drag) return;
      view.dx = drag.dx - ((ev.clientX - drag.x) * drag.g.unit) / drag.g.s;
      view.dy = drag.dy + ((ev.clientY - drag.y) * drag.g.unit) / drag.g.sy;
      redraw();
    });
    const end = () => (drag = null);
    div.addEventListener('pointerup', end);
    div.addEventListener('pointercancel', end);
  }
  function drawLine(div, spec, height = 240) {
    drawSvg(div, (w) => Dash.svg.lineChart(spec, w, height) + Dash.svg.legend(spec.series));
  }
  let resizeTimer = null;
  let resizeRedraws = 0;
  root.addEventListener('resize', () => {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(() => {
      redrawSvg(document, true);
      // Observable state for the browser tests: how many resizes the charts have followed.
      document.body.dataset.resizeRedraws = String(++resizeRedraws);
    }, 150);
  });
  // Redraws the visible charts whose container changed width (or all, after a resize).
  function redrawSvg(container, all) {
    const charts = [...container.querySelectorAll('.svg-plot')].filter((d) => d.__draw && d.offsetParent !== null);
    const widths = charts.map((d) => d.clientWidth);
    charts.forEach((d, k) => {
      if (!widths[k] || (!all && widths[k] === d.__width)) return;
      d.__width = widths[k];
      d.innerHTML = d.__draw(widths[k]);
    });
  }

  // What the service's health says (GET /v1/health, asked by js/app.js every few seconds): the
  // page learns from its "dashboard" facts whether the plotting library and the demo study are
  // there, instead of probing for them (a probe of a missing file is a 404 in the console).
  let facts = null;
  let factsArrived;
  const factsReady = new Promise((resolve) => (factsArrived = resolve));
  function setServiceFacts(health) {
    facts = health;
    factsArrived(health);
    root.dispatchEvent(new CustomEvent('dash-health', { detail: health }));
  }
  const serviceFacts = () => facts;

  // Plotly (the study's box plots, the models' chart), loaded on first use: a few seconds of
  // start-up on a busy machine that the live view must not wait for. Tried once per page: when
  // it is missing every chart says so without asking again.
  const PLOTLY_SRC = 'vendor/plotly-cartesian.min.js';
  const PLOTLY_MISSING = `dashboard/${PLOTLY_SRC} is not installed in this checkout: run scripts/dashboard-deps.sh ` +
    '(scripts/build.sh and scripts/run.sh run it), then reload this page.';
  let plotlyPromise = null;
  function loadPlotly() {
    if (root.Plotly) return Promise.resolve(root.Plotly);
    if (!plotlyPromise)
      plotlyPromise = (async () => {
        const health = servedByService() ? await Promise.race([factsReady, new Promise((r) => setTimeout(() => r(null), 5000))]) : null;
        if (health && health.dashboard && health.dashboard.plotting_library === false) throw new Error(PLOTLY_MISSING);
        await new Promise((resolve, reject) => {
          const s = document.createElement('script');
          s.src = PLOTLY_SRC;
          s.onload = resolve;
          s.onerror = () => reject(new Error(PLOTLY_MISSING));
          document.head.append(s);
        });
        if (!root.Plotly) throw new Error(`${PLOTLY_SRC} loaded but defines no Plotly`);
        return root.Plotly;
      })();
    return plotlyPromise;
  }

  // The plotting library's failure, said once at the top of the view (its charts point there).
  function sayPlottingMissing(div, text) {
    const section = div.closest('.view') || document.body;
    if (!section.querySelector(':scope > .plotly-missing'))
      section.prepend(el('div', { class: 'msg msg-error plotly-missing', role: 'alert' },
        el('strong', {}, 'The plotting library did not load, so the charts of this view are not drawn.'), el('div', { class: 'msg-detail' }, text)));
    message(div, 'info', 'Chart not drawn: the plotting library is missing (see the message at the top).');
  }

  const plotConfig = { responsive: true, displaylogo: false, modeBarButtonsToRemove: ['lasso2d', 'select2d'] };

  // Draws a Plotly figure into div (after loading Plotly), or a message when it cannot.
  async function plot(div, fig) {
    const ticket = (div.__plotTicket = (div.__plotTicket || 0) + 1);
    if (!root.Plotly) message(div, 'info', 'Loading the plotting library…');
    let P;
    try {
      P = await loadPlotly();
    } catch (e) {
      if (ticket === div.__plotTicket) sayPlottingMissing(div, e.message);
      return;
    }
    if (ticket !== div.__plotTicket) return;
    if (div.querySelector(':scope > .msg')) div.replaceChildren();
    await P.react(div, fig.data, { autosize: true, ...fig.layout }, plotConfig);
    div.dataset.plotted = String(ticket);
  }
  function purge(div) {
    div.__plotTicket = (div.__plotTicket || 0) + 1;
    if (root.Plotly && div.data) root.Plotly.purge(div);
  }
  function resizePlots(container) {
    redrawSvg(container);
    if (!root.Plotly) return;
    for (const d of container.querySelectorAll('.js-plotly-plot')) root.Plotly.Plots.resize(d);
  }

  function readFile(file) {
    return new Promise((resolve, reject) => {
      const r = new FileReader();
      r.onload = () => resolve(r.result);
      r.onerror = () => reject(new Error(`${file.name}: cannot read the file (${r.error && r.error.message})`));
      r.readAsText(file);
    });
  }

  // An HTML table from rows of cells; cells may be strings, numbers or nodes. A header may be
  // {text, class}: class "num" right-aligns it over its right-aligned numbers.
  function table(headers, rows, attrs = {}) {
    return el('table', { class: 'grid', ...attrs },
      el('thead', {}, el('tr', {}, headers.map((h) => (typeof h === 'object' ? el('th', { class: h.class, title: h.title }, h.text) : el('th', {}, h))))),
      el('tbody', {}, rows.map((r) => el('tr', r.attrs || {}, (r.cells || r).map((c) => (c instanceof Node && c.tagName === 'TD' ? c : el('td', {}, c)))))));
  }
  const numHeader = (text, title) => ({ text, class: 'num', title });

  // The per-step tables of a plan (Dash.data.stepRows), one per obstacle so that any number of
  // obstacles fits the panel: the planned ego position, the obstacle's prediction, their planned
  // distance (red below sqrt(d_safe)) and, for DRCMPC, the certified bound (red above 0), the
  // radius used and the radius asked for, with a note when the planner widened the radius.
  function stepsTable(view, attrs = {}, scrub = null) {
    const rows = D().stepRows(view);
    const labels = D().shortLabels(view.obstacles.map((o) => o.id));
    if (!rows.length) return messageEl('info', 'This response has no planned steps.');
    const dr = Array.isArray(view.risk) && view.risk.length > 0;
    const pt = (p) => (p ? `(${fmt.num(p[0])}, ${fmt.num(p[1])})` : '–');
    const thr = Math.sqrt(view.dSafe);
    const { id, class: cls, ...rest } = attrs;
    const sat = Array.isArray(view.saturationRadius) && view.saturationRadius.length > 0;
    const dist = Array.isArray(view.distanceToDistributions) && view.distanceToDistributions.length > 0;
    let widest = null; // the largest epsilon used / epsilon asked
    const tables = view.obstacles.map((o, k) => {
      // Short headers (the obstacle is the table's title, its full id on hover): with four
      // obstacles and 64-character ids every column stays in the panel.
      const headers = [numHeader('i', 'planning step'), { text: 'ego (x, y) [m]', title: 'the planned ego position x(i)' },
        { text: 'pred. (x, y) [m]', title: `${o.id}: predicted position at step i` }, numHeader('dist. [m]', 'planned distance ego - prediction')];
      if (dr) headers.push(numHeader('bound [m²]', 'DR-CVaR bound; <= 0 certifies the constraint'), numHeader('ε used', 'epsilon_effective'),
        ...(view.epsilon ? [numHeader('ε asked', 'the radius asked for (epsilon)')] : []));
      // The dial's range, when the response has it: beyond ε sat. a larger radius changes nothing;
      // ε dist. is the radius at which the ball first holds a probability distribution. One
      // column, the two values one above the other: two columns would not fit the half-width
      // playback panel at 1280 px.
      if (sat || dist) headers.push({ text: ['ε sat.', el('br'), 'ε dist.'], class: 'num dial',
        title: 'saturation_radius (above: beyond it a larger epsilon changes nothing) and distance_to_distributions ' +
          '(below: the MMD distance from the embedding to the nearest probability distribution)' });
      const body = rows.map((s) => {
        const c = s.obs[k];
        const cells = [el('td', { class: 'num' }, s.i), pt(s.ego), pt(c.predicted),
          el('td', { class: c.distance !== null && c.distance < thr ? 'num bad' : 'num' }, fmt.num(c.distance, 3))];
        if (dr) {
          cells.push(el('td', { class: typeof c.risk === 'number' && c.risk > 0 ? 'num bad' : 'num' }, c.risk === undefined ? '–' : fmt.bound(c.risk)));
          const widened = typeof c.epsilonEffective === 'number' && typeof s.epsilon === 'number' && c.epsilonEffective > s.epsilon * 1.01 + 1e-9;
          if (widened && (!widest || c.epsilonEffective / s.epsilon > widest.ratio))
            widest = { ratio: c.epsilonEffective / s.epsilon, used: c.epsilonEffective, asked: s.epsilon, obstacle: o.id, i: s.i };
          cells.push(el('td', { class: widened ? 'num widened' : 'num', title: widened ? 'widened by the planner (see the note below)' : null },
            c.epsilonEffective === undefined ? '–' : fmt.sig(c.epsilonEffective)));
          if (view.epsilon) cells.push(el('td', { class: 'num' }, fmt.sig(s.epsilon)));
        }
        if (sat || dist)
          cells.push(el('td', { class: 'num dial' }, el('span', { class: 'saturation' }, dialValue(c.saturationRadius, '∞', 2)),
            el('span', { class: 'distance-to-distributions' }, dialValue(c.distanceToDistributions, '–', 2))));
        return { attrs: { 'data-i': String(s.i), class: s.i === scrub ? 'scrubbed' : null }, cells };
      });
      return el('div', { class: 'table-scroll' }, el('h4', { title: o.id, class: 'obstacle-title' }, `${labels[k]} (${o.predictorLabel})`),
        table(headers, body, { class: `grid compact steps-table`, 'data-obstacle': o.id }));
    });
    const note = widest
      ? el('p', { class: 'note epsilon-note' },
        `ε used > ε asked (up to ${fmt.sig(widest.ratio, 2)}×: ${fmt.sig(widest.used)} for ${widest.asked} at ${widest.obstacle} step ${widest.i}): ` +
        'the planner widened the MMD radius to ε asked + the distance from the prediction\'s kernel embedding to the nearest ' +
        'probability distribution, so that the ball holds a distribution and the bound is finite (docs/design.md, 4b; ' +
        'dr_radius_reaches_distributions: false in the planner configuration keeps the radius asked for).')
      : null;
    return el('div', { id, class: `steps ${cls || ''}`.trim(), ...rest }, tables, note);
  }
  // A saturation radius or distance to distributions; null (not finite in the response) is a
  // radius that never saturates, and unknown for a distance.
  // Radii in epsilon's units: a solver's 1e-16 is a radius of 0 (a long exponent would push the
  // table out of its panel); the table has room for two digits, the readout for three.
  const dialValue = (v, nullText = '–', digits = 3) =>
    (v === undefined ? '–' : v === null ? nullText : Math.abs(v) < 5e-4 ? '0' : fmt.sig(v, digits));

  // The solve ladder of one response: every attempt (kind, status, iterations, ms, and the
  // fallback cause when there is one), the one whose plan was returned marked.
  function attemptsTable(view, attrs = {}) {
    const a = view.attempts || [];
    if (!a.length) return messageEl('info', 'This response lists no attempts (response.attempts).');
    // A fallback cause is a row of its own under its attempt: a column would not fit the panel.
    // Evaluation errors (trial points at which a safety row could not be evaluated) get a column
    // only when some attempt had any: most responses have none.
    const evals = a.some((x) => x.evaluationErrors > 0);
    const body = a.flatMap((x, n) => [{
      attrs: { class: x.status === 'ok' ? 'attempt-ok' : null, 'data-kind': x.kind },
      cells: [el('td', { class: 'num' }, n + 1), el('td', { class: 'attempt-kind' }, x.kind),
        el('td', { class: x.status === 'ok' ? 'ok' : 'attempt-status', title: x.status }, x.status),
        el('td', { class: 'num' }, x.iterations ?? '–'), el('td', { class: 'num' }, fmt.num(x.ms, 1)),
        ...(evals ? [el('td', { class: x.evaluationErrors > 0 ? 'num evaluation-errors bad' : 'num evaluation-errors' }, x.evaluationErrors)] : [])],
    }, ...(x.fallbackCause ? [{ attrs: { class: 'cause-row', 'data-attempt': String(n + 1) },
      cells: [el('td', {}), el('td', { class: 'cause', colspan: evals ? '5' : '4' }, `fallback cause: ${x.fallbackCause}`)] }] : [])]);
    return table([numHeader('#'), 'attempt', 'status', numHeader('iters'), numHeader('ms'),
      ...(evals ? [numHeader('eval. err.', 'evaluation_errors: trial points at which a safety row could not be evaluated (Ipopt shortened its step)')] : [])],
    body, { class: 'grid compact attempts-table', ...attrs });
  }

  // The downloads of the plan on screen: its JSON (request and response) and its per-step CSV.
  // current() gives {name, record, request, response} of what is shown, or null.
  function planDownloads(prefix, current) {
    const jsonBtn = el('button', { type: 'button', id: `${prefix}-download-json`, title: 'the request and the response' }, 'plan JSON');
    const csvBtn = el('button', { type: 'button', id: `${prefix}-download-csv`, title: 'the per-step table' }, 'per-step CSV');
    jsonBtn.addEventListener('click', () => {
      const c = current();
      if (c) download(`${c.name}.json`, JSON.stringify(c.record, null, 2) + '\n', 'application/json');
    });
    csvBtn.addEventListener('click', () => {
      const c = current();
      if (c && c.response) download(`${c.name}-steps.csv`, D().stepCsv(D().planView(c.request, c.response)), 'text/csv');
    });
    return el('span', { class: 'downloads' }, 'download: ', jsonBtn, csvBtn);
  }

  // A range input over the plan's steps 0..N: the horizon scrubber.
  function horizonScrubber(id, onChange) {
    const input = el('input', { type: 'range', id, min: 0, max: 0, value: 0, step: 1, 'aria-label': 'horizon step i' });
    const label = el('span', { class: 'scrub-label', id: `${id}-label` }, 'step i = 0');
    const box = el('label', { class: 'scrubber' }, 'horizon step ', input, label);
    input.addEventListener('input', () => onChange(Number(input.value)));
    return { box, input, label, set(n, max) { input.max = String(max); input.value = String(n); label.textContent = `i = ${n} of ${max}`; } };
  }

  // The support of step i's DR row, when the response has it: how many samples and cells.
  function supportText(o, i) {
    const sup = Array.isArray(o.support) ? o.support[i - 1] : null;
    if (!sup || typeof sup !== 'object') return '';
    const n = Array.isArray(sup.samples) ? sup.samples.length : 0;
    const c = Array.isArray(sup.cells) ? sup.cells.length : 0;
    return `, support ${n} samples${c ? ` + ${c} cells` : ''}`;
  }

  // What step i of a plan says: the ego's x(i), and per obstacle its prediction, distance,
  // bound, epsilon asked and used (and the reachable support's margin when there is one).
  function scrubFacts(view, i) {
    const rows = D().stepRows(view);
    const p = view.plan[i];
    const lines = [el('div', {}, el('strong', {}, `step ${i}`), `: ego x(${i}) = `, p ? `(${fmt.num(p[0])}, ${fmt.num(p[1])}) m` : '–')];
    const r = rows[i - 1];
    if (r)
      view.obstacles.forEach((o, k) => {
        const c = r.obs[k];
        const margin = view.drSupportMargin && Array.isArray(view.drSupportMargin[k]) ? view.drSupportMargin[k][i - 1] : undefined;
        lines.push(el('div', { class: 'scrub-obstacle', title: o.id, 'data-obstacle': o.id },
          `${D().shortLabels([o.id])[0]}: predicted ${c.predicted ? `(${fmt.num(c.predicted[0])}, ${fmt.num(c.predicted[1])})` : '–'}, distance ${fmt.num(c.distance, 3)} m`,
          c.risk !== undefined ? `, bound ${fmt.bound(c.risk)} m²` : '',
          r.epsilon !== undefined ? `, ε asked ${fmt.sig(r.epsilon)}` : '',
          c.epsilonEffective !== undefined ? `, ε used ${fmt.sig(c.epsilonEffective)}` : '',
          margin !== undefined ? `, support margin ${fmt.sig(margin)}` : '',
          c.saturationRadius !== undefined ? `, ε saturates at ${dialValue(c.saturationRadius, '∞')}` : '',
          c.distanceToDistributions !== undefined ? `, ε reaches a distribution at ${dialValue(c.distanceToDistributions)}` : '',
          supportText(o, i)));
      });
    else if (i === 0) lines.push(el('div', { class: 'muted' }, 'step 0 is the request\'s state; predictions start at step 1.'));
    return el('div', { class: 'scrub-facts' }, lines);
  }

  function statusPill(status) {
    return el('span', { class: `pill pill-${String(status || 'none').replace(/[^a-z_]/g, '')}` }, status || '–');
  }

  Dash.ui = { escapeHtml, el, message, messageEl, fmt, ApiError, api, servedByService, drawRoad, drawLine, loadPlotly, plot, purge, resizePlots, readFile, table, numHeader, stepsTable, statusPill, setServiceFacts, serviceFacts,
    attemptsTable, horizonScrubber, scrubFacts, planDownloads, download, svgText };
})(typeof self !== 'undefined' ? self : this);
