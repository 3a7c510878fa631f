// The fleet strip: each robot's mode, battery and "last seen", grey once it falls silent.

import { h } from "./dom.js";
import { duration } from "./format.js";
import { hubNow } from "./api.js";
import { SILENT_AFTER_S } from "./map.js";

export class RobotStrip {
  constructor(root, store) {
    this.root = root;
    this.store = store;
    store.subscribe((change) => change.robots && this.render());
    setInterval(() => this.render(), 1000);
  }

  render() {
    const robots = [...this.store.robots.values()].sort((a, b) => a.robot_id.localeCompare(b.robot_id));
    const now = hubNow();
    this.root.replaceChildren(
      robots.length ? h("span", { class: "strip-label" }, "Robots") : h("span", { class: "strip-label" }, "No robot has reported yet"),
      ...robots.map((r) => {
        const age = (now - Date.parse(r.last_seen_at)) / 1000;
        const silent = age > SILENT_AFTER_S;
        return h(
          "span",
          { class: `robot-chip${silent ? " silent" : ""}`, "data-robot-id": r.robot_id, "data-silent": String(silent) },
          h("strong", {}, r.robot_id),
          ` ${r.mode ?? "?"} · ${r.battery_pct === null ? "—" : `${Math.round(r.battery_pct)}%`} · ${silent ? "SILENT, " : ""}seen ${duration(age)} ago`,
          r.last_error ? h("span", { class: "robot-error" }, ` · ${r.last_error}`) : null,
        );
      }),
    );
  }
}
