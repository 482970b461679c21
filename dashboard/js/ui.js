// DOM helpers, the HTTP client of the service's API and plotting with a clear message when the
// plotting library is missing. window.Dash.ui
(function (root) {
  'use strict';
  const Dash = (root.Dash = root.Dash || {});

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
        '(open files in Playback and Study; for Live and Models open http://127.0.0.1:PORT/ of a running service).', 0, 'no_service');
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
      body = text ? JSON.parse(text) : null;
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
    div.innerHTML = render(chartWidth(div));
  }
  function drawRoad(div, spec, opts) {
    drawSvg(div, (w) => Dash.svg.road(spec, w, opts) + Dash.svg.legend(spec.series));
  }
  function drawLine(div, spec, height = 240) {
    drawSvg(div, (w) => Dash.svg.lineChart(spec, w, height) + Dash.svg.legend(spec.series));
  }
  let resizeTimer = null;
  root.addEventListener('resize', () => {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(() => redrawSvg(document, true), 150);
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

  // Plotly (the study's box plots, the models' chart), loaded on first use: a few seconds of
  // start-up on a busy machine that the live view must not wait for.
  const PLOTLY_SRC = 'vendor/plotly-cartesian.min.js';
  let plotlyPromise = null;
  function loadPlotly() {
    if (root.Plotly) return Promise.resolve(root.Plotly);
    if (!plotlyPromise)
      plotlyPromise = new Promise((resolve, reject) => {
        const s = document.createElement('script');
        s.src = PLOTLY_SRC;
        s.onload = () => (root.Plotly ? resolve(root.Plotly) : reject(new Error(`${PLOTLY_SRC} loaded but defines no Plotly`)));
        s.onerror = () => {
          plotlyPromise = null;
          reject(new Error(`dashboard/${PLOTLY_SRC} is missing: scripts/build.sh (scripts/dashboard-deps.sh) installs it.`));
        };
        document.head.append(s);
      });
    return plotlyPromise;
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
      if (ticket === div.__plotTicket) message(div, 'error', 'The plotting library did not load.', e.message);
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

  // An HTML table from rows of cells; cells may be strings, numbers or nodes.
  function table(headers, rows, attrs = {}) {
    return el('table', { class: 'grid', ...attrs },
      el('thead', {}, el('tr', {}, headers.map((h) => el('th', typeof h === 'object' ? h : {}, typeof h === 'object' ? h.text : h)))),
      el('tbody', {}, rows.map((r) => el('tr', r.attrs || {}, (r.cells || r).map((c) => (c instanceof Node && c.tagName === 'TD' ? c : el('td', {}, c)))))));
  }

  // The per-step table of a plan (Dash.data.stepRows): planned ego position, each obstacle's
  // prediction, their planned distance (red below sqrt(d_safe)) and, for DRCMPC, the certified
  // bound (red above 0) and the radius used.
  function stepsTable(view, attrs) {
    const D = Dash.data;
    const rows = D.stepRows(view);
    if (!rows.length) return messageEl('info', 'This response has no planned steps.');
    const dr = Array.isArray(view.risk) && view.risk.length > 0;
    const headers = ['i', 'ego plan (x, y)'];
    for (const o of view.obstacles) headers.push(`${o.id} predicted`, 'distance [m]', ...(dr ? ['DR bound', 'ε used'] : []));
    if (dr && view.epsilon) headers.push('ε asked');
    const pt = (p) => (p ? `(${fmt.num(p[0])}, ${fmt.num(p[1])})` : '–');
    const thr = Math.sqrt(view.dSafe);
    const body = rows.map((s) => {
      const cells = [s.i, pt(s.ego)];
      for (const o of s.obs) {
        cells.push(pt(o.predicted));
        cells.push(el('td', { class: o.distance !== null && o.distance < thr ? 'num bad' : 'num' }, fmt.num(o.distance, 3)));
        if (dr) {
          cells.push(el('td', { class: typeof o.risk === 'number' && o.risk > 0 ? 'num bad' : 'num' }, o.risk === undefined ? '–' : fmt.bound(o.risk)));
          cells.push(el('td', { class: 'num' }, o.epsilonEffective === undefined ? '–' : fmt.sig(o.epsilonEffective)));
        }
      }
      if (dr && view.epsilon) cells.push(el('td', { class: 'num' }, fmt.sig(s.epsilon)));
      return cells;
    });
    return table(headers, body, attrs);
  }

  function statusPill(status) {
    return el('span', { class: `pill pill-${String(status || 'none').replace(/[^a-z_]/g, '')}` }, status || '–');
  }

  Dash.ui = { escapeHtml, el, message, messageEl, fmt, ApiError, api, servedByService, drawRoad, drawLine, loadPlotly, plot, purge, resizePlots, readFile, table, stepsTable, statusPill };
})(typeof self !== 'undefined' ? self : this);
