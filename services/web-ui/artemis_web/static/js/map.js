// The site map in the incident's local metric frame (x to the right, y up, metres), drawn in SVG.
//
// World things (site outline, rubble, tracks, the route) live in one group whose transform is the
// view; their strokes do not scale. Markers (victims, robots) are drawn in screen pixels so they
// stay finger-sized at any zoom. Pan and zoom work with one finger, two fingers, a mouse wheel,
// and with the big +/− buttons, because pinching in gloves is unreliable.

import { h, s } from "./dom.js";
import { tagOf, byUrgency, duration, searchRadius, RESPONDER_STATES } from "./format.js";
import { hubNow } from "./api.js";

export const SILENT_AFTER_S = 10; // a robot reports every second; ten missed reports is "silent"
const TRACK_COLOURS = ["#0047b3", "#6a1b9a", "#006d77", "#5d4037"]; // none of them a START colour
const TAP_SLOP_PX = 8;
// What the map says beside a robot's name when it is not searching on its own account.
const MAP_MODE_LABEL = { held: "HELD · ", returning: "RETURNING · ", returned: "AT START · " };
const MIN_PPM = 0.2;
const MAX_PPM = 400;

export class SiteMap {
  constructor(root, store, { onSelectVictim, onRouteFrom }) {
    this.root = root;
    this.store = store;
    this.onSelectVictim = onSelectVictim;
    this.onRouteFrom = onRouteFrom;
    this.view = { cx: 0, cy: 0, ppm: 10 };
    this.userMoved = false; // until the responder pans or zooms, the map keeps everything in view
    this.selectedId = null;
    this.route = null;
    this.picking = false;
    this.pointers = new Map();
    this.gesture = null;

    // Tracks have their own layer: they are extended in place (drawTracks), never redrawn whole.
    this.ground = s("g", { class: "ground" });
    this.trackLayer = s("g", { class: "tracks" });
    this.overlay = s("g", { class: "overlay" });
    this.trackLines = new Map(); // robot_id -> {line, points: the store's array it draws, drawn: how many}
    this.world = s("g", { class: "world" }, this.ground, this.trackLayer, this.overlay);
    // Robots' markers are redrawn every second (their age); victims' are kept and only changed when
    // the victim is, so keyboard focus on one survives both.
    this.robotMarkers = s("g", { class: "robot-markers" });
    this.victimMarkers = s("g", { class: "victim-markers" });
    this.victimNodes = new Map(); // victim id -> {key: what it shows, node}
    this.markers = s("g", { class: "markers" }, this.robotMarkers, this.victimMarkers);
    this.svg = s("svg", { class: "map-svg", role: "img", "aria-label": "Site map" }, this.world, this.markers);
    this.scaleBar = h("div", { class: "scale-bar", "aria-label": "scale" }, h("div", { class: "scale-line" }), h("span", { class: "scale-text" }));
    this.banner = h("div", { class: "map-banner", hidden: true });
    this.routeInfo = h("div", { class: "route-info", hidden: true });
    const tool = (label, title, onclick, extra = {}) =>
      h("button", { type: "button", class: "map-tool", title, "aria-label": title, onclick, ...extra }, label);
    this.routeButton = tool("Route", "Plan the responder route", () => this.toggleRoutePicking(), { class: "map-tool wide", "data-testid": "route-button" });
    this.toolbar = h(
      "div",
      { class: "map-toolbar" },
      tool("+", "Zoom in", () => this.zoomBy(1.6)),
      tool("−", "Zoom out", () => this.zoomBy(1 / 1.6)),
      tool("Fit", "Show the whole site", () => this.fit(true), { class: "map-tool wide" }),
      this.routeButton,
    );
    this.legend = h(
      "div",
      { class: "map-legend" },
      h("span", { class: "legend-track" }, "robot path (clear ground)"),
      h("span", { class: "legend-rubble" }, "rubble"),
    );
    root.replaceChildren(this.svg, this.toolbar, this.scaleBar, this.banner, this.routeInfo, this.legend);

    this.bindGestures();
    new ResizeObserver(() => this.layout()).observe(root);
    store.subscribe((change) => {
      if (change.site || (change.victims && this.selectedId != null)) this.drawWorld();
      else if (change.tracks) this.drawTracks();
      if (change.victims || change.robots || change.site) this.drawMarkers();
      if (!this.userMoved && (change.site || change.victims || change.robots)) this.fit(false);
    });
    // Robots turn grey when silent even if no event arrives: re-judge their age every second.
    setInterval(() => (this.drawRobotMarkers(), this.placeMarkers()), 1000);
  }

