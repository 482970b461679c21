// A small SVG plotter for the views that must draw at once (live plans, playback): the road
// with equal x and y scales, and line charts. Plain strings in, an SVG string out; no DOM, so
// the unit tests run it under node. Plotly (loaded on demand) draws the study's box plots and
// the models' chart, where a few seconds of library start-up do not matter.
//
// Every series is a <g class="series" data-role=ROLE data-points=COUNT data-label=LABEL>, so
// that the browser tests (and anyone inspecting the page) can tell what is drawn:
// dashboard/js/figures.js names the roles.
(function (root, factory) {
  const api = factory();
  if (typeof module === 'object' && module.exports) module.exports = api;
  else (root.Dash = root.Dash || {}).svg = api;
})(typeof self !== 'undefined' ? self : this, function () {
  'use strict';

  const esc = (s) => String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
  const f2 = (x) => (Math.round(x * 100) / 100).toString();
  const isNum = (v) => typeof v === 'number' && Number.isFinite(v);

  // "Nice" tick values covering [lo, hi], about n of them.
  function ticks(lo, hi, n = 6) {
    if (!(hi > lo)) return [lo];
    const raw = (hi - lo) / n;
    const mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw) || 10 * mag;
    const out = [];
    for (let k = Math.ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9; ++k) out.push(Number((k * step).toPrecision(12)));
    return out;
  }
  function logTicks(lo, hi) {
    const out = [];
    for (let e = Math.floor(Math.log10(lo)); e <= Math.ceil(Math.log10(hi)); ++e)
      for (const m of hi / lo < 100 ? [1, 2, 5] : [1]) {
        const v = m * Math.pow(10, e);
        if (v >= lo * 0.999 && v <= hi * 1.001) out.push(v);
      }
    return out;
  }
  const tickText = (v) =>
    Math.abs(v) >= 1e6 || (Math.abs(v) < 0.01 && v !== 0) ? Number(v.toPrecision(2)).toExponential() : String(Number(v.toPrecision(6)));

  const DASH = { solid: '', dash: '6 4', dot: '2 3' };

  function markerSvg(kind, x, y, size, color, tip) {
    const t = tip ? `<title>${esc(tip)}</title>` : '';
    const s = size;
    switch (kind) {
      case 'square':
        return `<rect x="${f2(x - s / 2)}" y="${f2(y - s / 2)}" width="${f2(s)}" height="${f2(s)}" fill="${color}" stroke="#fff" stroke-width="1">${t}</rect>`;
      case 'triangle':
        return `<path d="M${f2(x + s * 0.6)},${f2(y)} L${f2(x - s * 0.45)},${f2(y - s * 0.5)} L${f2(x - s * 0.45)},${f2(y + s * 0.5)} Z" fill="${color}" stroke="#fff" stroke-width="1">${t}</path>`;
      case 'triangle-down':
        return `<path d="M${f2(x)},${f2(y + s * 0.6)} L${f2(x - s * 0.5)},${f2(y - s * 0.4)} L${f2(x + s * 0.5)},${f2(y - s * 0.4)} Z" fill="${color}">${t}</path>`;
      case 'circle-open':
        return `<circle cx="${f2(x)}" cy="${f2(y)}" r="${f2(s / 2)}" fill="#fff" stroke="${color}" stroke-width="1.5">${t}</circle>`;
      default:
        return `<circle cx="${f2(x)}" cy="${f2(y)}" r="${f2(s / 2)}" fill="${color}">${t}</circle>`;
    }
  }

  // One series: a polyline through its points (null points break it) and markers.
  function seriesSvg(s, X, Y) {
    const pts = s.points || [];
    // data-drawn: the points actually drawn (finite x and y); data-points counts gaps too.
    const drawn = pts.filter((p) => p && isNum(p[0]) && isNum(p[1])).length;
    const attrs = `class="series" data-role="${esc(s.role || '')}" data-points="${pts.length}" data-drawn="${drawn}" data-label="${esc(s.label || '')}"` +
      (s.status ? ` data-status="${esc(s.status)}"` : '') + (s.rung ? ` data-rung="${esc(s.rung)}"` : '') + ` data-color="${esc(s.color || '')}"` +
      (s.obstacle ? ` data-obstacle="${esc(s.obstacle)}"` : '') + (s.opacity !== undefined ? ` opacity="${s.opacity}"` : '');
    let out = `<g ${attrs}>`;
    if (s.line) {
      let run = [];
      const flush = () => {
        // halo: a white band under the line, so that it stays visible on a dark road-edge line.
        if (run.length > 1 && s.halo)
          out += `<polyline class="halo" points="${run.join(' ')}" fill="none" stroke="#fff" stroke-width="${(s.width || 2) + 3}" stroke-linejoin="round"/>`;
        if (run.length > 1)
          out += `<polyline points="${run.join(' ')}" fill="none" stroke="${s.color}" stroke-width="${s.width || 2}"` +
            (DASH[s.line] ? ` stroke-dasharray="${DASH[s.line]}"` : '') + ' stroke-linejoin="round"/>';
        run = [];
      };
      for (const p of pts) {
        if (p && isNum(p[0]) && isNum(p[1])) run.push(`${f2(X(p[0]))},${f2(Y(p[1]))}`);
        else flush();
      }
      flush();
    }
    if (s.marker)
      pts.forEach((p, k) => {
        if (p && isNum(p[0]) && isNum(p[1]))
          out += markerSvg(s.marker, X(p[0]), Y(p[1]), s.sizes && isNum(s.sizes[k]) ? s.sizes[k] : s.markerSize || 6, s.color, s.tips ? s.tips[k] : null);
      });
    return out + '</g>';
  }

  function axesSvg(L, T, W, H, xt, yt, X, Y, xLabel, yLabel, grid) {
    let out = '';
    for (const v of xt) {
      const x = X(v);
      if (grid) out += `<line class="grid-line" x1="${f2(x)}" y1="${T}" x2="${f2(x)}" y2="${T + H}" stroke="#f1f3f5"/>`;
      out += `<text x="${f2(x)}" y="${T + H + 14}" text-anchor="middle" class="tick">${tickText(v)}</text>`;
    }
    // Y tick labels at least 12 px apart (the symlog axis's 1e-4, 0 and -1e-4 overlapped): a
    // label too close to one already kept is left out (0 is kept first).
    const kept = [];
    const order = [...yt].sort((a, b) => (a === 0 ? -1 : b === 0 ? 1 : 0));
    for (const v of order) if (kept.every((u) => Math.abs(Y(u) - Y(v)) >= 12)) kept.push(v);
    yt = yt.filter((v) => kept.includes(v));
    for (const v of yt) {
      const y = Y(v);
      if (grid) out += `<line class="grid-line" x1="${L}" y1="${f2(y)}" x2="${L + W}" y2="${f2(y)}" stroke="#f1f3f5"/>`;
      out += `<text x="${L - 5}" y="${f2(y + 4)}" text-anchor="end" class="tick">${tickText(v)}</text>`;
    }
    out += `<rect class="frame" x="${L}" y="${T}" width="${W}" height="${H}" fill="none" stroke="#adb5bd"/>`;
    out += `<text x="${L + W / 2}" y="${T + H + 30}" text-anchor="middle" class="axis-label">${esc(xLabel)}</text>`;
    out += `<text transform="translate(12 ${T + H / 2}) rotate(-90)" text-anchor="middle" class="axis-label">${esc(yLabel)}</text>`;
    return out;
  }

  let clipId = 0;

  // The road: spec = {xRange, yRange, road: {yMin, yMax, divider, laneCentres}, series, circles:
  // [{c: [x, y], r, color, dash}]}. By default equal scales on both axes (circles are round);
  // height from the width, within [minHeight, maxHeight] by widening the other range.
  // opts.view = {zoom, dx, dy} zooms about the ranges' centre (zoom > 1 shows less) and pans by
  // (dx, dy) metres; opts.equal === false scales y independently to opts.height pixels, so that
  // a long episode's road is not a sliver (safety circles then become ellipses).
  function road(spec, width, opts = {}) {
    const L = 46, R = 10, T = 8, B = 40;
    const W = Math.max(200, width - L - R);
    let [x0, x1] = spec.xRange;
    let [y0, y1] = spec.yRange || [spec.road.yMin - 0.6, spec.road.yMax + 0.6];
    const v = opts.view || {};
    const zoom = isNum(v.zoom) && v.zoom > 0 ? v.zoom : 1;
    const equal = opts.equal !== false;
    const zoomed = (lo, hi, d, z) => {
      const c = (lo + hi) / 2 + (isNum(d) ? d : 0);
      const half = (hi - lo) / 2 / z;
      return [c - half, c + half];
    };
    // With unequal scales the zoom is along the road only: the road keeps its height.
    [x0, x1] = zoomed(x0, x1, v.dx, zoom);
    [y0, y1] = zoomed(y0, y1, v.dy, equal ? zoom : 1);
    const minH = opts.minHeight || 150;
    const maxH = opts.maxHeight || 380;
    let s = W / (x1 - x0);
    let sy = s;
    let H;
    if (equal) {
      if (s * (y1 - y0) < minH) {
        const half = minH / s / 2;
        const c = (y0 + y1) / 2;
        [y0, y1] = [c - half, c + half];
      } else if (s * (y1 - y0) > maxH) {
        s = maxH / (y1 - y0);
        const half = W / s / 2;
        const c = (x0 + x1) / 2;
        [x0, x1] = [c - half, c + half];
      }
      sy = s;
      H = Math.round(s * (y1 - y0));
    } else {
      H = Math.round(Math.min(maxH, Math.max(minH, opts.height || 240)));
      sy = H / (y1 - y0);
    }
    const X = (x) => L + (x - x0) * s;
    const Y = (y) => T + (y1 - y) * sy;
    const id = `clip${++clipId}`;
    const rd = spec.road;
    let out = `<svg xmlns="http://www.w3.org/2000/svg" class="chart road" width="100%" ` +
      `viewBox="0 0 ${L + W + R} ${T + H + B}" data-x-range="${f2(x0)},${f2(x1)}" data-y-range="${f2(y0)},${f2(y1)}" ` +
      `data-scale="${f2(s)}" data-y-scale="${f2(sy)}" data-equal="${equal}" data-left="${L}" data-plot-width="${W}">` +
      `<defs><clipPath id="${id}"><rect x="${L}" y="${T}" width="${W}" height="${H}"/></clipPath></defs>`;
    out += `<g clip-path="url(#${id})"><rect class="road-bg" x="${L}" y="${T}" width="${W}" height="${H}" fill="#f6f8f4"/>` +
      `<rect class="road-surface" x="${L}" y="${f2(Y(rd.yMax))}" width="${W}" height="${f2((rd.yMax - rd.yMin) * sy)}" fill="#e9ecef"/>`;
    const hline = (cls, y, color, w, dash) =>
      `<line class="${cls}" x1="${L}" x2="${L + W}" y1="${f2(Y(y))}" y2="${f2(Y(y))}" stroke="${color}" stroke-width="${w}"${dash ? ` stroke-dasharray="${dash}"` : ''}/>`;
    out += hline('road-edge', rd.yMin, '#495057', 2) + hline('road-edge', rd.yMax, '#495057', 2) +
      hline('lane-divider', rd.divider, '#868e96', 1.5, '8 6');
    for (const c of rd.laneCentres) out += hline('lane-centre', c, '#ced4da', 1, '2 4');
    for (const c of spec.circles || [])
      out += `<ellipse class="safety${c.cls ? ' ' + c.cls : ''}" cx="${f2(X(c.c[0]))}" cy="${f2(Y(c.c[1]))}" rx="${f2(c.r * s)}" ry="${f2(c.r * sy)}" fill="none" stroke="${c.color}" ` +
        `stroke-width="${c.width || 1}" opacity="${c.opacity ?? 0.8}"${DASH[c.dash] ? ` stroke-dasharray="${DASH[c.dash]}"` : ''}/>`;
    // Reachable boxes (the horizon scrubber's step, when the response carries them).
    for (const b of spec.boxes || [])
      out += `<rect class="reach-box" x="${f2(X(Math.min(b.lo[0], b.hi[0])))}" y="${f2(Y(Math.max(b.lo[1], b.hi[1])))}" ` +
        `width="${f2(Math.abs(b.hi[0] - b.lo[0]) * s)}" height="${f2(Math.abs(b.hi[1] - b.lo[1]) * sy)}" fill="${b.color}" fill-opacity="0.08" ` +
        `stroke="${b.color}" stroke-dasharray="4 3"><title>${esc(b.label || '')}</title></rect>`;
    for (const sr of spec.series || []) out += seriesSvg(sr, X, Y);
    out += '</g>';
    out += axesSvg(L, T, W, H, ticks(x0, x1, Math.max(4, Math.round(W / 90))), ticks(y0, y1, Math.max(2, Math.round(H / 45))), X, Y, 'x [m]', 'y [m]', false);
    return out + '</svg>';
  }

  // A line chart: spec = {series, xLabel, yLabel, yLog, yZero (include 0), hLines: [{y, label,
  // color}], vLine: x, xRange, xIntegers}.
  function lineChart(spec, width, height) {
    const L = 58, R = 12, T = 10, B = 40;
    const W = Math.max(160, width - L - R);
    const H = Math.max(80, height - T - B);
    const xs = [];
    const ys = [];
    for (const s of spec.series)
      for (const p of s.points || [])
        if (p && isNum(p[0]) && isNum(p[1]) && (!spec.yLog || p[1] > 0)) {
          xs.push(p[0]);
          ys.push(p[1]);
        }
    for (const h of spec.hLines || []) ys.push(h.y);
    let [x0, x1] = spec.xRange || (xs.length ? [Math.min(...xs), Math.max(...xs)] : [0, 1]);
    if (x1 === x0) [x0, x1] = [x0 - 0.5, x1 + 0.5];
    const xPad = spec.xRange ? 0 : (x1 - x0) * 0.02; // markers on the edge stay whole
    [x0, x1] = [x0 - xPad, x1 + xPad];
    let y0 = ys.length ? Math.min(...ys) : 0;
    let y1 = ys.length ? Math.max(...ys) : 1;
    if (spec.yZero && !spec.yLog) {
      y0 = Math.min(0, y0);
      y1 = Math.max(0, y1);
    }
    if (spec.yLog) {
      if (!(y0 > 0)) y0 = 0.1;
      if (!(y1 > y0)) y1 = y0 * 10;
      [y0, y1] = [y0 / 1.3, y1 * 1.3];
    } else {
      const pad = (y1 - y0 || Math.abs(y1) || 1) * 0.08;
      [y0, y1] = [spec.yZero && y0 === 0 ? 0 : y0 - pad, y1 + pad];
    }
    const X = (x) => L + ((x - x0) / (x1 - x0)) * W;
    let Y = spec.yLog
      ? (y) => T + H - ((Math.log10(Math.max(y, y0)) - Math.log10(y0)) / (Math.log10(y1) - Math.log10(y0))) * H
      : (y) => T + H - ((y - y0) / (y1 - y0)) * H;
    let yTicks = null;
    if (isNum(spec.ySymlog) && spec.ySymlog > 0) {
      // Symmetric log: linear within +-c of 0, logarithmic beyond, so that -0.0018 and -80 are
      // both told apart from 0 on one axis.
      const c = spec.ySymlog;
      const S = (y) => Math.sign(y) * Math.log10(1 + Math.abs(y) / c);
      let lo = ys.length ? Math.min(0, ...ys.map(S)) : -1;
      let hi = ys.length ? Math.max(0, ...ys.map(S)) : 1;
      if (!(hi > lo)) [lo, hi] = [lo - 1, hi + 1];
      const pad = (hi - lo) * 0.08;
      [lo, hi] = [lo - pad, hi + pad];
      Y = (y) => T + H - ((S(y) - lo) / (hi - lo)) * H;
      yTicks = [0];
      const decades = [];
      for (let e = Math.floor(Math.log10(c)); e <= 6; ++e) decades.push(Math.pow(10, e));
      const inside = (v) => S(v) >= lo && S(v) <= hi;
      // Ticks on a side only where there is data: else the padding's ticks crowd the 0.
      const pos = ys.some((y) => y > 0) ? decades.filter(inside) : [];
      const neg = ys.some((y) => y < 0) ? decades.map((d) => -d).filter(inside) : [];
      // At most about 5 ticks a side: every other decade (or third) when there are more.
      const thin = (xs) => { const step = Math.ceil(xs.length / 5); return xs.filter((_, k) => (xs.length - 1 - k) % step === 0); };
      yTicks = [...thin(neg).reverse(), 0, ...thin(pos)].sort((a, b) => a - b);
      [y0, y1] = [lo, hi];
    }
    const id = `clip${++clipId}`;
    let out = `<svg xmlns="http://www.w3.org/2000/svg" class="chart line" width="100%" ` +
      `viewBox="0 0 ${L + W + R} ${T + H + B}" data-x0="${x0}" data-x1="${x1}" data-left="${L}" data-plot-width="${W}"` +
      ` data-y-scale="${isNum(spec.ySymlog) ? 'symlog' : spec.yLog ? 'log' : 'linear'}">` +
      `<defs><clipPath id="${id}"><rect x="${L - 6}" y="${T - 6}" width="${W + 12}" height="${H + 12}"/></clipPath></defs>`;
    let xt = ticks(x0, x1, Math.max(3, Math.round(W / 80)));
    if (spec.xIntegers) {
      xt = xt.filter((v) => Number.isInteger(v));
      // Steps of 2.5 leave one integer tick on a narrow chart: whole steps then.
      if (xt.length < 3 && x1 - x0 >= 2) {
        const step = Math.max(1, Math.ceil((x1 - x0) / Math.max(3, Math.round(W / 80))));
        xt = [];
        for (let v = Math.ceil(x0); v <= x1; v += step) xt.push(v);
      }
    }
    out += axesSvg(L, T, W, H, xt, yTicks || (spec.yLog ? logTicks(y0, y1) : ticks(y0, y1, Math.max(2, Math.round(H / 40)))), X, Y, spec.xLabel || '', spec.yLabel || '', true);
    out += `<g clip-path="url(#${id})">`;
    for (const h of spec.hLines || [])
      out += `<line class="hline" x1="${L}" x2="${L + W}" y1="${f2(Y(h.y))}" y2="${f2(Y(h.y))}" stroke="${h.color || '#c92a2a'}" stroke-dasharray="5 4"/>` +
        (h.label ? `<text x="${L + W - 4}" y="${f2(Y(h.y) - 4)}" text-anchor="end" class="note" fill="${h.color || '#c92a2a'}">${esc(h.label)}</text>` : '');
    if (isNum(spec.vLine)) out += `<line class="vline" x1="${f2(X(spec.vLine))}" x2="${f2(X(spec.vLine))}" y1="${T}" y2="${T + H}" stroke="#212529"/>`;
    for (const s of spec.series) {
      const pts = (s.points || []).map((p) => (p && (!spec.yLog || p[1] > 0) ? p : null));
      out += seriesSvg({ ...s, points: pts }, X, Y);
    }
    return out + '</g></svg>';
  }

  // The legend of a spec's series, as HTML, then the extras: marks that are not series (the
  // road's safety circles and lane lines), [{kind: 'circle' | 'line', dash, color, label}].
  // A legend label with a long obstacle id cut short (Dash.data.shortLabels); the whole label is
  // the item's tooltip.
  const D = typeof module === 'object' && module.exports ? require('./data.js') : self.Dash.data;
  const legendText = (s) => (s.obstacle && s.obstacle.length > 14 ? s.label.split(s.obstacle).join(D.shortLabels([s.obstacle])[0]) : s.label);
  function legend(series, extras = []) {
    const items = series.filter((s) => s.label && !s.noLegend).map((s) => {
      const sw = s.line
        ? `<svg width="26" height="10"><line x1="1" y1="5" x2="25" y2="5" stroke="${s.color}" stroke-width="2"${DASH[s.line] ? ` stroke-dasharray="${DASH[s.line]}"` : ''}/>${s.marker ? markerSvg(s.marker, 13, 5, 6, s.color) : ''}</svg>`
        : `<svg width="14" height="12">${markerSvg(s.marker || 'circle', 7, 6, 9, s.color)}</svg>`;
      return `<span class="legend-item" title="${esc(s.label)}">${sw}${esc(legendText(s))}</span>`;
    });
    const key = extras.map((x) => {
      const dash = DASH[x.dash] ? ` stroke-dasharray="${DASH[x.dash]}"` : '';
      const sw = x.kind === 'circle'
        ? `<svg width="16" height="16"><circle cx="8" cy="8" r="6.5" fill="none" stroke="${x.color}" stroke-width="1.2"${dash}/></svg>`
        : `<svg width="26" height="10"><line x1="1" y1="5" x2="25" y2="5" stroke="${x.color}" stroke-width="1.5"${dash}/></svg>`;
      return `<span class="legend-item legend-key" data-kind="${esc(x.kind)}">${sw}${esc(x.label)}</span>`;
    });
    return '<div class="legend">' + items.join('') + '</div>' + (key.length ? '<div class="legend legend-keys">' + key.join('') + '</div>' : '');
  }

  return { ticks, road, lineChart, legend };
});
