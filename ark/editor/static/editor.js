/* ark edit: draws and edits one world (the `ark check --json` document) and saves it through the server.
 *
 * Coordinates: the world is in metres with y up; the SVG is in pixels with y down. The view maps a world
 * point (x, y) to the screen point (tx + s*x, ty - s*y). Everything is redrawn from the world document on
 * each change (at most once per animation frame), so the drawing can never drift from the data.
 */
"use strict";

(function () {
  const SVG_NS = "http://www.w3.org/2000/svg";
  const COLLECTIONS = ["regions", "obstacles", "doors", "landmarks", "places"];
  const IDENT_COLLECTIONS = ["obstacles", "landmarks", "regions", "doors"];
  const NEW_CYLINDER_RADIUS = 0.25; // metres, for a click without a drag
  const UNDO_LIMIT = 300;
  const MAX_MAP_LABELS = 8; // problem messages written on the map before only the selected one is

  const $ = (id) => document.getElementById(id);
  const svg = $("canvas");
  const layers = { grid: $("layer-grid"), items: $("layer-items"), overlay: $("layer-overlay") };

  const state = {
    world: null,
    base: "",
    savedText: "",
    fileName: "",
    planner: false,
    tool: "select",
    selection: null, // {col, idx}
    undo: [],
    redo: [],
    view: { s: 20, tx: 40, ty: 400 },
    drag: null,
    draft: null, // item being drawn: {col, item} or region {points: [...]}
    problems: [],
    plan: null, // {start, goal, result}
    planStart: null,
    validateSeq: 0,
    requests: 0, // server calls in flight
    ready: false,
    sourceMode: false, // the text view is shown instead of the drawing
    sourceBase: "",
    sourceSaved: "",
    sourceProblem: null,
  };

  // ---------------------------------------------------------------- helpers

  function el(name, attrs, parent) {
    const node = document.createElementNS(SVG_NS, name);
    for (const [key, value] of Object.entries(attrs || {})) node.setAttribute(key, String(value));
    if (parent) parent.appendChild(node);
    return node;
  }

  function clone(value) {
    return JSON.parse(JSON.stringify(value));
  }

  function snapOn() {
    return $("snap").checked;
  }

  function snapStep() {
    return Number($("snap-step").value);
  }

  // Rounds a coordinate: to the grid when snapping, else to a millimetre so files stay readable.
  function roundCoord(v) {
    if (snapOn()) {
      const step = snapStep();
      return Number((Math.round(v / step) * step).toFixed(6));
    }
    return Number(v.toFixed(3));
  }

  function roundPoint(p) {
    return [roundCoord(p[0]), roundCoord(p[1])];
  }

  function sx(x) {
    return state.view.tx + state.view.s * x;
  }

  function sy(y) {
    return state.view.ty - state.view.s * y;
  }

  function toWorld(clientX, clientY) {
    const r = svg.getBoundingClientRect();
    const px = clientX - r.left;
    const py = clientY - r.top;
    return [(px - state.view.tx) / state.view.s, (state.view.ty - py) / state.view.s];
  }

  function worldToClient(x, y) {
    const r = svg.getBoundingClientRect();
    return { x: r.left + sx(x), y: r.top + sy(y) };
  }

  function kindOf(col, item) {
    return col === "obstacles" ? item.kind : col.slice(0, -1);
  }

  function itemAt(sel) {
    if (!sel || !state.world) return null;
    const list = state.world[sel.col];
    return list && sel.idx < list.length ? list[sel.idx] : null;
  }

  function findByName(name) {
    if (name === null || name === undefined) return null;
    for (const col of COLLECTIONS) {
      const idx = (state.world[col] || []).findIndex((it) => it.name === name);
      if (idx >= 0) return { col, idx };
    }
    return null;
  }

  function findAllByName(name) {
    const found = [];
    if (name === null || name === undefined) return found;
    for (const col of COLLECTIONS) {
      (state.world[col] || []).forEach((it, idx) => {
        if (it.name === name) found.push({ col, idx });
      });
    }
    return found;
  }

  function uniqueName(prefix, col) {
    const taken = new Set();
    const cols = col === "places" ? ["places"] : IDENT_COLLECTIONS;
    for (const c of cols) for (const it of state.world[c] || []) taken.add(it.name);
    for (let n = 1; ; n += 1) {
      if (!taken.has(prefix + n)) return prefix + n;
    }
  }

  function setMessage(text, kind) {
    const m = $("message");
    m.textContent = text;
    m.className = kind || "";
  }

  function worldText() {
    return JSON.stringify(state.world);
  }

  // ---------------------------------------------------------------- geometry of items

  function itemPoints(col, item) {
    switch (kindOf(col, item)) {
      case "wall":
      case "door":
        return [item.start, item.end];
      case "cylinder":
        return [
          [item.center[0] - item.radius, item.center[1] - item.radius],
          [item.center[0] + item.radius, item.center[1] + item.radius],
        ];
      case "region":
        return item.polygon;
      case "landmark":
        return [item.position];
      case "place":
        return [[item.x, item.y]];
      default:
        return [];
    }
  }

  function bbox(points) {
    const xs = points.map((p) => p[0]);
    const ys = points.map((p) => p[1]);
    return [Math.min(...xs), Math.min(...ys), Math.max(...xs), Math.max(...ys)];
  }

  function translated(col, original, dx, dy) {
    const item = clone(original);
    const move = (p) => [roundCoord(p[0] + dx), roundCoord(p[1] + dy)];
    switch (kindOf(col, item)) {
      case "wall":
      case "door":
        item.start = move(original.start);
        item.end = move(original.end);
        break;
      case "cylinder":
        item.center = move(original.center);
        break;
      case "region":
        item.polygon = original.polygon.map(move);
        break;
      case "landmark":
        item.position = move(original.position);
        break;
      case "place": {
        const p = move([original.x, original.y]);
        item.x = p[0];
        item.y = p[1];
        break;
      }
    }
    return item;
  }

  function handles(col, item) {
    switch (kindOf(col, item)) {
      case "wall":
      case "door":
        return [
          { key: "start", p: item.start },
          { key: "end", p: item.end },
        ];
      case "cylinder":
        return [{ key: "radius", p: [item.center[0] + item.radius, item.center[1]] }];
      case "region":
        return item.polygon.map((p, i) => ({ key: "v" + i, p }));
      default:
        return [];
    }
  }

  function withHandle(col, original, key, p) {
    const item = clone(original);
    if (key === "start" || key === "end") {
      item[key] = roundPoint(p);
    } else if (key === "radius") {
      const r = Math.hypot(p[0] - item.center[0], p[1] - item.center[1]);
      item.radius = radiusOf(r);
    } else if (key.startsWith("v")) {
      item.polygon[Number(key.slice(1))] = roundPoint(p);
    }
    return item;
  }

  function radiusOf(r) {
    if (snapOn()) return Math.max(roundCoord(r), snapStep());
    return Math.max(Number(r.toFixed(3)), 0.01);
  }

  // ---------------------------------------------------------------- history

  function pushUndo(snapshot) {
    state.undo.push(snapshot);
    if (state.undo.length > UNDO_LIMIT) state.undo.shift();
    state.redo = [];
  }

  // Applies a change to the world as one undoable step (nothing is recorded when nothing changed).
  function commit(change) {
    const before = worldText();
    change(state.world);
    if (worldText() !== before) {
      pushUndo(before);
      changed();
    }
  }

  function changed() {
    updateButtons();
    state.plan = null;
    scheduleValidate();
    refreshPanel();
    render();
  }

  function undo() {
    if (!state.undo.length) return;
    state.redo.push(worldText());
    state.world = JSON.parse(state.undo.pop());
    fixSelection();
    changed();
  }

  function redo() {
    if (!state.redo.length) return;
    state.undo.push(worldText());
    state.world = JSON.parse(state.redo.pop());
    fixSelection();
    changed();
  }

  function fixSelection() {
    if (state.selection && !itemAt(state.selection)) state.selection = null;
  }

  // ---------------------------------------------------------------- drawing

  let frame = 0;
  function render() {
    if (!frame) frame = requestAnimationFrame(draw);
  }

  function draw() {
    frame = 0;
    for (const layer of Object.values(layers)) layer.replaceChildren();
    if (!state.world) return;
    drawGrid();
    drawItems();
    // The item being drawn is shown as if it were already in the world.
    if (state.drag && state.drag.type === "draw") drawItem(state.drag.col, -1, state.drag.item);
    drawOverlay();
    updateButtons();
  }

  function updateButtons() {
    $("undo").disabled = !state.undo.length;
    $("redo").disabled = !state.redo.length;
    $("delete").disabled = !state.selection;
    $("dirty").textContent = state.world && worldText() !== state.savedText ? "unsaved changes" : "";
  }

  function drawGrid() {
    const [[x0, x1], [y0, y1]] = state.world.bounds;
    const s = state.view.s;
    // Keep the 1 m grid readable when zoomed far out.
    const step = s >= 6 ? 1 : s >= 1.5 ? 5 : 10;
    const g = layers.grid;
    for (let x = Math.ceil(x0 / step) * step; x <= x1 + 1e-9; x += step) {
      const major = Math.abs(x / 5 - Math.round(x / 5)) < 1e-9;
      el("line", { x1: sx(x), y1: sy(y0), x2: sx(x), y2: sy(y1), class: "grid-line" + (major ? " major" : "") }, g);
    }
    for (let y = Math.ceil(y0 / step) * step; y <= y1 + 1e-9; y += step) {
      const major = Math.abs(y / 5 - Math.round(y / 5)) < 1e-9;
      el("line", { x1: sx(x0), y1: sy(y), x2: sx(x1), y2: sy(y), class: "grid-line" + (major ? " major" : "") }, g);
    }
    el("rect", { x: sx(x0), y: sy(y1), width: (x1 - x0) * s, height: (y1 - y0) * s, class: "bounds" }, g);
  }

  function group(col, idx, item) {
    const g = el("g", { class: "item", "data-col": col, "data-idx": idx }, layers.items);
    el("title", {}, g).textContent = `${kindOf(col, item)} ${item.name}`;
    return g;
  }

  function segment(g, item, cls, width) {
    const attrs = { x1: sx(item.start[0]), y1: sy(item.start[1]), x2: sx(item.end[0]), y2: sy(item.end[1]) };
    el("line", { ...attrs, class: cls, "stroke-width": width }, g);
    el("line", { ...attrs, class: "hit", "stroke-width": Math.max(width, 12) }, g);
  }

  function label(text, x, y, cls) {
    const t = el("text", { x: sx(x) + 7, y: sy(y) - 6, class: "label " + (cls || "") }, layers.items);
    t.textContent = text;
  }

  function drawItem(col, idx, item) {
    const s = state.view.s;
    const g = group(col, idx, item);
    switch (kindOf(col, item)) {
      case "region": {
        const kind = item.kind === "ramp" || item.kind === "rough" ? item.kind : "other";
        const points = item.polygon.map((p) => `${sx(p[0])},${sy(p[1])}`).join(" ");
        el("polygon", { points, class: "region " + kind }, g);
        break;
      }
      case "wall":
        segment(g, item, "wall", Math.max(2, 0.06 * s));
        break;
      case "door":
        segment(g, item, "door " + (item.state || "unknown"), Math.max(3, 0.1 * s));
        break;
      case "cylinder":
        el("circle", { cx: sx(item.center[0]), cy: sy(item.center[1]), r: Math.max(2, item.radius * s), class: "cylinder" }, g);
        break;
      case "landmark": {
        const x = sx(item.position[0]);
        const y = sy(item.position[1]);
        el("path", { d: `M${x} ${y - 7}L${x + 7} ${y}L${x} ${y + 7}L${x - 7} ${y}Z`, class: "landmark" }, g);
        break;
      }
      case "place":
        el("circle", { cx: sx(item.x), cy: sy(item.y), r: 5, class: "place" }, g);
        break;
    }
  }

  function drawItems() {
    const w = state.world;
    for (const col of COLLECTIONS) {
      (w[col] || []).forEach((item, idx) => drawItem(col, idx, item));
    }
    for (const r of w.regions || []) {
      // kind x cost at the corners' mean, as `ark show` writes it
      const cx = r.polygon.reduce((a, p) => a + p[0], 0) / r.polygon.length;
      const cy = r.polygon.reduce((a, p) => a + p[1], 0) / r.polygon.length;
      const t = el("text", { x: sx(cx), y: sy(cy), class: "label region-label" }, layers.items);
      t.textContent = `${r.kind} ×${r.cost}`;
    }
    for (const m of w.landmarks || []) label(`${m.name} (${m.kind})`, m.position[0], m.position[1], "landmark-label");
    for (const p of w.places || []) label(p.name, p.x, p.y, "place-label");
  }

  function outline(points, pad, cls) {
    const [a, b, c, d] = bbox(points);
    return el(
      "rect",
      { x: sx(a) - pad, y: sy(d) - pad, width: (c - a) * state.view.s + 2 * pad, height: (d - b) * state.view.s + 2 * pad, class: cls },
      layers.overlay,
    );
  }

  function drawOverlay() {
    const o = layers.overlay;
    // Problems, next to the item at fault. Every one is outlined; with many, only the selected item's
    // message is written on the map (the panel lists them all) so the map stays readable.
    const selected = itemAt(state.selection);
    const many = state.problems.length > MAX_MAP_LABELS;
    for (const problem of state.problems) {
      // A duplicate name marks every item that bears it.
      for (const sel of findAllByName(problem.item)) {
        const item = itemAt(sel);
        const points = itemPoints(sel.col, item);
        outline(points, 8, "problem-mark");
        if (many && item !== selected) continue;
        const [, , c, d] = bbox(points);
        const t = el("text", { x: sx(c) + 12, y: sy(d) - 10, class: "problem-label", "data-problem": problem.item }, o);
        t.textContent = problem.message;
      }
    }
    // selection and its handles
    const item = itemAt(state.selection);
    if (item) {
      outline(itemPoints(state.selection.col, item), 6, "selected-outline");
      for (const h of handles(state.selection.col, item)) {
        el("circle", { cx: sx(h.p[0]), cy: sy(h.p[1]), r: 6, class: "handle", "data-handle": h.key }, o);
      }
    }
    // drawing in progress
    if (state.draft && state.draft.points) {
      const pts = state.draft.points.concat(state.draft.cursor ? [state.draft.cursor] : []);
      el("polygon", { points: pts.map((p) => `${sx(p[0])},${sy(p[1])}`).join(" "), class: "rubber" }, o);
    }
    drawPlan(o);
  }

  function drawPlan(o) {
    const mark = (p, cls) => el("circle", { cx: sx(p[0]), cy: sy(p[1]), r: 7, class: "plan-mark " + cls }, o);
    if (state.planStart) mark(state.planStart, "start");
    if (!state.plan) return;
    const { start, goal, result } = state.plan;
    if (result && result.poses && result.poses.length) {
      const pts = result.poses.map((p) => `${sx(p[0])},${sy(p[1])}`).join(" ");
      el("polyline", { points: pts, class: "plan-path" }, o);
    }
    mark(start, "start");
    mark(goal, "goal");
    const t = el("text", { x: sx(goal[0]) + 10, y: sy(goal[1]) + 18, class: "plan-label" }, o);
    t.textContent = planSummary(result);
  }

  function planSummary(result) {
    if (!result) return "planning…";
    if (!result.ok) return "no plan: " + (result.reason || "unknown reason");
    const cost = result.cost === null || result.cost === undefined ? "?" : result.cost.toFixed(2);
    const length = result.length_m === null || result.length_m === undefined ? "" : `, ${result.length_m.toFixed(2)} m`;
    return `cost ${cost}${length}`;
  }

  // ---------------------------------------------------------------- view

  function fit() {
    if (!state.world) return;
    const r = svg.getBoundingClientRect();
    const [[x0, x1], [y0, y1]] = state.world.bounds;
    const margin = 30;
    const s = Math.min((r.width - 2 * margin) / (x1 - x0), (r.height - 2 * margin) / (y1 - y0));
    state.view.s = s > 0 && Number.isFinite(s) ? s : 20;
    state.view.tx = (r.width - (x1 - x0) * state.view.s) / 2 - x0 * state.view.s;
    state.view.ty = r.height - ((r.height - (y1 - y0) * state.view.s) / 2 - y0 * state.view.s);
    render();
  }

  function zoomAt(clientX, clientY, factor) {
    const r = svg.getBoundingClientRect();
    const [wx, wy] = toWorld(clientX, clientY);
    const s = Math.min(Math.max(state.view.s * factor, 0.2), 2000);
    state.view.s = s;
    state.view.tx = clientX - r.left - wx * s;
    state.view.ty = clientY - r.top + wy * s;
    render();
  }

  // ---------------------------------------------------------------- mouse

  // The selected item's handle under the pointer, found from the data (not from the drawing, which may be
  // a frame behind after a quick edit).
  function handleAt(event) {
    const item = itemAt(state.selection);
    if (!item) return null;
    const r = svg.getBoundingClientRect();
    const px = event.clientX - r.left;
    const py = event.clientY - r.top;
    let best = null;
    let bestDist = 9; // pixels
    for (const h of handles(state.selection.col, item)) {
      const dist = Math.hypot(sx(h.p[0]) - px, sy(h.p[1]) - py);
      if (dist < bestDist) [best, bestDist] = [h.key, dist];
    }
    return best;
  }

  function targetOf(event) {
    const handle = handleAt(event);
    if (handle) return { handle };
    // (Redrawing here would detach the pressed element and so cancel the click: the drawing may be a
    // frame behind after a quick edit, which is why the item is checked against the data before use.)
    const g = event.target.closest && event.target.closest("[data-col]");
    if (g) return { col: g.getAttribute("data-col"), idx: Number(g.getAttribute("data-idx")) };
    return {};
  }

  function onPointerDown(event) {
    if (!state.world) return;
    // Leaving a panel field commits it (its change event) and gives the keys back to the map.
    if (document.activeElement instanceof HTMLElement && document.activeElement !== document.body) {
      document.activeElement.blur();
    }
    const p = toWorld(event.clientX, event.clientY);
    svg.setPointerCapture(event.pointerId);
    if (event.button === 1 || event.button === 2 || (event.button === 0 && spaceDown)) {
      startPan(event);
      return;
    }
    if (event.button !== 0) return;
    const tool = state.tool;
    if (tool === "select") return selectDown(event, p);
    if (tool === "wall" || tool === "door") {
      const start = roundPoint(p);
      const item =
        tool === "wall"
          ? { name: uniqueName("Wall", "obstacles"), kind: "wall", start, end: start.slice(), elevation: null }
          : { name: uniqueName("Door", "doors"), start, end: start.slice(), state: "closed" };
      state.drag = { type: "draw", col: tool === "wall" ? "obstacles" : "doors", item, origin: event };
      render();
      return;
    }
    if (tool === "cylinder") {
      const item = { name: uniqueName("Pillar", "obstacles"), kind: "cylinder", center: roundPoint(p), radius: NEW_CYLINDER_RADIUS, elevation: null };
      state.drag = { type: "draw", col: "obstacles", item, origin: event, moved: false };
      return;
    }
    if (tool === "region") {
      const q = roundPoint(p);
      if (!state.draft) state.draft = { points: [] };
      const first = state.draft.points[0];
      if (first && state.draft.points.length >= 3 && Math.hypot(sx(first[0]) - sx(q[0]), sy(first[1]) - sy(q[1])) < 8) {
        finishRegion();
      } else if (!sameAsLast(q)) {
        state.draft.points.push(q);
      }
      render();
      return;
    }
    if (tool === "landmark") {
      const position = roundPoint(p);
      addItem("landmarks", { name: uniqueName("Landmark", "landmarks"), kind: "dial", position, elevation: null });
      return;
    }
    if (tool === "place") {
      const [x, y] = roundPoint(p);
      addItem("places", { name: uniqueName("Place", "places"), x, y });
      return;
    }
    if (tool === "plan") {
      state.drag = { type: "plan", at: roundPoint(p), origin: event };
    }
  }

  function sameAsLast(q) {
    const last = state.draft.points[state.draft.points.length - 1];
    return last && last[0] === q[0] && last[1] === q[1];
  }

  function selectDown(event, p) {
    const t = targetOf(event);
    if (t.handle && state.selection) {
      const item = itemAt(state.selection);
      if (event.shiftKey && t.handle.startsWith("v") && item.polygon.length > 3) {
        // Shift-click on a corner removes it.
        commit(() => item.polygon.splice(Number(t.handle.slice(1)), 1));
        return;
      }
      state.drag = { type: "handle", key: t.handle, before: worldText(), original: clone(item) };
      return;
    }
    // The selected region keeps the pointer near its edges, even under walls drawn on top, so that an
    // edge can be double-clicked to add a corner.
    const current = itemAt(state.selection);
    if (current && state.selection.col === "regions" && nearEdge(p, current.polygon)) {
      state.drag = { type: "move", from: p, before: worldText(), original: clone(current) };
      return;
    }
    if (t.col && itemAt({ col: t.col, idx: t.idx })) {
      state.selection = { col: t.col, idx: t.idx };
      refreshPanel();
      state.drag = { type: "move", from: p, before: worldText(), original: clone(itemAt(state.selection)) };
      render();
      return;
    }
    state.selection = null;
    refreshPanel();
    startPan(event);
  }

  function startPan(event) {
    state.drag = { type: "pan", x: event.clientX, y: event.clientY, tx: state.view.tx, ty: state.view.ty };
    svg.classList.add("panning");
  }

  function onPointerMove(event) {
    if (!state.world) return;
    const p = toWorld(event.clientX, event.clientY);
    $("cursor").textContent = `x ${p[0].toFixed(2)}  y ${p[1].toFixed(2)}`;
    const d = state.drag;
    if (state.draft && state.draft.points) {
      state.draft.cursor = roundPoint(p);
      render();
    }
    if (!d) return;
    if (d.type === "pan") {
      state.view.tx = d.tx + event.clientX - d.x;
      state.view.ty = d.ty + event.clientY - d.y;
    } else if (d.type === "move") {
      const item = translated(state.selection.col, d.original, p[0] - d.from[0], p[1] - d.from[1]);
      state.world[state.selection.col][state.selection.idx] = item;
      refreshPanelValues();
    } else if (d.type === "handle") {
      state.world[state.selection.col][state.selection.idx] = withHandle(state.selection.col, d.original, d.key, p);
      refreshPanelValues();
    } else if (d.type === "draw") {
      if (d.item.kind === "cylinder") {
        const r = Math.hypot(p[0] - d.item.center[0], p[1] - d.item.center[1]);
        if (Math.hypot(event.clientX - d.origin.clientX, event.clientY - d.origin.clientY) > 4) d.moved = true;
        if (d.moved) d.item.radius = radiusOf(r);
      } else {
        d.item.end = roundPoint(p);
      }
    }
    render();
  }

  function onPointerUp(event) {
    const d = state.drag;
    state.drag = null;
    svg.classList.remove("panning");
    if (!d) return;
    if (d.type === "move" || d.type === "handle") {
      if (worldText() !== d.before) {
        pushUndo(d.before);
        changed();
      }
    } else if (d.type === "draw") {
      const it = d.item;
      const empty = it.kind !== "cylinder" && it.start[0] === it.end[0] && it.start[1] === it.end[1];
      if (empty) {
        setMessage("drag from one end to the other to draw a " + (d.col === "doors" ? "door" : "wall"));
        render();
      } else {
        addItem(d.col, it);
      }
    } else if (d.type === "plan") {
      const moved = Math.hypot(event.clientX - d.origin.clientX, event.clientY - d.origin.clientY) > 6;
      const p = toWorld(event.clientX, event.clientY);
      // A drag sets the heading; a plain click leaves it free (any heading).
      const pose = moved ? [d.at[0], d.at[1], Number(Math.atan2(p[1] - d.at[1], p[0] - d.at[0]).toFixed(4))] : d.at;
      planClick(pose);
    }
    render();
  }

  function addItem(col, item) {
    commit((w) => {
      w[col] = w[col] || [];
      w[col].push(item);
    });
    state.selection = { col, idx: state.world[col].length - 1 };
    refreshPanel();
    render();
  }

  function finishRegion() {
    const pts = state.draft ? state.draft.points : [];
    state.draft = null;
    if (pts.length < 3) {
      setMessage("a region needs at least 3 corners", "error");
      render();
      return;
    }
    addItem("regions", { name: uniqueName("Region", "regions"), kind: "rough", polygon: pts, cost: 2 });
  }

  // A double-click is acted on at its second press (the mousedown whose click count is 2), not on the
  // browser's dblclick event: that event is only sent when the element pressed is still in the page at the
  // release, and the SVG is redrawn from the data whenever a frame or a validation answer comes, so a redraw
  // between the second press and its release would silently swallow the double-click.
  function onMouseDown(event) {
    if (event.button !== 0 || event.detail !== 2 || spaceDown || !state.world) return;
    if (state.tool === "region" && state.draft) {
      // The double-click's second press added a duplicate corner: sameAsLast() dropped it.
      finishRegion();
      return;
    }
    const item = itemAt(state.selection);
    if (state.tool === "select" && item && state.selection.col === "regions") {
      // Double-click near an edge of the selected region inserts a corner there.
      const p = roundPoint(toWorld(event.clientX, event.clientY));
      const poly = item.polygon;
      let best = -1;
      let bestDist = Infinity;
      for (let i = 0; i < poly.length; i += 1) {
        const dist = pointSegment(p, poly[i], poly[(i + 1) % poly.length]);
        if (dist < bestDist) [best, bestDist] = [i, dist];
      }
      if (best >= 0 && bestDist * state.view.s < 10) {
        // The press also started a move of the region (pointerdown comes first): the double-click replaces it.
        if (state.drag && state.drag.type === "move") state.drag = null;
        commit(() => poly.splice(best + 1, 0, p));
      }
    }
  }

  function nearEdge(p, poly) {
    return poly.some((a, i) => pointSegment(p, a, poly[(i + 1) % poly.length]) * state.view.s < 8);
  }

  function pointSegment(p, a, b) {
    const dx = b[0] - a[0];
    const dy = b[1] - a[1];
    const len2 = dx * dx + dy * dy;
    const t = len2 ? Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2)) : 0;
    return Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
  }

  // ---------------------------------------------------------------- side panel

  const FIELDS = {
    wall: [["name", "text"], ["start", "pair"], ["end", "pair"], ["elevation", "range"]],
    cylinder: [["name", "text"], ["center", "pair"], ["radius", "num"], ["elevation", "range"]],
    door: [["name", "text"], ["start", "pair"], ["end", "pair"], ["state", "state"]],
    landmark: [["name", "text"], ["kind", "text"], ["position", "pair"], ["elevation", "range"]],
    region: [["name", "text"], ["kind", "kind"], ["cost", "num"], ["polygon", "polygon"]],
    place: [["name", "text"], ["x", "num"], ["y", "num"]],
  };

  function parseNumber(text) {
    const t = String(text).trim();
    const v = Number(t);
    return t !== "" && Number.isFinite(v) ? v : null;
  }

  function input(value, onValue, attrs) {
    const node = document.createElement("input");
    node.value = value === null || value === undefined ? "" : String(value);
    for (const [k, v] of Object.entries(attrs || {})) node.setAttribute(k, v);
    node.addEventListener("change", () => {
      const ok = onValue(node.value);
      node.classList.toggle("invalid", ok === false);
    });
    return node;
  }

  function row(form, labelText, content, field) {
    const wrap = document.createElement("label");
    wrap.className = "row";
    wrap.append(labelText);
    wrap.appendChild(content);
    if (field) wrap.dataset.row = field;
    form.appendChild(wrap);
  }

  function pairInputs(values, optional, onPair, field) {
    const box = document.createElement("span");
    box.className = "pair";
    const a = input(values ? values[0] : "", () => apply(), { "data-field": field + ".0", inputmode: "decimal" });
    const b = input(values ? values[1] : "", () => apply(), { "data-field": field + ".1", inputmode: "decimal" });
    function apply() {
      const x = parseNumber(a.value);
      const y = parseNumber(b.value);
      if (optional && a.value.trim() === "" && b.value.trim() === "") return onPair(null);
      if (x === null || y === null) return false;
      return onPair([x, y]);
    }
    box.append(a, b);
    return box;
  }

  // Edits one field of the selected item as an undoable step.
  function setField(field, value) {
    const sel = state.selection;
    commit((w) => {
      w[sel.col][sel.idx][field] = value;
    });
    return true;
  }

  function refreshPanel() {
    const form = $("item-form");
    const focused = document.activeElement && document.activeElement.getAttribute("data-field");
    form.replaceChildren();
    const item = itemAt(state.selection);
    if (!item) {
      $("item-title").textContent = "Item";
      const p = document.createElement("p");
      p.className = "hint";
      p.textContent = "Select an item, or pick a tool and draw.";
      form.appendChild(p);
      refreshHeader();
      return;
    }
    const kind = kindOf(state.selection.col, item);
    $("item-title").textContent = kind;
    for (const [field, type] of FIELDS[kind]) buildField(form, item, field, type);
    refreshItemProblems();
    refreshHeader();
    if (focused) {
      const again = form.querySelector(`[data-field="${focused}"]`);
      if (again) again.focus();
    }
  }

  function buildField(form, item, field, type) {
    if (type === "text" || type === "kind") {
      const node = input(item[field], (v) => setField(field, v.trim()), { "data-field": field });
      if (type === "kind") node.setAttribute("list", "region-kinds");
      row(form, field, node, field);
    } else if (type === "num") {
      row(form, field, input(item[field], (v) => (parseNumber(v) === null ? false : setField(field, parseNumber(v))), { "data-field": field, inputmode: "decimal" }), field);
    } else if (type === "pair") {
      row(form, field, pairInputs(item[field], false, (p) => setField(field, p), field), field);
    } else if (type === "range") {
      row(form, field, pairInputs(item[field], true, (p) => setField(field, p), field), field);
    } else if (type === "state") {
      const select = document.createElement("select");
      select.setAttribute("data-field", field);
      for (const s of ["open", "closed", "unknown"]) {
        const option = document.createElement("option");
        option.value = option.textContent = s;
        select.appendChild(option);
      }
      select.value = item[field] || "unknown";
      select.addEventListener("change", () => setField(field, select.value));
      row(form, field, select, field);
    } else if (type === "polygon") {
      const area = document.createElement("textarea");
      area.rows = Math.min(Math.max(item.polygon.length, 3), 10);
      area.setAttribute("data-field", field);
      area.value = item.polygon.map((p) => `${p[0]}, ${p[1]}`).join("\n");
      area.addEventListener("change", () => {
        const pts = area.value
          .split("\n")
          .filter((line) => line.trim() !== "")
          .map((line) => line.split(/[,\s]+/).filter((s) => s !== "").map(parseNumber));
        const ok = pts.every((p) => p.length === 2 && p[0] !== null && p[1] !== null);
        area.classList.toggle("invalid", !ok);
        if (ok) setField(field, pts);
      });
      row(form, "corners", area, field);
    }
  }

  // The selected item's problems, under its fields (which are left as they are).
  function refreshItemProblems() {
    const form = $("item-form");
    for (const old of form.querySelectorAll(".item-error")) old.remove();
    const item = itemAt(state.selection);
    if (!item) return;
    for (const problem of state.problems) {
      if (problem.item === item.name) {
        const p = document.createElement("p");
        p.className = "item-error";
        p.textContent = problem.message;
        form.appendChild(p);
      }
    }
  }

  // During a drag only the values change: update them without rebuilding the form.
  function refreshPanelValues() {
    const item = itemAt(state.selection);
    if (!item) return;
    for (const node of $("item-form").querySelectorAll("[data-field]")) {
      const [field, index] = node.getAttribute("data-field").split(".");
      const value = item[field];
      if (field === "polygon") node.value = value.map((p) => `${p[0]}, ${p[1]}`).join("\n");
      else if (index !== undefined) node.value = value ? value[Number(index)] : "";
      else node.value = value;
    }
  }

  function refreshHeader() {
    const form = $("header-form");
    if (form.contains(document.activeElement)) return;
    form.replaceChildren();
    const w = state.world;
    if (!w) return;
    const setHeader = (mutate) => {
      commit(mutate);
      return true;
    };
    row(form, "landscape", input(w.landscape, (v) => setHeader((x) => (x.landscape = v.trim())), { "data-field": "landscape" }));
    row(form, "x from–to", pairInputs(w.bounds[0], false, (p) => setHeader((x) => (x.bounds[0] = p)), "bounds0"));
    row(form, "y from–to", pairInputs(w.bounds[1], false, (p) => setHeader((x) => (x.bounds[1] = p)), "bounds1"));
    row(form, "elevation", pairInputs(w.elevation, true, (p) => setHeader((x) => (x.elevation = p)), "elevation"));
    const headerProblems = state.problems.filter((p) => p.item === null || !findByName(p.item));
    for (const problem of headerProblems) {
      const p = document.createElement("p");
      p.className = "item-error";
      p.textContent = problem.message;
      form.appendChild(p);
    }
  }

  function showProblems(problems) {
    state.problems = problems || [];
    const list = $("problems");
    list.replaceChildren();
    if (!state.problems.length) {
      const li = document.createElement("li");
      li.className = "ok";
      li.textContent = "none";
      list.appendChild(li);
    }
    for (const problem of state.problems) {
      const li = document.createElement("li");
      li.textContent = problem.item ? `${problem.item}: ${problem.message}` : problem.message;
      li.addEventListener("click", () => {
        const sel = findByName(problem.item);
        if (sel) {
          state.selection = sel;
          refreshPanel();
          render();
        }
      });
      list.appendChild(li);
    }
    // An answer from the server can come while the user is typing in a field: rebuilding the fields then
    // would replace the input under the caret (the rest of the text would land in a new one), so only the
    // problem lines are redrawn; the fields show the same data as before.
    refreshItemProblems();
    refreshHeader();
    render();
  }

  // ---------------------------------------------------------------- server

  async function call(path, body) {
    state.requests += 1;
    try {
      const response = await fetch(path, {
        method: body === undefined ? "GET" : "POST",
        headers: body === undefined ? {} : { "Content-Type": "application/json" },
        body: body === undefined ? undefined : JSON.stringify(body),
      });
      let data = {};
      try {
        data = await response.json();
      } catch (err) {
        data = { ok: false, reason: `the server answered ${response.status}` };
      }
      return { status: response.status, data };
    } finally {
      state.requests -= 1;
    }
  }

  // ---------------------------------------------------------------- text view

  function lineOffset(text, line, column) {
    let at = 0;
    for (let l = 1; l < line; l += 1) {
      const next = text.indexOf("\n", at);
      if (next < 0) return text.length;
      at = next + 1;
    }
    return Math.min(text.length, at + Math.max(0, column - 1));
  }

  // Shows the text's first error (line, column, message, the line with a caret) and selects it in the text.
  function showSourceProblems(problems) {
    const box = $("source-error");
    const area = $("source-text");
    box.hidden = false;
    const p = problems && problems[0];
    state.sourceProblem = p || null;
    if (!p) {
      box.className = "ok";
      box.textContent = "no errors: the text reads as a map";
      return;
    }
    box.className = "";
    const lines = area.value.split("\n");
    const source = p.line ? lines[p.line - 1] || "" : "";
    const caret = p.line ? "\n" + source + "\n" + " ".repeat(Math.max(0, p.column - 1)) + "^" : "";
    box.textContent = (p.line ? `line ${p.line}, column ${p.column}: ` : "") + p.message + caret;
    if (p.line) {
      const at = lineOffset(area.value, p.line, p.column);
      area.focus();
      area.setSelectionRange(at, Math.min(area.value.length, at + 1));
      const height = parseFloat(getComputedStyle(area).lineHeight) || 18;
      area.scrollTop = Math.max(0, (p.line - 5) * height);
    }
  }

  function setSourceMode(on) {
    state.sourceMode = on;
    $("source-view").hidden = !on;
    document.querySelector("main").classList.toggle("source-mode", on);
    for (const b of document.querySelectorAll("#toolbar button")) b.disabled = on && b.id !== "text-view";
    $("text-view").disabled = on;
    if (!on) updateButtons();
  }

  async function openSource() {
    if (state.world && worldText() !== state.savedText) {
      setMessage("save or undo the drawing's changes before editing the text", "error");
      return;
    }
    const { status, data } = await call("/api/source");
    if (status !== 200) {
      setMessage("cannot read the map's text: " + (data.reason || `error ${status}`), "error");
      return;
    }
    $("source-text").value = data.text;
    state.sourceBase = data.base;
    state.sourceSaved = data.text;
    $("file-name").textContent = data.file;
    setSourceMode(true);
    showSourceProblems(data.problems);
    setMessage(data.problems.length ? "the map has an error: fix the text, then go back to drawing" : "editing the text");
    state.ready = true;
  }

  async function checkSource() {
    const { data } = await call("/api/parse", { text: $("source-text").value });
    showSourceProblems(data.problems);
    return Boolean(data.ok);
  }

  async function saveSource() {
    const text = $("source-text").value;
    const { status, data } = await call("/api/source", { text, base: state.sourceBase });
    if (status === 200) {
      state.sourceBase = data.base;
      state.sourceSaved = text;
      showSourceProblems([]);
      setMessage(data.unchanged ? "saved (no change)" : `saved ${state.fileName || "the map"}`, "good");
      return true;
    }
    if (status === 422) showSourceProblems(data.problems);
    const why = (data.problems && data.problems[0] && data.problems[0].message) || data.reason || `error ${status}`;
    setMessage("not saved: " + why, "error");
    return false;
  }

  async function backToDrawing() {
    if (!(await checkSource())) {
      setMessage("fix the error first: only a map without errors can be drawn", "error");
      return;
    }
    if ($("source-text").value !== state.sourceSaved && !(await saveSource())) return;
    setSourceMode(false);
    await load();
  }

  async function load() {
    const { status, data } = await call("/api/world");
    if (status === 409 && data.problems && data.problems[0] && data.problems[0].line) {
      await openSource();
      return;
    }
    if (status !== 200) {
      const why = (data.problems && data.problems[0] && data.problems[0].message) || data.reason || `error ${status}`;
      setMessage("cannot load the map: " + why, "error");
      return;
    }
    state.world = data.world;
    state.base = data.base;
    state.savedText = worldText();
    state.fileName = data.file;
    state.planner = Boolean(data.planner);
    state.undo = [];
    state.redo = [];
    state.selection = null;
    $("file-name").textContent = data.file + (data.exists ? "" : " (new)");
    document.title = "ark edit — " + data.file;
    $("tool-plan").hidden = !state.planner;
    $("plan-section").hidden = !state.planner;
    const metricSelect = $("plan-metric");
    metricSelect.replaceChildren();
    for (const m of data.metrics || []) {
      const option = document.createElement("option");
      option.value = option.textContent = m;
      metricSelect.appendChild(option);
    }
    if ((data.metrics || []).includes("shortest")) metricSelect.value = "shortest";
    fit();
    refreshPanel();
    showProblems([]);
    setMessage(data.exists ? "loaded" : "new map: nothing is written until you save");
    state.ready = true;
  }

  let validateTimer = 0;
  function scheduleValidate() {
    clearTimeout(validateTimer);
    validateTimer = setTimeout(validate, 350);
  }

  async function validate() {
    validateTimer = 0;
    const seq = ++state.validateSeq;
    const { data } = await call("/api/validate", { world: state.world });
    if (seq === state.validateSeq) showProblems(data.problems);
  }

  async function save() {
    if (!state.world) return;
    clearTimeout(validateTimer);
    validateTimer = 0;
    state.validateSeq += 1;
    setMessage("saving…");
    const text = worldText();
    const { status, data } = await call("/api/save", { world: state.world, base: state.base });
    if (status === 200) {
      state.base = data.base;
      if (data.world) state.world = data.world; // lengths rounded to the file's unit: show what was written
      state.savedText = data.world ? worldText() : text;
      $("file-name").textContent = state.fileName;
      showProblems([]);
      setMessage(data.unchanged ? "saved (no change)" : `saved ${state.fileName}`, "good");
    } else if (status === 422) {
      showProblems(data.problems);
      setMessage(`not saved: ${data.problems.length} problem(s), shown next to the items`, "error");
    } else {
      const why = (data.problems && data.problems[0] && data.problems[0].message) || data.reason || `error ${status}`;
      setMessage("not saved: " + why, "error");
    }
    render();
  }

  async function planClick(pose) {
    if (!state.planStart) {
      state.planStart = pose;
      state.plan = null;
      $("plan-result").textContent = "now click the goal (drag to set a heading)";
      $("plan-result").className = "hint";
      render();
      return;
    }
    const start = state.planStart;
    state.planStart = null;
    state.plan = { start, goal: pose, result: null };
    $("plan-result").textContent = "planning…";
    render();
    const metric = $("plan-metric").value;
    const { data } = await call("/api/plan", { world: state.world, start, goal: pose, metric });
    if (!state.plan || state.plan.goal !== pose) return; // the map changed meanwhile
    state.plan.result = data;
    if (data.problems) showProblems(data.problems);
    $("plan-result").textContent = planSummary(data);
    $("plan-result").className = data.ok ? "" : "fail";
    render();
  }

  // ---------------------------------------------------------------- tools and keys

  function setTool(tool) {
    if (state.tool === "region" && tool !== "region") state.draft = null;
    state.tool = tool;
    state.planStart = tool === "plan" ? state.planStart : null;
    for (const b of document.querySelectorAll("button.tool")) b.classList.toggle("active", b.dataset.tool === tool);
    svg.className.baseVal = "tool-" + tool;
    render();
  }

  function deleteSelection() {
    const sel = state.selection;
    if (!itemAt(sel)) return;
    state.selection = null;
    commit((w) => w[sel.col].splice(sel.idx, 1));
    refreshPanel();
  }

  let spaceDown = false;
  const KEYS = { v: "select", w: "wall", c: "cylinder", d: "door", r: "region", l: "landmark", p: "place" };

  function onKeyDown(event) {
    const typing = /^(INPUT|TEXTAREA|SELECT)$/.test(event.target.tagName);
    const mod = event.ctrlKey || event.metaKey;
    if (state.sourceMode) {
      if (mod && event.key.toLowerCase() === "s") {
        event.preventDefault();
        saveSource();
      }
      return; // the text view owns the keyboard
    }
    if (mod && event.key.toLowerCase() === "s") {
      event.preventDefault();
      if (typing) event.target.blur();
      save();
      return;
    }
    if (typing) return;
    if (mod && event.key.toLowerCase() === "z") {
      event.preventDefault();
      if (event.shiftKey) redo();
      else undo();
    } else if (mod && event.key.toLowerCase() === "y") {
      event.preventDefault();
      redo();
    } else if (event.key === "Delete" || event.key === "Backspace") {
      event.preventDefault();
      deleteSelection();
    } else if (event.key === "Escape") {
      state.draft = null;
      state.planStart = null;
      state.selection = null;
      refreshPanel();
      render();
    } else if (event.key === "Enter" && state.draft) {
      finishRegion();
    } else if (event.key === " ") {
      spaceDown = true;
      event.preventDefault();
    } else if (!mod && event.key.toLowerCase() === "g") {
      $("snap").checked = !$("snap").checked;
    } else if (!mod && event.key.toLowerCase() === "f") {
      fit();
    } else if (!mod && KEYS[event.key.toLowerCase()]) {
      setTool(KEYS[event.key.toLowerCase()]);
    }
  }

  function init() {
    const kinds = document.createElement("datalist");
    kinds.id = "region-kinds";
    for (const k of ["ramp", "rough"]) {
      const option = document.createElement("option");
      option.value = k;
      kinds.appendChild(option);
    }
    document.body.appendChild(kinds);
    for (const b of document.querySelectorAll("button.tool")) b.addEventListener("click", () => setTool(b.dataset.tool));
    $("undo").addEventListener("click", undo);
    $("redo").addEventListener("click", redo);
    $("delete").addEventListener("click", deleteSelection);
    $("save").addEventListener("click", save);
    $("text-view").addEventListener("click", openSource);
    $("source-check").addEventListener("click", checkSource);
    $("source-save").addEventListener("click", saveSource);
    $("source-back").addEventListener("click", backToDrawing);
    $("fit").addEventListener("click", fit);
    svg.addEventListener("pointerdown", onPointerDown);
    svg.addEventListener("pointermove", onPointerMove);
    svg.addEventListener("pointerup", onPointerUp);
    svg.addEventListener("pointercancel", onPointerUp);
    svg.addEventListener("mousedown", onMouseDown);
    svg.addEventListener("contextmenu", (e) => e.preventDefault());
    svg.addEventListener(
      "wheel",
      (e) => {
        e.preventDefault();
        zoomAt(e.clientX, e.clientY, Math.exp(-e.deltaY * 0.0015));
      },
      { passive: false },
    );
    window.addEventListener("keydown", onKeyDown);
    window.addEventListener("keyup", (e) => {
      if (e.key === " ") spaceDown = false;
    });
    window.addEventListener("resize", render);
    window.addEventListener("beforeunload", (e) => {
      if (state.world && worldText() !== state.savedText) e.preventDefault();
    });
    setTool("select");
    load();
  }

  // A small read-only handle for scripted use (the end-to-end test drives the page with the mouse).
  window.arkEditor = {
    worldToClient,
    isReady: () => state.ready,
    // Idle: loaded, no validation waiting or asked for, no server call out, no drag, nothing left to draw.
    idle: () => state.ready && !validateTimer && !state.requests && !state.drag && !frame,
    world: () => clone(state.world),
    problems: () => clone(state.problems),
    view: () => clone(state.view),
    history: () => ({ undo: state.undo.length, redo: state.redo.length }),
    sourceMode: () => state.sourceMode,
    sourceProblem: () => clone(state.sourceProblem),
  };

  init();
})();