  // ---- view -------------------------------------------------------------------------------

  size() {
    return { w: this.root.clientWidth || 1, h: this.root.clientHeight || 1 };
  }

  toScreen(x, y) {
    const { w, h: hgt } = this.size();
    return [(x - this.view.cx) * this.view.ppm + w / 2, -(y - this.view.cy) * this.view.ppm + hgt / 2];
  }

  toWorld(px, py) {
    const { w, h: hgt } = this.size();
    return [(px - w / 2) / this.view.ppm + this.view.cx, -(py - hgt / 2) / this.view.ppm + this.view.cy];
  }

  layout() {
    const { w, h: hgt } = this.size();
    this.svg.setAttribute("viewBox", `0 0 ${w} ${hgt}`);
    if (!this.userMoved) this.fit(false);
    else this.applyView();
  }

  applyView() {
    const { w, h: hgt } = this.size();
    const { cx, cy, ppm } = this.view;
    this.world.setAttribute("transform", `matrix(${ppm} 0 0 ${-ppm} ${w / 2 - cx * ppm} ${hgt / 2 + cy * ppm})`);
    this.placeMarkers();
    this.drawScaleBar();
  }

  bounds() {
    const site = this.store.incident?.site;
    const xs = [];
    const ys = [];
    if (site) xs.push(0, site.width_m), ys.push(0, site.height_m);
    for (const v of this.store.victims.values()) if (v.x_m !== null) xs.push(v.x_m), ys.push(v.y_m);
    for (const r of this.store.robots.values()) if (r.x_m !== null) xs.push(r.x_m), ys.push(r.y_m);
    if (xs.length === 0) return { x0: -10, y0: -10, x1: 10, y1: 10 };
    return { x0: Math.min(...xs), y0: Math.min(...ys), x1: Math.max(...xs), y1: Math.max(...ys) };
  }

  fit(byUser) {
    if (byUser) this.userMoved = false;
    const { x0, y0, x1, y1 } = this.bounds();
    const { w, h: hgt } = this.size();
    // Leave room for the markers' radius, 80 px on the right for the toolbar, and at the bottom for
    // the scale bar and legend (60 px) under a robot's label (45 px below its arrow): robots stand
    // by at their start, often a site corner, and one there was hidden under the scale bar.
    const [top, bottom] = [50, 110];
    const ppm = clamp(Math.min((w - 150) / Math.max(x1 - x0, 4), (hgt - top - bottom) / Math.max(y1 - y0, 4)), MIN_PPM, MAX_PPM);
    this.view = { cx: (x0 + x1) / 2 + 35 / ppm, cy: (y0 + y1) / 2 - (bottom - top) / 2 / ppm, ppm };
    this.applyView();
  }

  zoomBy(factor, px, py) {
    const { w, h: hgt } = this.size();
    const [ax, ay] = [px ?? w / 2, py ?? hgt / 2];
    const [wx, wy] = this.toWorld(ax, ay);
    this.view.ppm = clamp(this.view.ppm * factor, MIN_PPM, MAX_PPM);
    // Keep the world point under the finger (or the centre) where it was.
    this.view.cx = wx - (ax - w / 2) / this.view.ppm;
    this.view.cy = wy + (ay - hgt / 2) / this.view.ppm;
    this.userMoved = true;
    this.applyView();
  }

