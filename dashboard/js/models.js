// Models: the store's models and versions (GET /v1/models, /v1/models/{name}/versions), each
// version's per-step held-out error and epsilon (the model file's metadata.steps), and
// activation of a version (POST /v1/models/{name}/activate; on 401 it asks for the token, kept
// for this browser tab only). window.Dash.views.models
(function (root) {
  'use strict';
  const Dash = root.Dash;
  const { el, message, fmt, api, plot, table } = Dash.ui;
  const D = Dash.data;
  const F = Dash.figures;
  const TOKEN_KEY = 'drcmpc-dashboard-token';

  function create(section) {
    const state = { models: null, model: null, versions: null, detailVersion: null, pending: null, loaded: false };

    const refreshBtn = el('button', { id: 'models-refresh', type: 'button' }, 'Refresh');
    const listMsg = el('div', { id: 'models-msg' });
    const modelsList = el('div', { id: 'models-list' });
    const versionsBox = el('div', { id: 'models-versions' });
    const actMsg = el('div', { id: 'models-activate-msg' });
    const tokenInput = el('input', { id: 'models-token', type: 'password', autocomplete: 'off', placeholder: 'bearer token', 'aria-label': 'token' });
    const tokenBtn = el('button', { id: 'models-token-submit', type: 'button' }, 'Send with this token');
    const tokenForm = el('div', { id: 'models-token-form', class: 'token-form', hidden: true },
      el('span', { id: 'models-token-prompt' }, 'This service needs a token to activate a version: '), tokenInput, tokenBtn);
    const detailTitle = el('h3', { id: 'models-detail-title' }, 'Version details');
    const detail = el('div', { id: 'models-detail' });
    const errPlot = el('div', { id: 'models-error-plot', class: 'plot plot-small' });

    section.append(
      el('div', { class: 'toolbar' }, refreshBtn),
      listMsg,
      el('div', { class: 'models-grid' },
        el('div', { class: 'panel' }, el('h3', {}, 'Models'), modelsList),
        el('div', { class: 'panel' }, el('h3', { id: 'models-versions-title' }, 'Versions'), actMsg, tokenForm, versionsBox)),
      el('div', { class: 'panel' }, detailTitle, errPlot, detail),
    );

    async function loadModels() {
      message(listMsg, 'info', 'Loading models…');
      try {
        state.models = await api.get('/v1/models');
        listMsg.replaceChildren();
        const models = state.models.models || [];
        if (!models.length) {
          message(modelsList, 'info', 'The store has no models.', 'drcmpc train --config config/train/default.json --store STORE --name default publishes one.');
          versionsBox.replaceChildren();
          return;
        }
        const body = models.map((m) => ({
          attrs: { 'data-model': m.name, class: m.name === state.model ? 'selected clickable' : 'clickable' },
          cells: [m.name, m.active_version, m.versions, m.default ? 'default' : ''],
        }));
        modelsList.replaceChildren(table(['name', 'active version', 'versions', ''], body, { id: 'models-table' }));
        const keep = models.find((m) => m.name === state.model);
        await selectModel(keep ? keep.name : (models.find((m) => m.default) || models[0]).name);
      } catch (e) {
        message(listMsg, 'error', 'Cannot list the models.', e.message);
      }
    }

    async function selectModel(name) {
      state.model = name;
      for (const tr of modelsList.querySelectorAll('tr[data-model]')) tr.classList.toggle('selected', tr.dataset.model === name);
      section.querySelector('#models-versions-title').textContent = `Versions of ${name}`;
      try {
        state.versions = await api.get(`/v1/models/${encodeURIComponent(name)}/versions`);
      } catch (e) {
        message(versionsBox, 'error', `Cannot list the versions of ${name}.`, e.message);
        return;
      }
      renderVersions();
      const active = state.versions.active_version;
      await showDetail(state.detailVersion && state.versions.versions.some((v) => v.version === state.detailVersion) ? state.detailVersion : active);
    }

    function renderVersions() {
      const vs = (state.versions.versions || []).slice().sort((a, b) => b.version - a.version);
      if (!vs.length) return message(versionsBox, 'info', 'No versions.');
      const body = vs.map((v) => ({
        attrs: { 'data-version': v.version, class: v.version === state.detailVersion ? 'selected clickable' : 'clickable' },
        cells: [`v${v.version}`, v.active ? el('span', { class: 'pill pill-solved' }, 'active') : '', fmt.bytes(v.size_bytes),
          el('td', {}, el('button', { type: 'button', class: 'activate', 'data-version': v.version, disabled: v.active }, v.active ? 'active' : 'Activate'))],
      }));
      versionsBox.replaceChildren(table(['version', '', 'size', ''], body, { id: 'versions-table' }),
        el('p', { class: 'muted' }, 'Click a version for its per-step held-out error and epsilon.'));
    }

    async function showDetail(version) {
      state.detailVersion = version;
      for (const tr of versionsBox.querySelectorAll('tr[data-version]')) tr.classList.toggle('selected', Number(tr.dataset.version) === version);
      detailTitle.textContent = `${state.model} v${version}: per-step held-out error and epsilon`;
      message(detail, 'info', 'Loading the model file…');
      let model;
      try {
        model = await api.get(`/v1/models/${encodeURIComponent(state.model)}?version=${version}`, { timeoutMs: 30000 });
      } catch (e) {
        Dash.ui.purge(errPlot);
        errPlot.replaceChildren();
        errPlot.hidden = true;
        return message(detail, 'error', `Cannot read ${state.model} v${version}.`, e.message);
      }
      let info;
      try {
        info = D.modelSteps(model);
      } catch (e) {
        return message(detail, 'error', `${state.model} v${version}: ${e.message}`);
      }
      const parts = [el('p', {}, `horizon ${model.horizon ?? '–'}, dt ${model.dt ?? '–'} s, frame ${model.frame || '–'}, output ${model.output || '–'}, context ${model.context || '–'}, λ ${model.lambda ?? '–'}` +
        (info.metadata && info.metadata.created_utc ? `, created ${info.metadata.created_utc}` : '') +
        (info.metadata && info.metadata.seed !== undefined ? `, seed ${info.metadata.seed}` : ''))];
      if (!info.hasReport) {
        parts.push(Dash.ui.messageEl('warn', 'This version\'s metadata has no training report (metadata.steps): no held-out errors.',
          `Models made by drcmpc fixture-model carry none; drcmpc train writes them. Metadata: ${JSON.stringify(info.metadata || {}).slice(0, 200)}`));
        Dash.ui.purge(errPlot);
        errPlot.replaceChildren();
        errPlot.hidden = true;
      } else {
        errPlot.hidden = false;
        plot(errPlot, F.modelErrorFigure(info.steps, typeof model.dt === 'number' ? model.dt : 0.1));
      }
      const s = info.steps;
      parts.push(table(['step i', 'N_s', 'input ℓ', 'output ℓ', 'pairs (test)', 'MSE CKME [m²]', 'MSE random median [m²]', 'MSE const. velocity [m²]', 'ε (model)', 'ε (calibrated)'],
        s.map((x) => [x.i, x.ns ?? '–', fmt.sig(x.inputLengthScale), fmt.sig(x.outputLengthScale),
          x.pairs !== null ? `${x.pairs} (${x.testPairs ?? '–'})` : '–', fmt.sig(x.mseSelected), fmt.sig(x.mseRandomMedian), fmt.sig(x.mseConstantVelocity),
          fmt.sig(x.epsilon), fmt.sig(x.epsilonCalibrated)]), { id: 'model-steps-table' }));
      detail.replaceChildren(...parts);
    }

    async function activate(version, token) {
      const name = state.model;
      const headers = token ? { Authorization: `Bearer ${token}` } : {};
      message(actMsg, 'info', `Activating ${name} v${version}…`);
      try {
        const r = await api.post(`/v1/models/${encodeURIComponent(name)}/activate`, { version }, headers);
        tokenForm.hidden = true;
        state.pending = null;
        message(actMsg, 'info', `${r.name}: version ${r.version} is active (was ${r.previous_version}).`);
        await loadModels();
      } catch (e) {
        if (e.status === 401) {
          state.pending = version;
          tokenForm.hidden = false;
          section.querySelector('#models-token-prompt').textContent = token
            ? 'The service refused this token; enter the right one: '
            : 'This service needs a token to activate a version (http.token in its configuration): ';
          if (token) sessionStorage.removeItem(TOKEN_KEY);
          message(actMsg, 'warn', `Activating ${name} v${version} needs the service's token.`);
          tokenInput.focus();
        } else message(actMsg, 'error', `Cannot activate ${name} v${version}.`, e.message);
      }
    }

    modelsList.addEventListener('click', (ev) => {
      const tr = ev.target.closest('tr[data-model]');
      if (tr) selectModel(tr.dataset.model);
    });
    versionsBox.addEventListener('click', (ev) => {
      const b = ev.target.closest('button.activate');
      if (b) return activate(Number(b.dataset.version), sessionStorage.getItem(TOKEN_KEY));
      const tr = ev.target.closest('tr[data-version]');
      if (tr) showDetail(Number(tr.dataset.version));
    });
    const sendToken = () => {
      const t = tokenInput.value.trim();
      if (!t || state.pending === null) return;
      sessionStorage.setItem(TOKEN_KEY, t);
      activate(state.pending, t);
    };
    tokenBtn.addEventListener('click', sendToken);
    tokenInput.addEventListener('keydown', (ev) => ev.key === 'Enter' && sendToken());
    refreshBtn.addEventListener('click', loadModels);

    return {
      show() {
        if (!state.loaded) {
          state.loaded = true;
          loadModels();
        }
        Dash.ui.resizePlots(section);
      },
      hide() {},
      state,
    };
  }

  (Dash.views = Dash.views || {}).models = { create };
})(typeof self !== 'undefined' ? self : this);
