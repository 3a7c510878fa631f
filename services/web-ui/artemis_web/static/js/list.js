// The incident commander's board (counts per START category) and the victim list: those still
// waiting for a responder first, most urgent first, then those already handled.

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
    // Rows and chips are kept and updated in place (keyed by victim id, as the fleet strip does): a
    // redraw between finger-down and finger-up would otherwise eat the tap, and keyboard focus.
    this.rows = new Map(); // victim id -> {item, button, tag, main, title, what, dup, meta}
    this.empty = h("li", { class: "empty" });
    this.chips = new Map(FILTERS.map((f) => [f, this.chip(f)]));
    filterEl.replaceChildren(...this.chips.values());
    store.subscribe((change) => change.victims && this.render());
    setText(this.empty, emptyText([], store)); // until the first load, which may take long or fail
    listEl.replaceChildren(this.empty);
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
    for (const id of this.rows.keys()) if (!this.store.victims.has(id)) this.rows.delete(id);
    for (const v of shown) this.updateRow(this.rows.get(v.id) ?? this.createRow(v.id), v, now);
    setText(this.empty, emptyText(victims, this.store));
    placeInOrder(this.listEl, shown.length ? shown.map((v) => this.rows.get(v.id).item) : [this.empty]);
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
    for (const [f, chip] of this.chips) {
      chip.classList.toggle("active", f === this.filter);
      chip.setAttribute("aria-pressed", f === this.filter ? "true" : "false");
      setText(chip.lastChild, String(counts[f]));
    }
  }

  chip(f) {
    const onclick = () => {
      this.filter = f;
      this.render();
    };
    const title = f === "all" ? "All victims" : STATES[f];
    return h("button", { type: "button", class: "chip", "data-filter": f, title, onclick }, h("span", {}, CHIP_LABELS[f] ?? STATES[f]), h("b", {}));
  }

  createRow(id) {
    const view = {
      tag: h("span", { "aria-hidden": "true" }),
      title: h("span"),
      what: h("span", { class: "row-what" }),
      dup: h("span", { class: "row-dup", "data-testid": "row-dup" }),
      meta: h("span", { class: "row-meta" }),
    };
    view.main = h("span", { class: "row-main" }, h("span", { class: "row-title" }, h("strong", {}, `#${id}`), view.title), view.what, view.meta);
    view.button = h("button", { type: "button", class: "victim-row", "data-victim-id": id, onclick: () => this.onSelect(id) }, view.tag, view.main);
    view.item = h("li", {}, view.button);
    this.rows.set(id, view);
    return view;
  }

  updateRow(view, v, now) {
    const tag = tagOf(v);
    const found = (now - Date.parse(v.found_at)) / 1000;
    const said = v.complaint || (v.triage_error ? `no acuity: ${v.triage_error}` : "no complaint recorded");
    const warning = interviewWarning(v);
    view.button.className = `victim-row${v.id === this.selectedId ? " selected" : ""}`;
    view.tag.className = `tag tag-${tag.colour}`;
    setText(view.tag, tag.short);
    setText(view.title, ` ${tag.label}${v.acuity ? ` · ESI ${v.acuity}` : ""}${v.acuity_source === "responder" ? " · by responder" : ""}`);
    setText(view.what, warning ? `${said} · ${warning}` : said);
    this.updateDuplicateFlag(view, v);
    setText(view.meta, `${STATES[v.state]} · ${place(v)} · found ${duration(found)} ago`);
  }

  // Shown only while the hub pairs this report with another: absent, not empty, otherwise.
  updateDuplicateFlag(view, v) {
    const others = this.store.duplicates.get(v.id) ?? [];
    setText(view.dup, others.length ? `May be reported twice: ${others.map((id) => `#${id}`).join(", ")}` : "");
    if (!others.length) view.dup.remove();
    else if (!view.dup.isConnected) view.main.insertBefore(view.dup, view.meta);
  }
}

// Before the first load has come (or while it keeps failing) "No victims reported yet" would be untrue.
function emptyText(victims, store) {
  if (victims.length) return "No victim in this state.";
  return store.lastChangeAt === null ? "Victim list not loaded yet." : "No victims reported yet.";
}

/** Make parent's children exactly nodes, in order, moving only those out of place. */
function placeInOrder(parent, nodes) {
  nodes.forEach((node, i) => {
    if (parent.children[i] !== node) parent.insertBefore(node, parent.children[i] ?? null);
  });
  while (parent.children.length > nodes.length) parent.lastElementChild.remove();
}

function setText(node, text) {
  if (node.textContent !== text) node.textContent = text;
}