  centreOn(x, y) {
    this.view.cx = x;
    this.view.cy = y;
    this.view.ppm = Math.max(this.view.ppm, 15);
    this.userMoved = true;
    this.applyView();
  }

  select(victimId) {
    this.selectedId = victimId;
    this.drawWorld();
    this.drawMarkers();
  }

  // ---- gestures ---------------------------------------------------------------------------

  bindGestures() {
    const svg = this.svg;
    const local = (e) => {
      const r = svg.getBoundingClientRect();
      return [e.clientX - r.left, e.clientY - r.top];
    };
    svg.addEventListener("pointerdown", (e) => {
      svg.setPointerCapture(e.pointerId);
      this.pointers.set(e.pointerId, local(e));
      const target = e.target.closest?.("[data-victim-id]");
      this.gesture = {
        start: local(e),
        moved: false,
        victimId: this.pointers.size === 1 && target ? Number(target.dataset.victimId) : null,
        pinch: this.pointers.size === 2 ? this.pinchState() : null,
      };
    });
    svg.addEventListener("pointermove", (e) => {
      if (!this.pointers.has(e.pointerId) || !this.gesture) return;
      const [x, y] = local(e);
      const [px, py] = this.pointers.get(e.pointerId);
      this.pointers.set(e.pointerId, [x, y]);
      if (Math.hypot(x - this.gesture.start[0], y - this.gesture.start[1]) > TAP_SLOP_PX) this.gesture.moved = true;
      if (this.pointers.size === 1 && this.gesture.moved) {
        this.view.cx -= (x - px) / this.view.ppm;
        this.view.cy += (y - py) / this.view.ppm;
        this.userMoved = true;
        this.applyView();
      } else if (this.pointers.size === 2) {
        const now = this.pinchState();
        const before = this.gesture.pinch ?? now;
        this.gesture.pinch = now;
        this.gesture.moved = true;
        this.view.cx -= (now.mx - before.mx) / this.view.ppm;
        this.view.cy += (now.my - before.my) / this.view.ppm;
        this.zoomBy(now.d / Math.max(before.d, 1), now.mx, now.my);
      }
    });
    const end = (e) => {
      if (!this.pointers.has(e.pointerId)) return;
      this.pointers.delete(e.pointerId);
      const g = this.gesture;
      if (this.pointers.size === 0) this.gesture = null;
      if (!g || g.moved || e.type === "pointercancel") return;
      if (g.victimId !== null && !this.picking) this.onSelectVictim(g.victimId);
      else if (this.picking) {
        const [wx, wy] = this.toWorld(...local(e));
        this.stopPicking();
        this.onRouteFrom(wx, wy);
      }
    };
    svg.addEventListener("pointerup", end);
    svg.addEventListener("pointercancel", end);
    svg.addEventListener(
      "wheel",
      (e) => {
        e.preventDefault();
        const [x, y] = local(e);
        this.zoomBy(Math.exp(-e.deltaY / 300), x, y);
      },
      { passive: false },
    );
  }

  pinchState() {
    const [[ax, ay], [bx, by]] = [...this.pointers.values()];
    return { d: Math.hypot(ax - bx, ay - by), mx: (ax + bx) / 2, my: (ay + by) / 2 };
  }

  // ---- the responder route ----------------------------------------------------------------

  toggleRoutePicking() {
    if (this.picking) return this.stopPicking();
    this.picking = true;
    this.routeButton.classList.add("active");
    this.banner.replaceChildren(
      h("span", {}, "Tap your position on the map"),
      h("button", { type: "button", class: "btn", onclick: () => (this.stopPicking(), this.onRouteFrom(0, 0)) }, "From site origin"),
      h("button", { type: "button", class: "btn", onclick: () => this.stopPicking() }, "Cancel"),
    );
    this.banner.hidden = false;
  }

  stopPicking() {
    this.picking = false;
    this.routeButton.classList.remove("active");
    this.banner.hidden = true;
  }

