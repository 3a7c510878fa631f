// The fleet strip: each robot's mode, battery, how far off its position may be (twice its own
// 1-sigma) and "last seen", grey once it falls silent, and the command post's orders: hold (stand
// still where you are: medics working there, a hazard) until released, and return (go back to
// where you started: a battery swap, the search is over).

import { h } from "./dom.js";
import { duration, robotRadius } from "./format.js";
import { ApiError, hubNow, postJson } from "./api.js";
import { SILENT_AFTER_S } from "./map.js";

const RETURN_ALL_CONFIRM_MS = 5000;

export class RobotStrip {
  constructor(root, store, { onUnauthorised } = {}) {
    this.root = root;
    this.store = store;
    this.onUnauthorised = onUnauthorised;
    this.views = new Map(); // robot_id -> {chip, text, order, error, button, back}: kept, so a tap is never lost to a redraw
    this.errors = new Map(); // robot_id -> why the last order was not taken
    this.label = h("span", { class: "strip-label" });
    // A hazard (gas, a further collapse): every robot stops with one tap, and goes on with one.
    this.holdAll = h("button", { type: "button", class: "btn danger", "data-testid": "hold-all" }, "Hold all");
    this.releaseAll = h("button", { type: "button", class: "btn", "data-testid": "release-all" }, "Release all");
    // Calling the fleet back ends the search for everyone: it takes a second tap, as "deceased" does.
    this.returnAll = h("button", { type: "button", class: "btn", "data-testid": "return-all" }, "Return all");
    this.returnAllPending = false;
    this.holdAll.addEventListener("click", () => this.order("/robots/hold", null));
    this.releaseAll.addEventListener("click", () => this.order("/robots/release", null));
    this.returnAll.addEventListener("click", () => this.confirmReturnAll());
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
    this.returnAll.hidden = robots.length === 0 || robots.every((r) => r.return_to_start);
    setText(this.returnAll, this.returnAllPending ? "Tap again: all robots back" : "Return all");
    this.returnAll.classList.toggle("danger", this.returnAllPending);
    setText(this.fleetError, this.errors.get(null) ?? "");
    const fleet = [this.holdAll, this.releaseAll, this.returnAll, this.fleetError];
    const order = [this.label, ...fleet, ...robots.map((r) => this.views.get(r.robot_id).chip)];
    const same = order.length === this.root.children.length && order.every((node, i) => this.root.children[i] === node);
    if (!same) this.root.replaceChildren(...order);
  }

  create(robotId) {
    const view = {
      text: h("span", { class: "robot-text" }),
      order: h("span", { class: "robot-order" }),
      error: h("span", { class: "robot-error" }),
      button: h("button", { type: "button", class: "btn robot-hold", "data-testid": `hold-${robotId}` }),
      back: h("button", { type: "button", class: "btn robot-return", "data-testid": `return-${robotId}` }),
    };
    view.button.addEventListener("click", () => this.toggleHold(robotId));
    view.back.addEventListener("click", () => this.toggleReturn(robotId));
    view.chip = h("span", { class: "robot-chip", "data-robot-id": robotId }, h("strong", {}, robotId), view.text, view.order, view.error, view.button, view.back);
    this.views.set(robotId, view);
    return view;
  }

  update(view, r, now) {
    const age = (now - Date.parse(r.last_seen_at)) / 1000;
    const silent = age > SILENT_AFTER_S;
    view.chip.className = `robot-chip${silent ? " silent" : ""}${r.hold ? " held" : ""}`;
    view.chip.dataset.silent = String(silent);
    const radius = robotRadius(r);
    const where = radius ? ` · ±${radius.toFixed(1)} m` : "";
    setText(view.text, ` ${r.mode ?? "?"} · ${r.battery_pct === null ? "—" : `${Math.round(r.battery_pct)}%`}${where} · ${silent ? "SILENT, " : ""}seen ${duration(age)} ago`);
    setText(view.order, orderText(r));
    setText(view.error, [r.last_error, this.errors.get(r.robot_id)].filter(Boolean).map((e) => ` · ${e}`).join(""));
    setText(view.button, r.hold ? "Release" : "Hold");
    view.button.setAttribute("aria-label", r.hold ? `Release robot ${r.robot_id}: it goes on ${r.return_to_start ? "back to its start" : "searching"}` : `Hold robot ${r.robot_id} where it is`);
    setText(view.back, r.return_to_start ? "Search again" : "Return");
    view.back.setAttribute("aria-label", r.return_to_start ? `Robot ${r.robot_id} searches again` : `Call robot ${r.robot_id} back to where it started`);
  }

