// The fleet strip: each robot's mode, battery and "last seen", grey once it falls silent, and the
// command post's hold: stand still where you are (medics working there, a hazard) until released.

import { h } from "./dom.js";
import { duration } from "./format.js";
import { ApiError, hubNow, postJson } from "./api.js";
import { SILENT_AFTER_S } from "./map.js";

export class RobotStrip {
  constructor(root, store, { onUnauthorised } = {}) {
    this.root = root;
    this.store = store;
    this.onUnauthorised = onUnauthorised;
    this.views = new Map(); // robot_id -> {chip, text, order, error, button}: kept, so a tap is never lost to a redraw
    this.errors = new Map(); // robot_id -> why the last order was not taken
    this.label = h("span", { class: "strip-label" });
    // A hazard (gas, a further collapse): every robot stops with one tap, and goes on with one.
    this.holdAll = h("button", { type: "button", class: "btn danger", "data-testid": "hold-all" }, "Hold all");
    this.releaseAll = h("button", { type: "button", class: "btn", "data-testid": "release-all" }, "Release all");
    this.holdAll.addEventListener("click", () => this.order("/robots/hold", null));
    this.releaseAll.addEventListener("click", () => this.order("/robots/release", null));
    this.fleetError = h("span", { class: "robot-error" });
    store.subscribe((change) => change.robots && this.render());
    setInterval(() => this.render(), 1000);
  }

  render() {
    const robots = [...this.store.robots.values()].sort((a, b) => a.robot_id.localeCompare(b.robot_id));
    const now = hubNow();
    this.label.textContent = robots.length ? "Robots" : "No robot has reported yet";
    for (const r of robots) this.update(this.views.get(r.robot_id) ?? this.create(r.robot_id), r, now);
    this.holdAll.hidden = robots.length === 0 || robots.every((r) => r.hold);
    this.releaseAll.hidden = !robots.some((r) => r.hold);
    setText(this.fleetError, this.errors.get(null) ?? "");
    const fleet = [this.holdAll, this.releaseAll, this.fleetError];
    const order = [this.label, ...fleet, ...robots.map((r) => this.views.get(r.robot_id).chip)];
    const same = order.length === this.root.children.length && order.every((node, i) => this.root.children[i] === node);
    if (!same) this.root.replaceChildren(...order);
  }

  create(robotId) {
    const view = {
      text: h("span", {}),
      order: h("span", { class: "robot-order" }),
      error: h("span", { class: "robot-error" }),
      button: h("button", { type: "button", class: "btn robot-hold", "data-testid": `hold-${robotId}` }),
    };
    view.button.addEventListener("click", () => this.toggleHold(robotId));
    view.chip = h("span", { class: "robot-chip", "data-robot-id": robotId }, h("strong", {}, robotId), view.text, view.order, view.error, view.button);
    this.views.set(robotId, view);
    return view;
  }

  update(view, r, now) {
    const age = (now - Date.parse(r.last_seen_at)) / 1000;
    const silent = age > SILENT_AFTER_S;
    view.chip.className = `robot-chip${silent ? " silent" : ""}${r.hold ? " held" : ""}`;
    view.chip.dataset.silent = String(silent);
    setText(view.text, ` ${r.mode ?? "?"} · ${r.battery_pct === null ? "—" : `${Math.round(r.battery_pct)}%`} · ${silent ? "SILENT, " : ""}seen ${duration(age)} ago`);
    setText(view.order, holdText(r));
    setText(view.error, [r.last_error, this.errors.get(r.robot_id)].filter(Boolean).map((e) => ` · ${e}`).join(""));
    setText(view.button, r.hold ? "Release" : "Hold");
    view.button.setAttribute("aria-label", r.hold ? `Release robot ${r.robot_id}: it goes on searching` : `Hold robot ${r.robot_id} where it is`);
  }

  toggleHold(robotId) {
    const robot = this.store.robots.get(robotId);
    return this.order(`/robots/${encodeURIComponent(robotId)}/${robot?.hold ? "release" : "hold"}`, robotId);
  }

  // robotId null: the whole fleet. The hub answers with the robots as ordered.
  async order(path, robotId) {
    try {
      const updated = await postJson(path, {});
      this.errors.delete(robotId);
      for (const r of Array.isArray(updated) ? updated : [updated]) {
        this.store.robots.set(r.robot_id, { ...this.store.robots.get(r.robot_id), ...r });
      }
    } catch (error) {
      if (error instanceof ApiError && error.status === 401) return this.onUnauthorised?.(error.message);
      const text = error instanceof ApiError && error.status === 403 ? "this token may only read" : error.message;
      this.errors.set(robotId, `order not sent: ${text}`);
    }
    this.render();
  }
}

// Ordered, and whether the robot has said it obeys (its own status): a hold travels by radio.
function holdText(r) {
  if (!r.hold) return "";
  const by = r.order_by ? ` by ${r.order_by}` : "";
  return r.mode === "held" ? ` · HELD${by}` : ` · hold sent${by}, waiting for the robot`;
}

function setText(node, text) {
  if (node.textContent !== text) node.textContent = text;
}