  showRoute(route, error) {
    this.route = error ? null : route;
    if (error) {
      this.routeInfo.replaceChildren(h("span", {}, `Route failed: ${error}`), this.clearRouteButton());
    } else if (route.stops.length === 0) {
      this.routeInfo.replaceChildren(h("span", {}, "Route: nobody is waiting"), this.clearRouteButton());
    } else {
      const order = route.stops.map((st) => `#${st.victim_id}`).join(" → ");
      // A stop no open way reaches (shut in by rubble, as far as the hub knows) is still listed.
      const shut = route.stops.filter((st) => st.reachable === false).map((st) => `#${st.victim_id}`);
      this.routeInfo.replaceChildren(
        h("span", { "data-testid": "route-summary" }, `Route: ${route.stops.length} stops, ${route.total_m.toFixed(0)} m (${route.method}) · ${order}`),
        ...(shut.length ? [h("span", { "data-testid": "route-unreachable" }, ` · no open way known to ${shut.join(", ")}`)] : []),
        this.clearRouteButton(),
      );
    }
    this.routeInfo.hidden = false;
    this.drawWorld();
    this.drawMarkers();
  }

  clearRouteButton() {
    return h("button", { type: "button", class: "btn", onclick: () => this.clearRoute() }, "Clear");
  }

  clearRoute() {
    this.route = null;
    this.routeInfo.hidden = true;
    this.drawWorld();
    this.drawMarkers();
  }

  // ---- drawing ----------------------------------------------------------------------------

  drawWorld() {
    this.ground.replaceChildren(...this.siteParts());
    this.drawTracks();
    this.overlay.replaceChildren(...this.overlayParts());
  }

  siteParts() {
    const parts = [];
    const site = this.store.incident?.site;
    if (site) {
      parts.push(s("rect", { class: "site-outline", x: 0, y: 0, width: site.width_m, height: site.height_m, "vector-effect": "non-scaling-stroke" }));
      for (const o of site.obstacles) {
        parts.push(
          s("rect", {
            class: "rubble",
            x: o.x_min_m,
            y: o.y_min_m,
            width: o.x_max_m - o.x_min_m,
            height: o.y_max_m - o.y_min_m,
            "vector-effect": "non-scaling-stroke",
          }),
        );
      }
    }
    return parts;
  }

  // A track event comes about once a second per robot, for hours: each brings its new points to the
  // line and moves its last one (the store only ever replaces a track's last point), whatever the
  // length of the track behind it.
  drawTracks() {
    const lines = [];
    [...this.store.tracks.keys()].sort().forEach((robotId, i) => {
      const points = this.store.tracks.get(robotId);
      if (points.length < 2) return;
      const drawn = this.trackLine(robotId, points);
      drawn.line.setAttribute("stroke", TRACK_COLOURS[i % TRACK_COLOURS.length]);
      lines.push(drawn.line);
    });
    for (const robotId of this.trackLines.keys()) if (!this.store.tracks.has(robotId)) this.trackLines.delete(robotId);
    // Only a robot's first line (or the last one gone) changes the layer's children.
    const children = this.trackLayer.children;
    if (lines.length !== children.length || lines.some((line, i) => children[i] !== line)) this.trackLayer.replaceChildren(...lines);
  }

  trackLine(robotId, points) {
    let drawn = this.trackLines.get(robotId);
    // A fresh load brings a new array, which may differ anywhere: that one is drawn whole.
    if (!drawn || drawn.points !== points || drawn.drawn > points.length) {
      const line = s("polyline", { class: "track", "data-robot": robotId, "vector-effect": "non-scaling-stroke" });
      drawn = { line, points, drawn: 0 };
      this.trackLines.set(robotId, drawn);
    }
    const list = drawn.line.points;
    if (drawn.drawn > 0) {
      const last = list.getItem(drawn.drawn - 1);
      [last.x, last.y] = [points[drawn.drawn - 1].x_m, points[drawn.drawn - 1].y_m];
    }
    for (let i = drawn.drawn; i < points.length; i++) {
      const point = this.svg.createSVGPoint();
      [point.x, point.y] = [points[i].x_m, points[i].y_m];
      list.appendItem(point);
    }
    drawn.drawn = points.length;
    return drawn;
  }

