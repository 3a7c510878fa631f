// The incident commander's board (counts per START category) and the victim list, most urgent first.

import { h } from "./dom.js";
import { STATES, byUrgency, duration, interviewWarning, isCasualty, place, tagOf } from "./format.js";
import { hubNow } from "./api.js";

const FILTERS = ["all", "unassessed", "awaiting_triage", "triaged", "reached", "treated", "transported", "deceased", "not_found"];
// Short enough for two rows of chips beside the map at 1280x800; the button's title has the full name.
const CHIP_LABELS = { all: "All", awaiting_triage: "Awaiting", not_found: "No one" };

export class VictimList {
  constructor(boardEl, filterEl, listEl, store, { onSelect }) {
    this.board = boardEl;
    this.filterEl = filterEl;
    this.listEl = listEl;
    this.store = store;
    this.onSelect = onSelect;
    this.filter = "all";
    this.selectedId = null;
    store.subscribe((change) => change.victims && this.render());
    // "found 3 min ago" keeps moving without events.
    setInterval(() => this.render(), 15_000);
  }

  select(id) {
    this.selectedId = id;
    this.render();
  }

  render() {
    const victims = this.store.sortedVictims(byUrgency);
    this.renderBoard(victims);
    this.renderFilters(victims);
    const shown = this.filter === "all" ? victims : victims.filter((v) => v.state === this.filter);
    const now = hubNow();
    this.listEl.replaceChildren(
      ...(shown.length ? shown.map((v) => this.row(v, now)) : [h("li", { class: "empty" }, victims.length ? "No victim in this state." : "No victims reported yet.")]),
    );
  }

  renderBoard(all) {
    const victims = all.filter(isCasualty); // the board counts people, not places found empty
    const counts = { red: 0, yellow: 0, green: 0, black: 0, none: 0 };
    for (const v of victims) counts[tagOf(v).colour] += 1;
    const cell = (colour, label) =>
      h("div", { class: `count tag-${colour}`, "data-testid": `count-${colour}` }, h("span", { class: "count-n" }, String(counts[colour])), h("span", { class: "count-label" }, label));
    this.board.replaceChildren(
      cell("red", "Immediate"),
      cell("yellow", "Delayed"),
      cell("green", "Minor"),
      cell("black", "Expectant / dead"),
      cell("none", "Not triaged"),
      this.totalCell(victims),
    );
  }

  totalCell(victims) {
    const fewest = this.fewest(victims);
    const label = fewest < victims.length ? h("span", { "data-testid": "count-fewest" }, `Total · maybe ${fewest}`) : "Total";
    return h(
      "div",
      { class: "count total", title: fewest < victims.length ? `${fewest} people if every report flagged "May be reported twice" is one person` : "People reported" },
      h("span", { class: "count-n" }, String(victims.length)),
      h("span", { class: "count-label" }, label),
    );
  }

  // The people these reports make if every pair the hub offers is one person (as the hub's
  // GET /incidents/{id}/casualties counts people_at_fewest): each connected group is one.
  fewest(victims) {
    const ids = new Set(victims.map((v) => v.id));
    const seen = new Set();
    let groups = 0;
    for (const id of ids) {
      if (seen.has(id)) continue;
      groups += 1;
      const stack = [id];
      while (stack.length) {
        const next = stack.pop();
        if (seen.has(next)) continue;
        seen.add(next);
        stack.push(...(this.store.duplicates.get(next) ?? []).filter((o) => ids.has(o)));
      }
    }
    return groups;
  }

  renderFilters(victims) {
    const counts = Object.fromEntries(FILTERS.map((f) => [f, 0]));
    counts.all = victims.length;
    for (const v of victims) counts[v.state] = (counts[v.state] ?? 0) + 1;
    this.filterEl.replaceChildren(
      ...FILTERS.map((f) =>
        h(
          "button",
          {
            type: "button",
            class: `chip${f === this.filter ? " active" : ""}`,
            "aria-pressed": f === this.filter ? "true" : "false",
            "data-filter": f,
            title: f === "all" ? "All victims" : STATES[f],
            onclick: () => {
              this.filter = f;
              this.render();
            },
          },
          h("span", {}, CHIP_LABELS[f] ?? STATES[f]),
          h("b", {}, String(counts[f])),
        ),
      ),
    );
  }

  duplicateFlag(v) {
    const others = this.store.duplicates.get(v.id);
    if (!others?.length) return null;
    return h("span", { class: "row-dup", "data-testid": "row-dup" }, `May be reported twice: ${others.map((id) => `#${id}`).join(", ")}`);
  }

  row(v, now) {
    const tag = tagOf(v);
    const found = (now - Date.parse(v.found_at)) / 1000;
    const said = v.complaint || (v.triage_error ? `no acuity: ${v.triage_error}` : "no complaint recorded");
    const warning = interviewWarning(v);
    const what = warning ? `${said} · ${warning}` : said;
    return h(
      "li",
      {},
      h(
        "button",
        {
          type: "button",
          class: `victim-row${v.id === this.selectedId ? " selected" : ""}`,
          "data-victim-id": v.id,
          onclick: () => this.onSelect(v.id),
        },
        h("span", { class: `tag tag-${tag.colour}`, "aria-hidden": "true" }, tag.short),
        h(
          "span",
          { class: "row-main" },
          h("span", { class: "row-title" }, h("strong", {}, `#${v.id}`), ` ${tag.label}`, v.acuity ? ` · ESI ${v.acuity}` : "", v.acuity_source === "responder" ? " · by responder" : ""),
          h("span", { class: "row-what" }, what),
          this.duplicateFlag(v),
          h("span", { class: "row-meta" }, `${STATES[v.state]} · ${place(v)} · found ${duration(found)} ago`),
        ),
      ),
    );
  }
}
