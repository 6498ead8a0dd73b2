// graspd viewer: plans a grasp through the HTTP API and draws the answer. Plain JS, no build
// step; every request it makes is one a curl command can make (the "Copy curl" button).
//
// Frames: a polygon is in the caller's frame, mm (after "units"), x right and y up; an image is
// in the image frame, x right and y down (mm = px / pixels_per_mm). The pictures use the
// frame of the input, so a grasp on an image overlays the image itself.

const SVG_NS = 'http://www.w3.org/2000/svg';
const UNIT_MM = { mm: 1, cm: 10, m: 1000, in: 25.4 };
const IMAGE_TYPES = {
  png: 'image/png', jpg: 'image/jpeg', jpeg: 'image/jpeg', bmp: 'image/bmp', tif: 'image/tiff',
  tiff: 'image/tiff', pgm: 'image/x-portable-graymap', pbm: 'image/x-portable-graymap',
  ppm: 'image/x-portable-graymap', pnm: 'image/x-portable-graymap',
};
const $ = (id) => document.getElementById(id);

const state = {
  mode: 'polygon',     // 'polygon' | 'image'
  points: [],          // the drawn / pasted polygon, in the textarea's units
  image: null,         // File
  imageUrl: '',        // object URL of the image
  extra: {},           // fields of a pasted REQUEST the form does not show (generator, hand, ...)
  sent: null,          // what the last plan sent: {kind, body | file+query, polygon_mm, frame}
  result: null,        // the last RESULT (of a scene: the part shown)
  scene: null,         // the last scene answer {objects: [RESULT...]}, or null
  shown: null,         // {grasp, label}
  atAngle: new Map(),  // approach_deg -> grasp planned at that angle alone
};

// ------------------------------------------------------------------ small helpers

function svg(tag, attrs, parent) {
  const e = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, String(v));
  if (parent) parent.appendChild(e);
  return e;
}

function html(tag, attrs, text, parent) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, String(v));
  if (text !== undefined && text !== null) e.textContent = String(text);
  if (parent) parent.appendChild(e);
  return e;
}

function fmt(x, digits = 4) {
  return typeof x === 'number' && Number.isFinite(x) ? x.toFixed(digits) : String(x);
}

function deg(x) {
  return `${Number.isInteger(x) ? x : fmt(x, 2)}°`;
}

function round(x, digits = 2) {
  const f = 10 ** digits;
  return Math.round(x * f) / f;
}

function numberOf(id) {
  const text = $(id).value.trim();
  return text === '' ? undefined : Number(text);
}