  overlayParts() {
    const parts = [];
    if (this.route && this.route.stops.length) {
      const pts = routePoints(this.route);
      parts.push(s("polyline", { class: "route", points: pts.map(([x, y]) => `${x},${y}`).join(" "), "vector-effect": "non-scaling-stroke" }));
    }
    const chosen = this.store.victims.get(this.selectedId);
    if (chosen?.x_m != null && searchRadius(chosen)) {
      // Where the person may be, from the robots' own guess of their drift, in metres round the marker.
      const where = { class: "uncertainty", cx: chosen.x_m, cy: chosen.y_m, "vector-effect": "non-scaling-stroke" };
      parts.push(s("circle", { ...where, r: searchRadius(chosen), "data-victim-id": chosen.id }));
    }
    if (chosen?.x_m != null) parts.push(...this.maybeSameLines(chosen));
    return parts;
  }

  // The chosen victim's other reports that may be the same person, joined to it by a dashed line.
  maybeSameLines(chosen) {
    return (this.store.duplicates.get(chosen.id) ?? [])
      .map((id) => this.store.victims.get(id))
      .filter((other) => other?.x_m != null)
      .map((other) =>
        s("line", { class: "maybe-same", "data-testid": "maybe-same", x1: chosen.x_m, y1: chosen.y_m, x2: other.x_m, y2: other.y_m, "vector-effect": "non-scaling-stroke" }),
      );
  }

  drawMarkers() {
    this.drawRobotMarkers();
    this.drawVictimMarkers();
    this.placeMarkers();
  }

  drawRobotMarkers() {
    const nodes = [];
    if (this.route) {
      nodes.push(this.marker(this.route.start_x_m, this.route.start_y_m, s("g", { class: "route-start" }, s("rect", { x: -26, y: -16, width: 52, height: 32, rx: 6 }), s("text", { y: 7 }, "YOU"))));
    }
    const now = hubNow();
    [...this.store.robots.values()].forEach((robot) => {
      if (robot.x_m === null) return;
      const age = (now - Date.parse(robot.last_seen_at)) / 1000;
      const silent = age > SILENT_AFTER_S;
      const heading = (-(robot.yaw_rad ?? 0) * 180) / Math.PI; // y is flipped on screen
      nodes.push(
        this.marker(
          robot.x_m,
          robot.y_m,
          s(
            "g",
            { class: `robot${silent ? " silent" : ""}`, "data-robot-id": robot.robot_id },
            s("g", { transform: `rotate(${heading})` }, s("path", { d: "M 30 0 L -14 -18 L -6 0 L -14 18 Z" })),
            s("text", { class: "robot-label", y: 40 }, `${robot.robot_id} · ${MAP_MODE_LABEL[robot.mode] ?? ""}${silent ? "silent " : ""}${duration(age)}`),
          ),
        ),
      );
    });
    this.robotMarkers.replaceChildren(...nodes);
  }

  drawVictimMarkers() {
    const stopOrder = new Map((this.route?.stops ?? []).map((st, i) => [st.victim_id, i + 1]));
    const victims = [...this.store.victims.values()].filter((v) => v.x_m !== null);
    // The list's order, drawn backwards: the most urgent of those still waiting ends on top where
    // markers overlap, never one a responder has already been to (treated, dead, no one there).
    victims.sort((a, b) => byUrgency(b, a));
    const focusedId = this.victimMarkers.contains(document.activeElement) ? document.activeElement.dataset.victimId : null;
    const nodes = victims.map((v) => this.victimMarker(v, stopOrder.get(v.id)));
    for (const id of this.victimNodes.keys()) if (!this.store.victims.has(id)) this.victimNodes.delete(id);
    placeInOrder(this.victimMarkers, nodes);
    // A marker whose victim changed is a new node: the focus goes to it.
    if (focusedId && !this.victimMarkers.contains(document.activeElement)) {
      this.victimMarkers.querySelector(`[data-victim-id="${focusedId}"]`)?.focus({ preventScroll: true });
    }
  }