  toggleHold(robotId) {
    const robot = this.store.robots.get(robotId);
    return this.order(`/robots/${encodeURIComponent(robotId)}/${robot?.hold ? "release" : "hold"}`, robotId);
  }

  toggleReturn(robotId) {
    const robot = this.store.robots.get(robotId);
    return this.order(`/robots/${encodeURIComponent(robotId)}/${robot?.return_to_start ? "search" : "return"}`, robotId);
  }

  // The second tap must follow the first within 5 s: a first tap left standing would make any
  // later tap on that spot call the whole fleet back.
  confirmReturnAll() {
    clearTimeout(this.returnAllTimer);
    if (!this.returnAllPending) {
      this.returnAllPending = true;
      this.returnAllTimer = setTimeout(() => ((this.returnAllPending = false), this.render()), RETURN_ALL_CONFIRM_MS);
      return this.render();
    }
    this.returnAllPending = false;
    return this.order("/robots/return", null);
  }

  takeReply(r) {
    const held = this.store.robots.get(r.robot_id);
    if (!isNewer(held, r)) this.store.robots.set(r.robot_id, { ...held, ...r });
  }

  // robotId null: the whole fleet. The hub answers with the robots as ordered.
  async order(path, robotId) {
    try {
      const updated = await postJson(path, {});
      this.errors.delete(robotId);
      for (const r of Array.isArray(updated) ? updated : [updated]) this.takeReply(r);
    } catch (error) {
      if (error instanceof ApiError && error.status === 401) return this.onUnauthorised?.(error.message);
      const text = error instanceof ApiError && error.status === 403 ? "this token may only read" : error.message;
      this.errors.set(robotId, `order not sent: ${text}`);
    }
    this.render();
  }
}

// The hub's answer to an order is the robot as it was then: a status or another order that the
// stream brought in the meantime is newer, and already holds this order (or one after it).
function isNewer(held, reply) {
  const after = (a, b) => a !== null && a !== undefined && (b === null || b === undefined || Date.parse(a) > Date.parse(b));
  return Boolean(held) && (after(held.last_seen_at, reply.last_seen_at) || after(held.order_at, reply.order_at));
}

// Ordered, and whether the robot has said it obeys (its own status): an order travels by radio.
// A robot may also go back on its own (its battery low, its search done): its mode says so.
// A robot finishes an interview before it obeys (it stands still meanwhile), which takes a minute.
function orderText(r) {
  const by = r.order_by ? ` by ${r.order_by}` : "";
  const waiting = r.mode === "interviewing" ? "waiting for the robot to finish the interview" : "waiting for the robot";
  if (r.hold) {
    const then = r.return_to_start ? ", then back to its start" : "";
    return r.mode === "held" ? ` · HELD${by}${then}` : ` · hold sent${by}, ${waiting}${then}`;
  }
  if (r.return_to_start) {
    if (r.mode === "returned") return ` · BACK AT START${by}`;
    return r.mode === "returning" ? ` · RETURNING${by}` : ` · return sent${by}, ${waiting}`;
  }
  if (r.mode === "returning") return " · going back on its own (battery low or search done)";
  return r.mode === "returned" ? " · back at its start (battery low)" : "";
}

function setText(node, text) {
  if (node.textContent !== text) node.textContent = text;
}