function shellQuote(s) {
  return `'${String(s).replace(/'/g, `'\\''`)}'`;
}

function apiUrl(path) {
  return new URL(path, window.location.origin).toString();
}

function setStatus(text) {
  $('status').textContent = text;
}

// ------------------------------------------------------------------ errors

/// A problem (RFC 9457) on the page: status, title, detail, and whatever else it carries.
function showProblem(p) {
  const box = $('problem');
  box.replaceChildren();
  const head = html('div', {}, null, box);
  if (p.status) html('span', { class: 'status' }, p.status, head);
  html('span', { class: 'title' }, p.title || 'Error', head);
  if (p.detail) html('p', { class: 'detail' }, p.detail, box);
  if (p.pointer) html('p', { class: 'more' }, `at ${p.pointer}`, box);
  if (Array.isArray(p.errors) && p.errors.length > 1) {
    const ul = html('ul', { class: 'more' }, null, box);
    for (const e of p.errors) html('li', {}, `${e.pointer || ''} ${e.detail || ''}`.trim(), ul);
  }
  if (p.type) html('p', { class: 'more' }, p.type, box);
  if (p.request_id) html('p', { class: 'more' }, `request id ${p.request_id}`, box);
  box.hidden = false;
  $('empty').hidden = true;
}

function clearProblem() {
  $('problem').hidden = true;
  $('problem').replaceChildren();
}

function localProblem(title, detail) {
  return { title, detail, local: true };
}

window.addEventListener('error', (e) => showProblem(localProblem('The page failed', String(e.message))));
window.addEventListener('unhandledrejection', (e) =>
  showProblem(localProblem('The page failed', String(e.reason && e.reason.message ? e.reason.message : e.reason))));

// ------------------------------------------------------------------ token

function token() {
  return $('token').value.trim();
}

function askForToken(problem) {
  $('token-box').classList.add('needed');
  showProblem({
    ...problem,
    detail: `${problem.detail || ''} Enter the token in the "Bearer token" field at the top and press Plan again.`.trim(),
  });
  $('token').focus();
}

// ------------------------------------------------------------------ the API

/// POST path with body; resolves to {ok, status, data, text}. data is the parsed JSON (a RESULT
/// or a problem), or a problem made up from a non-JSON answer or a network failure.
async function post(path, body, contentType) {
  const headers = { 'Content-Type': contentType };
  if (token()) headers.Authorization = `Bearer ${token()}`;
  let response;
  try {
    response = await fetch(path, { method: 'POST', headers, body });
  } catch (err) {
    return { ok: false, status: 0, data: localProblem('graspd did not answer', `${err.message}: is it running at ${window.location.origin}?`) };
  }
  const text = await response.text();
  let data = null;
  try {
    data = JSON.parse(text);
  } catch {
    data = null;
  }
  if (!response.ok && (!data || typeof data !== 'object')) {
    data = { status: response.status, title: response.statusText || 'HTTP error', detail: text.slice(0, 500) || '(empty body)' };
  }
  if (!response.ok && data.status === undefined) data.status = response.status;
  return { ok: response.ok, status: response.status, data, text };
}

// ------------------------------------------------------------------ the request

function parsePolygonText(text) {
  const value = JSON.parse(text);
  if (Array.isArray(value)) return { polygon: value, request: null };
  if (value && typeof value === 'object') {
    if (value.object && Array.isArray(value.object.polygon)) return { polygon: value.object.polygon, request: value };
    if (Array.isArray(value.polygon)) return { polygon: value.polygon, request: null };
  }
  throw new Error('expected [[x, y], ...], {"polygon": [...]} or a REQUEST {"object": {"polygon": [...]}, ...}');
}

function searchFields() {
  const search = {};
  for (const [key, id] of [['from_deg', 'from-deg'], ['to_deg', 'to-deg'], ['step_deg', 'step-deg']]) {
    const v = numberOf(id);
    if (v !== undefined) search[key] = v;
  }
  return search;
}

function scaleField() {
  const kind = document.querySelector('input[name="scale-kind"]:checked').value;
  return { kind, value: numberOf('scale-value') };
}

/// What Plan sends, from the form. Throws a local problem for input it cannot even send.
function buildRequest(searchOverride, alternativesOverride) {
  const search = { ...searchFields(), ...(searchOverride || {}) };
  const alternatives = alternativesOverride ?? numberOf('alternatives');
  if (state.mode === 'image') {
    if (!state.image) throw localProblem('No image', 'Choose or drop an image file first.');
    const query = new URLSearchParams();
    const scale = scaleField();
    if (scale.value !== undefined) query.set(scale.kind, String(scale.value));
    for (const [k, v] of Object.entries(search)) query.set(k, String(v));
    if (alternatives !== undefined) query.set('alternatives', String(alternatives));
    if ($('all-objects').checked) {
      query.set('objects', 'all');
      // The default order (q) is not sent: the same request as before the selector existed.
      if ($('scene-order').value === 'clearing') query.set('order', 'clearing');
    }
    const ext = (state.image.name.split('.').pop() || '').toLowerCase();
    const contentType = IMAGE_TYPES[ext] || state.image.type || 'application/octet-stream';
    return { kind: 'image', file: state.image, query: query.toString(), contentType, frame: 'y-down' };
  }
  let parsed;
  try {
    parsed = parsePolygonText($('polygon-json').value);
  } catch (err) {
    throw localProblem('The polygon is not JSON', err.message);
  }
  const units = $('units').value;
  const body = { ...state.extra, object: { polygon: parsed.polygon } };
  if (units !== 'mm') body.units = units;
  const extraSearch = state.extra.search || {};
  if (Object.keys(search).length || Object.keys(extraSearch).length) body.search = { ...extraSearch, ...search };
  if (alternatives !== undefined) body.alternatives = alternatives;
  const factor = UNIT_MM[units] || 1;
  const polygonMm = parsed.polygon
    .filter((p) => Array.isArray(p) && p.length === 2)
    .map(([x, y]) => [Number(x) * factor, Number(y) * factor]);
  return { kind: 'json', body, polygonMm, frame: 'y-up' };
}

function sendRequest(req) {
  if (req.kind === 'image') return post(`/v1/grasps?${req.query}`, req.file, req.contentType);
  return post('/v1/grasps', JSON.stringify(req.body), 'application/json');
}

function curlCommand(req) {
  const lines = ['curl -sS -X POST'];
  if (req.kind === 'image') {
    lines.push(`-H ${shellQuote(`Content-Type: ${req.contentType}`)}`);
  } else {
    lines.push(`-H ${shellQuote('Content-Type: application/json')}`);
  }
  if (token()) lines.push('-H "Authorization: Bearer $GRASPD_API_TOKEN"');
  if (req.kind === 'image') {
    lines.push(`--data-binary @${shellQuote(req.file.name)}`);
    lines.push(shellQuote(apiUrl(`/v1/grasps?${req.query}`)));
  } else {
    lines.push(`--data-binary ${shellQuote(JSON.stringify(req.body))}`);
    lines.push(shellQuote(apiUrl('/v1/grasps')));
  }
  return lines.join(' \\\n  ');
}

// ------------------------------------------------------------------ plan

async function plan() {
  clearProblem();
  let req;
  try {
    req = buildRequest();
  } catch (p) {
    showProblem(p.title ? p : localProblem('Cannot build the request', String(p)));
    return;
  }
  $('plan').disabled = true;
  const t0 = performance.now();
  setStatus('planning…');
  const answer = await sendRequest(req);
  $('plan').disabled = false;
  showCopy(req, answer.data);
  if (!answer.ok) {
    setStatus(`failed (${answer.status || 'no answer'})`);
    if (answer.status === 401) askForToken(answer.data);
    else showProblem(answer.data);
    return;
  }
  $('token-box').classList.remove('needed');
  setStatus(`answered in ${fmt(performance.now() - t0, 0)} ms`);
  state.sent = req;
  state.scene = Array.isArray(answer.data.objects) ? answer.data : null;
  state.result = state.scene ? state.scene.objects[0] : answer.data;
  state.atAngle = new Map();
  showScene();
  if (state.result) showResult();
}

/// A scene's parts as buttons in pick order; the chosen one is the RESULT shown.
function showScene() {
  const box = $('scene-parts');
  box.replaceChildren();
  box.hidden = !state.scene;
  if (!state.scene) return;
  html('span', {}, `${state.scene.objects.length} parts in pick order: `, box);
  state.scene.objects.forEach((part, i) => {
    // The clearing order: "pick" (absent: no grasp at any step) and the picks it assumes gone.
    const clearing = Array.isArray(part.assumed_gone);
    const label = clearing && part.pick === undefined ? '-' : String(i + 1);
    const after = clearing && part.assumed_gone.length
      ? ` after ${part.assumed_gone.map((p) => p + 1).join(', ')}` : '';
    const b = html('button', { type: 'button', 'data-part': i + 1, 'aria-pressed': String(part === state.result) },
      `${label}: Q ${fmt(part.best.q, 3)}${part.best.feasible ? '' : ' (infeasible)'}${after}`, box);
    b.addEventListener('click', () => {
      state.result = part;
      state.atAngle = new Map();
      showScene();
      showResult();
    });
  });
}

/// Plans at one approach angle alone (from_deg = to_deg) for a curve point that is neither the
/// best nor an alternative.
async function planAtAngle(angle) {
  if (state.atAngle.has(angle)) return state.atAngle.get(angle);
  const base = state.sent;
  const req = base.kind === 'image'
    ? (() => {
      const q = new URLSearchParams(base.query);
      q.set('from_deg', String(angle));
      q.set('to_deg', String(angle));
      q.set('step_deg', '1');
      q.set('alternatives', '0');
      return { ...base, query: q.toString() };
    })()
    : { ...base, body: { ...base.body, search: { ...(base.body.search || {}), from_deg: angle, to_deg: angle, step_deg: 1 }, alternatives: 0 } };
  setStatus(`planning at ${deg(angle)}…`);
  const answer = await sendRequest(req);
  if (!answer.ok) {
    setStatus(`failed at ${deg(angle)} (${answer.status || 'no answer'})`);
    if (answer.status === 401) askForToken(answer.data);
    else showProblem(answer.data);
    return null;
  }
  setStatus(`planned at ${deg(angle)}`);
  // A scene answers every part again: take the part at the shown one's centroid.
  let planned = answer.data;
  if (Array.isArray(planned.objects)) {
    const [cx, cy] = state.result.object.centroid;
    const dist = (r) => Math.hypot(r.object.centroid[0] - cx, r.object.centroid[1] - cy);
    planned = planned.objects.reduce((a, b) => (dist(a) <= dist(b) ? a : b));
  }
  const grasp = planned.best;
  if (grasp) state.atAngle.set(angle, grasp);
  return grasp;
}

// ------------------------------------------------------------------ result

function grasps(result) {
  const list = [];
  if (result.best) list.push({ grasp: result.best, label: 'best' });
  (result.alternatives || []).forEach((g, i) => list.push({ grasp: g, label: `alternative ${i + 1}` }));
  return list;
}

function objectPolygon() {
  const image = state.result.image;
  if (image && Array.isArray(image.polygon)) return image.polygon;
  return state.sent.polygonMm || [];
}

function showResult() {
  const r = state.result;
  $('empty').hidden = true;
  $('result').hidden = false;
  const q = $('q-value');
  if (r.best) {
    q.textContent = fmt(r.best.q);
    q.dataset.q = String(r.best.q);
    $('q-angle').textContent = deg(r.best.approach_deg);
  } else {
    q.textContent = '–';
    q.dataset.q = '';
    $('q-angle').textContent = 'no feasible approach';
  }
  showFlags(r.best);
  showGraspsTable(r);
  showMeta(r);
  showClosure(r.best);
  state.shown = r.best ? { grasp: r.best, label: 'best' } : null;
  drawGrasp();
  drawCurve();
}

function showFlags(g) {
  const box = $('flags');
  box.replaceChildren();
  if (!g) return;
  html('span', { class: g.feasible ? '' : 'bad' }, g.feasible ? 'feasible' : 'not feasible', box);
  html('span', { class: g.converged ? '' : 'bad' }, g.converged ? 'converged' : 'not converged', box);
  html('span', {}, `${g.iterations} iterations`, box);
}

function showGraspsTable(r) {
  const body = $('grasps-table').querySelector('tbody');
  body.replaceChildren();
  for (const { grasp, label } of grasps(r)) {
    const tr = html('tr', { 'data-angle': grasp.approach_deg }, null, body);
    html('td', {}, label, tr);
    html('td', {}, fmt(grasp.approach_deg, 1), tr);
    html('td', { class: 'q' }, fmt(grasp.q), tr);
    html('td', {}, grasp.feasible ? 'yes' : 'no', tr);
    html('td', {}, grasp.converged ? 'yes' : 'no', tr);
    html('td', {}, grasp.iterations, tr);
    tr.addEventListener('click', () => show({ grasp, label }));
  }
}

function markShownRow() {
  for (const tr of $('grasps-table').querySelectorAll('tbody tr')) {
    tr.classList.toggle('shown', !!state.shown && Number(tr.dataset.angle) === state.shown.grasp.approach_deg &&
      tr.firstChild.textContent === state.shown.label);
  }
}

function showMeta(r) {
  const dl = $('meta');
  dl.replaceChildren();
  const add = (name, value, id) => {
    html('dt', {}, name, dl);
    html('dd', id ? { id } : {}, value, dl);
  };
  const t = r.timing_ms || {};
  add('timing', Object.entries(t).map(([k, v]) => `${k} ${fmt(v, 1)} ms`).join(', '), 'timing');
  add('cache', r.cache ?? '–', 'cache');
  if (r.object) {
    add('object', `${r.object.vertices} vertices, ${fmt(r.object.area_mm2, 1)} mm², ` +
      `centroid (${fmt(r.object.centroid[0], 2)}, ${fmt(r.object.centroid[1], 2)}) mm`);
  }
  if (r.image) {
    const i = r.image;
    const parts = [];
    if (i.format) parts.push(i.format);
    if (i.width_px) parts.push(`${i.width_px} × ${i.height_px} px`);
    if (i.pixels_per_mm) parts.push(`${fmt(i.pixels_per_mm, 3)} px/mm`);
    add('image', parts.join(', ') || JSON.stringify(i));
  }
  if (Array.isArray(r.warnings) && r.warnings.length) add('warnings', r.warnings.join('; '));
  add('curve', `${(r.curve || []).length} approach angles`);
  add('contour_hash', r.contour_hash ?? '–');
  add('request_id', r.request_id ?? '–');
}

/// The closure object of a grasp (or of the result), when graspd sends one.
function closureOf(g) {
  const c = (g && g.closure) || (state.result && state.result.closure);
  return c && typeof c === 'object' ? c : null;
}

/// The contacts of a closure object, each {point: [x, y], normal: [nx, ny], link}.
function closureContacts(c) {
  return ((c && c.contacts) || []).filter((k) => Array.isArray(k.point) && Array.isArray(k.normal));
}

/// Closure metrics as a table of values, and its contacts as a table of their own (drawn on the
/// grasp picture by drawGrasp).
function showClosure(g) {
  const c = closureOf(g);
  const box = $('closure');
  const body = $('closure-table').querySelector('tbody');
  const contactRows = $('contacts-table').querySelector('tbody');
  body.replaceChildren();
  contactRows.replaceChildren();
  if (!c) {
    box.hidden = true;
    return;
  }
  const linkName = (id) => {
    const link = ((g && g.links) || []).find((l) => l.id === id);
    return link ? link.name : id === -1 ? 'given' : String(id);
  };
  closureContacts(c).forEach((k, i) => {
    const tr = html('tr', { 'data-link': k.link }, null, contactRows);
    html('td', {}, i + 1, tr);
    html('td', {}, linkName(k.link), tr);
    for (const v of [k.point[0], k.point[1], k.normal[0], k.normal[1]]) html('td', { class: 'num' }, fmt(v, 2), tr);
  });
  $('contacts').hidden = contactRows.children.length === 0;
  const rows = [];
  const walk = (prefix, v) => {
    if (prefix === 'contacts') return;  // the contacts table
    if (v && typeof v === 'object' && !Array.isArray(v)) {
      for (const [k, x] of Object.entries(v)) walk(prefix ? `${prefix}.${k}` : k, x);
    } else {
      const point = Array.isArray(v) && v.every((x) => typeof x === 'number');
      rows.push([prefix, typeof v === 'boolean' ? (v ? 'yes' : 'no') : typeof v === 'number' ? fmt(v)
        : point ? `(${v.map((x) => fmt(x, 2)).join(', ')})` : String(v)]);
    }
  };
  walk('', c);
  for (const [k, v] of rows) {
    const tr = html('tr', {}, null, body);
    html('td', {}, k, tr);
    html('td', {}, v, tr);
  }
  box.hidden = false;
}

function show(shown) {
  state.shown = shown;
  showClosure(shown.grasp);
  drawGrasp();
  drawCurve();
}

// ------------------------------------------------------------------ the grasp picture

function fingerOf(link) {
  const name = link.name || '';
  if (name.startsWith('index')) return 'index';
  if (name.startsWith('thumb')) return 'thumb';
  return 'palm';
}

function drawGrasp() {
  const box = $('grasp-svg');
  box.replaceChildren();
  const shown = state.shown;
  const grasp = shown && shown.grasp;
  const flip = state.sent.frame === 'y-up' ? -1 : 1;
  const P = ([x, y]) => [x, flip * y];
  const polygon = objectPolygon();

  const points = polygon.map(P);
  for (const link of (grasp && grasp.links) || []) {
    for (const p of [...(link.inner || []), ...(link.outer || [])]) points.push(P(p));
  }
  const image = state.result.image;
  // A calibrated camera's plan is in its work plane, not the picture's frame: no backdrop.
  const backdrop = state.sent.kind === 'image' && image && image.width_px && image.pixels_per_mm &&
    !image.camera;
  if (backdrop) {
    points.push([0, 0], [image.width_px / image.pixels_per_mm, image.height_px / image.pixels_per_mm]);
  }
  if (!points.length) points.push([-50, -50], [50, 50]);
  let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
  for (const [x, y] of points) {
    x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y);
  }
  const pad = 0.06 * Math.max(x1 - x0, y1 - y0, 10);
  x0 -= pad; y0 -= pad; x1 += pad; y1 += pad;
  const w = x1 - x0;
  const h = y1 - y0;
  box.setAttribute('viewBox', `${x0} ${y0} ${w} ${h}`);

  // Grid every 10 mm and the frame's axes.
  const grid = svg('g', { class: 'grid' }, box);
  for (let gx = Math.ceil(x0 / 10) * 10; gx <= x1; gx += 10) {
    svg('line', { class: gx === 0 ? 'axis' : 'grid-line', x1: gx, y1: y0, x2: gx, y2: y1 }, grid);
  }
  for (let gy = Math.ceil(y0 / 10) * 10; gy <= y1; gy += 10) {
    svg('line', { class: gy === 0 ? 'axis' : 'grid-line', x1: x0, y1: gy, x2: x1, y2: gy }, grid);
  }
  if (backdrop && state.imageUrl) {
    svg('image', {
      href: state.imageUrl, x: 0, y: 0, opacity: 0.45, preserveAspectRatio: 'none',
      width: image.width_px / image.pixels_per_mm, height: image.height_px / image.pixels_per_mm,
    }, box);
  }
  const pts = (list) => list.map(P).map(([x, y]) => `${round(x, 4)},${round(y, 4)}`).join(' ');
  // Obstacles near the part (a scene's other parts, or those the request sent); in a scene the
  // other parts' best grasps faded.
  for (const o of state.result.obstacles || []) {
    svg('polygon', { class: 'obstacle', points: pts(o), 'stroke-width': 1 }, box);
  }
  for (const part of (state.scene && state.scene.objects) || []) {
    if (part === state.result || !part.best) continue;
    const g = svg('g', { class: 'scene-hand' }, box);
    for (const link of part.best.links || []) {
      const finger = fingerOf(link);
      if (link.outer) svg('polygon', { class: `link-outer ${finger}`, points: pts(link.outer), 'stroke-width': 1 }, g);
      if (link.inner) svg('polygon', { class: `link-inner ${finger}`, points: pts(link.inner), 'stroke-width': 1 }, g);
    }
  }
  if (polygon.length) svg('polygon', { class: 'object', points: pts(polygon), 'stroke-width': 1.5 }, box);

  if (grasp) {
    const hand = svg('g', { class: 'hand' }, box);
    for (const link of grasp.links || []) {
      const finger = fingerOf(link);
      const g = svg('g', { class: `link ${link.name || ''}`, 'data-id': link.id }, hand);
      if (link.outer) svg('polygon', { class: `link-outer ${finger}`, points: pts(link.outer), 'stroke-width': 1 }, g);
      if (link.inner) svg('polygon', { class: `link-inner ${finger}`, points: pts(link.inner), 'stroke-width': 1 }, g);
      svg('title', {}, g).textContent = `${link.name}: ${link.length_mm} mm`;
    }
    const r = Math.max(w, h) / 110;
    for (const link of grasp.links || []) {
      const c = link.contact;
      if (!c || !c.center || !(c.area_mm2 > 0)) continue;
      const [cx, cy] = P(c.center);
      const dot = svg('circle', { class: 'contact', cx, cy, r, 'stroke-width': 1 }, box);
      svg('title', {}, dot).textContent =
        `${link.name} contact: ${fmt(c.length_mm, 2)} mm long, ${fmt(c.area_mm2, 2)} mm²`;
    }
    // Closure contacts: a point and its inward normal (the direction the contact pushes).
    const normals = svg('g', { class: 'closure' }, box);
    const arrow = Math.max(w, h) / 14;
    closureContacts(closureOf(grasp)).forEach((k, i) => {
      const [cx, cy] = P(k.point);
      const [nx, ny] = P(k.normal);
      svg('line', {
        class: 'closure-normal', x1: cx, y1: cy, x2: cx + arrow * nx, y2: cy + arrow * ny,
        'stroke-width': 1.5, 'data-contact': i + 1,
      }, normals);
      const dot = svg('circle', { class: 'closure-contact', cx, cy, r: r * 0.8, 'stroke-width': 0.5, 'data-contact': i + 1 }, normals);
      svg('title', {}, dot).textContent =
        `contact ${i + 1}: (${fmt(k.point[0], 2)}, ${fmt(k.point[1], 2)}) mm, normal (${fmt(k.normal[0], 2)}, ${fmt(k.normal[1], 2)})`;
    });
    if (grasp.palm) {
      const [px, py] = P([grasp.palm.x, grasp.palm.y]);
      svg('circle', { class: 'palm-pose', cx: px, cy: py, r: r * 1.6, 'stroke-width': 2 }, box);
    }
  }

  // A 10 mm scale bar, bottom left.
  const bar = svg('g', {}, box);
  const bx = x0 + pad * 0.5;
  const by = y1 - pad * 0.4;
  svg('line', { class: 'scale-bar', x1: bx, y1: by, x2: bx + 10, y2: by, 'stroke-width': 3 }, bar);
  const label = svg('text', { x: bx + 11, y: by, 'font-size': Math.max(w, h) / 40, 'dominant-baseline': 'middle' }, bar);
  label.textContent = '10 mm';

  const caption = $('grasp-caption');
  if (grasp) {
    caption.textContent = `${shown.label}: Q ${fmt(grasp.q)} at ${deg(grasp.approach_deg)}; palm ` +
      `(${fmt(grasp.palm.x, 1)}, ${fmt(grasp.palm.y, 1)}) mm at ${deg(round(grasp.palm.angle_deg, 2))}; index ` +
      `${(grasp.joints_deg.index || []).map((a) => fmt(a, 1)).join(' / ')}°, thumb ` +
      `${(grasp.joints_deg.thumb || []).map((a) => fmt(a, 1)).join(' / ')}°` +
      (state.sent.frame === 'y-up' ? '' : ' (image frame, y down)');
  } else {
    caption.textContent = 'no feasible grasp';
  }
  markShownRow();
}

// ------------------------------------------------------------------ the Q curve

const CURVE = { w: 640, h: 200, left: 54, right: 12, top: 12, bottom: 28 };

function curveScales(curve) {
  const a0 = Math.min(...curve.map((c) => c.approach_deg));
  const a1 = Math.max(...curve.map((c) => c.approach_deg));
  const qs = curve.map((c) => c.q).filter(Number.isFinite);
  const q0 = Math.min(0, ...qs);
  const q1 = Math.max(1, ...qs);
  const sx = (a) => CURVE.left + (a1 === a0 ? 0.5 : (a - a0) / (a1 - a0)) * (CURVE.w - CURVE.left - CURVE.right);
  const sy = (q) => CURVE.top + (1 - (q - q0) / (q1 - q0)) * (CURVE.h - CURVE.top - CURVE.bottom);
  return { a0, a1, q0, q1, sx, sy };
}

function drawCurve() {
  const box = $('curve-svg');
  box.replaceChildren();
  const curve = state.result.curve || [];
  if (!curve.length) return;
  const { a0, a1, q0, q1, sx, sy } = curveScales(curve);
  svg('rect', { class: 'frame', x: CURVE.left, y: CURVE.top, width: CURVE.w - CURVE.left - CURVE.right,
    height: CURVE.h - CURVE.top - CURVE.bottom }, box);
  for (let i = 0; i <= 4; ++i) {
    const q = q0 + (i / 4) * (q1 - q0);
    svg('line', { class: 'tick', x1: CURVE.left, x2: CURVE.w - CURVE.right, y1: sy(q), y2: sy(q) }, box);
    const t = svg('text', { x: CURVE.left - 6, y: sy(q) + 4, 'text-anchor': 'end' }, box);
    t.textContent = fmt(q, 2);
  }
  const span = a1 - a0;
  const stepTick = span > 180 ? 45 : span > 60 ? 15 : span > 20 ? 5 : 1;
  for (let a = Math.ceil(a0 / stepTick) * stepTick; a <= a1; a += stepTick) {
    svg('line', { class: 'tick', x1: sx(a), x2: sx(a), y1: CURVE.top, y2: CURVE.h - CURVE.bottom }, box);
    const t = svg('text', { x: sx(a), y: CURVE.h - 10, 'text-anchor': 'middle' }, box);
    t.textContent = `${a}°`;
  }
  const yl = svg('text', { x: 6, y: (CURVE.h - CURVE.bottom + CURVE.top) / 2 }, box);
  yl.textContent = 'Q';

  const feasible = curve.filter((c) => c.feasible && Number.isFinite(c.q));
  svg('polyline', { class: 'curve', points: feasible.map((c) => `${sx(c.approach_deg)},${sy(c.q)}`).join(' ') }, box);
  for (const c of curve) {
    if (c.feasible) {
      svg('circle', { class: 'point', cx: sx(c.approach_deg), cy: sy(c.q), r: 1.8 }, box);
    } else {
      const x = sx(c.approach_deg);
      const y = sy(Number.isFinite(c.q) ? c.q : q0);
      svg('path', { class: 'infeasible', d: `M${x - 3},${y - 3}L${x + 3},${y + 3}M${x - 3},${y + 3}L${x + 3},${y - 3}` }, box);
    }
  }
  const shownAngle = state.shown ? state.shown.grasp.approach_deg : null;
  if (shownAngle !== null) {
    svg('line', { class: 'selected', id: 'curve-selected', x1: sx(shownAngle), x2: sx(shownAngle),
      y1: CURVE.top, y2: CURVE.h - CURVE.bottom }, box);
  }
  (state.result.alternatives || []).forEach((g) => {
    svg('circle', { class: 'alternative', cx: sx(g.approach_deg), cy: sy(g.q), r: 5 }, box);
  });
  if (state.result.best) {
    const b = state.result.best;
    svg('circle', { class: 'best', id: 'curve-best', cx: sx(b.approach_deg), cy: sy(b.q), r: 6 }, box);
  }
  const hover = svg('line', { class: 'hover', x1: 0, x2: 0, y1: CURVE.top, y2: CURVE.h - CURVE.bottom, visibility: 'hidden' }, box);
  const hit = svg('rect', { class: 'hit', x: CURVE.left, y: 0, width: CURVE.w - CURVE.left - CURVE.right, height: CURVE.h }, box);

  const nearest = (evt) => {
    const m = box.getScreenCTM();
    if (!m) return null;
    const x = (evt.clientX - m.e) / m.a;
    let best = curve[0];
    for (const c of curve) if (Math.abs(sx(c.approach_deg) - x) < Math.abs(sx(best.approach_deg) - x)) best = c;
    return best;
  };
  hit.addEventListener('mousemove', (evt) => {
    const c = nearest(evt);
    if (!c) return;
    hover.setAttribute('x1', sx(c.approach_deg));
    hover.setAttribute('x2', sx(c.approach_deg));
    hover.setAttribute('visibility', 'visible');
    readCurvePoint(c);
  });
  hit.addEventListener('mouseleave', () => hover.setAttribute('visibility', 'hidden'));
  hit.addEventListener('click', (evt) => {
    const c = nearest(evt);
    if (c) selectAngle(c);
  });
}

function knownGraspAt(angle) {
  return grasps(state.result).find((x) => x.grasp.approach_deg === angle);
}

function readCurvePoint(c) {
  const known = knownGraspAt(c.approach_deg);
  const what = known ? ` (${known.label})` : '';
  $('curve-readout').textContent =
    `θ ${deg(c.approach_deg)}  Q ${fmt(c.q)}  ${c.feasible ? 'feasible' : 'not feasible'}, ${c.iterations} iterations${what}`;
  $('curve-readout').dataset.angle = String(c.approach_deg);
  $('curve-readout').dataset.q = String(c.q);
}

async function selectAngle(c) {
  readCurvePoint(c);
  const known = knownGraspAt(c.approach_deg);
  if (known) {
    show(known);
    return;
  }
  const grasp = await planAtAngle(c.approach_deg);
  if (grasp) show({ grasp, label: `at ${deg(c.approach_deg)} (planned at that angle alone)` });
}

function stepSelection(delta) {
  const curve = state.result && state.result.curve;
  if (!curve || !curve.length) return;
  const angle = state.shown ? state.shown.grasp.approach_deg : curve[0].approach_deg;
  let i = curve.findIndex((c) => c.approach_deg === angle);
  if (i < 0) i = 0;
  const next = curve[(i + delta + curve.length) % curve.length];
  selectAngle(next);
}

// ------------------------------------------------------------------ copy

function showCopy(req, answer) {
  $('copy').hidden = false;
  $('curl-text').textContent = curlCommand(req);
  $('json-text').textContent = JSON.stringify(answer, null, 2);
}

async function copyText(text, what) {
  try {
    await navigator.clipboard.writeText(text);
  } catch {
    // Not a secure context (plain http to another host): the old way.
    const area = html('textarea', {}, null, document.body);
    area.value = text;
    area.select();
    document.execCommand('copy');
    area.remove();
  }
  $('copied').textContent = `${what} copied`;
}

// ------------------------------------------------------------------ polygon input

const EXAMPLES = {
  disc: () => Array.from({ length: 32 }, (_, k) => {
    const a = (k * 2 * Math.PI) / 32;
    return [round(30 * Math.cos(a), 4), round(30 * Math.sin(a), 4)];
  }),
  rectangle: () => [[0, 0], [70, 0], [70, 50], [0, 50]],
  triangle: () => [[-30, -20], [40, -20], [0, 35]],
};

function polygonText(points) {
  return `[${points.map(([x, y]) => `[${x}, ${y}]`).join(', ')}]`;
}

function setPolygon(points) {
  state.points = points;
  $('polygon-json').value = polygonText(points);
  drawCanvas();
}

/// The textarea changed: redraw; a whole REQUEST also fills the form.
function onPolygonText() {
  let parsed;
  try {
    parsed = parsePolygonText($('polygon-json').value);
  } catch {
    return;  // half typed: Plan reports it
  }
  state.points = parsed.polygon.filter((p) => Array.isArray(p) && p.length === 2).map(([x, y]) => [Number(x), Number(y)]);
  if (parsed.request) loadRequest(parsed.request);
  drawCanvas();
}

function loadRequest(request) {
  const { object, units, search, alternatives, deadline_ms: deadline, ...rest } = request;
  void object;
  state.extra = { ...rest };
  if (deadline !== undefined) state.extra.deadline_ms = deadline;
  if (units && UNIT_MM[units]) $('units').value = units;
  const s = search || {};
  if (s.from_deg !== undefined) $('from-deg').value = s.from_deg;
  if (s.to_deg !== undefined) $('to-deg').value = s.to_deg;
  if (s.step_deg !== undefined) $('step-deg').value = s.step_deg;
  const { from_deg: f, to_deg: t, step_deg: st, ...searchRest } = s;
  void f; void t; void st;
  if (Object.keys(searchRest).length) state.extra.search = searchRest;
  if (alternatives !== undefined) $('alternatives').value = alternatives;
}

function canvasScale() {
  const v = numberOf('draw-scale');
  return v && v > 0 ? v : 0.5;
}

function drawCanvas() {
  const canvas = $('draw');
  const ctx = canvas.getContext('2d');
  const W = canvas.width;
  const H = canvas.height;
  const s = canvasScale();  // mm per px
  const factor = UNIT_MM[$('units').value] || 1;
  const toPx = ([x, y]) => [W / 2 + (x * factor) / s, H / 2 - (y * factor) / s];
  ctx.clearRect(0, 0, W, H);
  ctx.lineWidth = 1;
  const stepPx = 10 / s;
  if (stepPx >= 4) {
    ctx.strokeStyle = '#eceef1';
    ctx.beginPath();
    for (let x = W / 2 % stepPx; x < W; x += stepPx) { ctx.moveTo(x + 0.5, 0); ctx.lineTo(x + 0.5, H); }
    for (let y = H / 2 % stepPx; y < H; y += stepPx) { ctx.moveTo(0, y + 0.5); ctx.lineTo(W, y + 0.5); }
    ctx.stroke();
  }
  ctx.strokeStyle = '#c4c9d0';
  ctx.beginPath();
  ctx.moveTo(W / 2 + 0.5, 0); ctx.lineTo(W / 2 + 0.5, H);
  ctx.moveTo(0, H / 2 + 0.5); ctx.lineTo(W, H / 2 + 0.5);
  ctx.stroke();
  const pts = state.points.map(toPx);
  if (pts.length) {
    ctx.fillStyle = 'rgba(209, 213, 219, 0.8)';
    ctx.strokeStyle = '#374151';
    ctx.beginPath();
    pts.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
    if (pts.length > 2) ctx.closePath();
    if (pts.length > 2) ctx.fill();
    ctx.stroke();
    ctx.fillStyle = '#1d4ed8';
    for (const [x, y] of pts) ctx.fillRect(x - 2, y - 2, 4, 4);
  }
}

function onCanvasClick(evt) {
  const canvas = $('draw');
  const rect = canvas.getBoundingClientRect();
  const px = ((evt.clientX - rect.left) * canvas.width) / rect.width;
  const py = ((evt.clientY - rect.top) * canvas.height) / rect.height;
  const s = canvasScale();
  const factor = UNIT_MM[$('units').value] || 1;
  const x = round(((px - canvas.width / 2) * s) / factor, 3);
  const y = round(((canvas.height / 2 - py) * s) / factor, 3);
  setPolygon([...state.points, [x, y]]);
}

// ------------------------------------------------------------------ image input

function setImage(file) {
  if (!file) return;
  state.image = file;
  if (state.imageUrl) URL.revokeObjectURL(state.imageUrl);
  state.imageUrl = URL.createObjectURL(file);
  const img = $('image-preview');
  img.src = state.imageUrl;
  img.hidden = false;
  $('image-name').textContent = `${file.name}, ${file.size} bytes`;
  setMode('image');
}

function setMode(mode) {
  state.mode = mode;
  for (const tab of document.querySelectorAll('[role="tab"]')) {
    tab.setAttribute('aria-selected', String(tab.dataset.mode === mode));
  }
  $('mode-polygon').hidden = mode !== 'polygon';
  $('mode-image').hidden = mode !== 'image';
}

// ------------------------------------------------------------------ wiring

function init() {
  for (const tab of document.querySelectorAll('[role="tab"]')) {
    tab.addEventListener('click', () => setMode(tab.dataset.mode));
  }
  $('plan').addEventListener('click', plan);
  $('token-form').addEventListener('submit', (e) => {
    e.preventDefault();
    sessionStorage.setItem('graspd-token', token());
    plan();
  });
  $('token').value = sessionStorage.getItem('graspd-token') || '';
  $('token').addEventListener('change', () => sessionStorage.setItem('graspd-token', token()));

  $('draw').addEventListener('click', onCanvasClick);
  $('draw-undo').addEventListener('click', () => setPolygon(state.points.slice(0, -1)));
  $('draw-clear').addEventListener('click', () => setPolygon([]));
  $('draw-scale').addEventListener('input', drawCanvas);
  $('units').addEventListener('change', drawCanvas);
  $('polygon-json').addEventListener('input', onPolygonText);
  $('example').addEventListener('change', () => {
    const make = EXAMPLES[$('example').value];
    if (!make) return;
    state.extra = {};
    $('units').value = 'mm';
    setPolygon(make());
  });

  $('image-file').addEventListener('change', () => setImage($('image-file').files[0]));
  const panel = $('input');
  panel.addEventListener('dragover', (e) => {
    e.preventDefault();
    panel.classList.add('over');
  });
  panel.addEventListener('dragleave', () => panel.classList.remove('over'));
  panel.addEventListener('drop', (e) => {
    e.preventDefault();
    panel.classList.remove('over');
    const file = e.dataTransfer && e.dataTransfer.files[0];
    if (file) setImage(file);
  });

  $('curve-svg').addEventListener('keydown', (e) => {
    if (e.key === 'ArrowRight') { e.preventDefault(); stepSelection(1); }
    if (e.key === 'ArrowLeft') { e.preventDefault(); stepSelection(-1); }
  });
  $('copy-curl').addEventListener('click', () => copyText($('curl-text').textContent, 'curl command'));
  $('copy-json').addEventListener('click', () => copyText($('json-text').textContent, 'JSON answer'));

  setPolygon(EXAMPLES.rectangle());
  document.body.dataset.ready = 'true';
}

init();