  // The victim's marker as drawn before, unless what it shows has changed since.
  victimMarker(v, order) {
    const tag = tagOf(v);
    const done = RESPONDER_STATES.includes(v.state) && v.state !== "deceased";
    const selected = v.id === this.selectedId;
    const key = JSON.stringify([v.x_m, v.y_m, tag.colour, tag.short, tag.label, v.acuity, done, selected, order]);
    const kept = this.victimNodes.get(v.id);
    if (kept?.key === key) return kept.node;
    const node = this.marker(
      v.x_m,
      v.y_m,
      s(
        "g",
        {
          class: `victim tag-${tag.colour}${done ? " done" : ""}${selected ? " selected" : ""}`,
          "data-victim-id": v.id,
          role: "button",
          tabindex: 0,
          "aria-label": `Victim ${v.id}, ${tag.label}${v.acuity ? `, ESI ${v.acuity}` : ""}`,
          onkeydown: (e) => (e.key === "Enter" || e.key === " ") && this.onSelectVictim(v.id),
        },
        selected ? s("circle", { class: "select-ring", r: 31 }) : null,
        s("circle", { class: "halo", r: 25 }),
        s("circle", { class: "body", r: 22 }),
        s("text", { class: "esi", y: 9 }, tag.short),
        order ? s("g", { class: "stop-badge", transform: "translate(22,-22)" }, s("circle", { r: 13 }), s("text", { y: 6 }, String(order))) : null,
      ),
    );
    this.victimNodes.set(v.id, { key, node });
    return node;
  }

  marker(x, y, node) {
    node.dataset.x = x;
    node.dataset.y = y;
    return node;
  }

  placeMarkers() {
    for (const node of [...this.robotMarkers.children, ...this.victimMarkers.children]) {
      const [sx, sy] = this.toScreen(Number(node.dataset.x), Number(node.dataset.y));
      node.setAttribute("transform", `translate(${sx.toFixed(1)},${sy.toFixed(1)})`);
    }
  }

  drawScaleBar() {
    // The longest 1-2-5 length that fits in 160 px.
    const target = 160 / this.view.ppm;
    const power = 10 ** Math.floor(Math.log10(target));
    const length = [5, 2, 1].map((m) => m * power).find((l) => l <= target) ?? power;
    this.scaleBar.querySelector(".scale-line").style.width = `${length * this.view.ppm}px`;
    this.scaleBar.querySelector(".scale-text").textContent = length >= 1 ? `${length} m` : `${Math.round(length * 100)} cm`;
  }
}

// Moves only the nodes out of place: one that stays keeps its focus.
function placeInOrder(parent, nodes) {
  nodes.forEach((node, i) => {
    if (parent.children[i] !== node) parent.insertBefore(node, parent.children[i] ?? null);
  });
  while (parent.children.length > nodes.length) parent.lastElementChild.remove();
}

function clamp(v, lo, hi) {
  return Math.min(hi, Math.max(lo, v));
}

// The route's way as one line: each leg through its waypoints (round the known rubble) where the hub
// gives them, else straight from the stop before (a leg no open way walks is straight too).
function routePoints(route) {
  const pts = [[route.start_x_m, route.start_y_m]];
  for (const st of route.stops) {
    const way = Array.isArray(st.waypoints) && st.waypoints.length >= 2 ? st.waypoints.slice(1, -1) : [];
    pts.push(...way.map((p) => [p.x_m, p.y_m]), [st.x_m, st.y_m]);
  }
  return pts;
}
