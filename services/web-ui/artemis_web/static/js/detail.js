// One victim: what the robots learned, the acuity and why, its history, and the responder actions.

import { h } from "./dom.js";
import { ApiError, blobUrl, getJson, postJson } from "./api.js";
import { CATEGORIES, INTERVIEWS, RESPONDER_STATES, STATES, byUrgency, clockTime, interviewWarning, pct, place, tagOf } from "./format.js";

// START colour a responder most likely means for an ESI level; only a preselection, always editable.
const DEFAULT_CATEGORY = { 1: "immediate", 2: "immediate", 3: "delayed", 4: "minor", 5: "minor" };
const VITALS = [
  ["heart_rate_bpm", "Heart rate", "bpm", 0],
  ["resp_rate_per_min", "Resp. rate", "/min", 0],
  ["spo2_pct", "SpO₂", "%", 0],
  ["systolic_bp_mmhg", "Systolic BP", "mmHg", 0],
  ["diastolic_bp_mmhg", "Diastolic BP", "mmHg", 0],
  ["temperature_c", "Temperature", "°C", 1],
];
const CONFIRM_STATE = { deceased: "Tap again: deceased", not_found: "Tap again: no one here" };
// The second tap must follow the first within this, as for "Return all" (robots.js): a first tap left
// standing would make any later tap on that spot take the person off the route.
const CONFIRM_STATE_MS = 5000;
const PHOTO_FAILED = "Photo not loaded: asked again at the next update";
const SOURCES = {
  model: "Model",
  "responder-confirm": "Responder confirmed",
  "responder-override": "Responder override",
  "merge-carried": "Responder's, from a merged report",
  "merge-undone": "Merge undone",
};

export class VictimDetail {
  constructor(root, store, { onClose, onFollow, onShowOnMap, onUnauthorised }) {
    this.root = root;
    this.store = store;
    this.onClose = onClose;
    this.onFollow = onFollow; // the detail moved to another victim by itself: the selection follows
    this.onShowOnMap = onShowOnMap;
    this.onUnauthorised = onUnauthorised;
    this.victimId = null;
    this.data = null;
    this.snapshotUrl = null;
    this.snapshotPath = null;
    this.snapshotLoad = Promise.resolve(); // the photo on its way for snapshotPath (none yet)
    this.overrideOpen = false;
    this.pendingState = null;
    this.pendingTimer = null;
    // What the responder has typed or chosen survives re-renders (a stream event for this victim
    // re-draws the view, possibly while someone is typing a reason with gloves on).
    this.draft = null; // {acuity, category, reason} while the override form is open
    this.dupReason = "";
    this.mergeOther = "";
    this.stateNote = "";
    this.message = null; // {text, error}
    this.loadSerial = 0;
    this.othersTimer = null;
    this.acting = null; // the victim whose action is on its way to the hub, if one is
    store.subscribe((change) => {
      if (this.victimId === null) return;
      // A full load names no victim, yet the open one may have changed in the gap it fills.
      if (change.reloaded || change.victimIds?.includes(this.victimId)) this.reload();
      else if (change.victimIds) this.reloadSoon(); // another report may now be this person, or no longer: the hub says
    });
  }

  // Other victims change all the time on a busy site: their news is fetched at most every 3 s.
  reloadSoon() {
    if (this.othersTimer !== null) return;
    this.othersTimer = setTimeout(() => {
      this.othersTimer = null;
      if (this.victimId !== null) this.reload();
    }, 3000);
  }

  /** message: what to say at the top of the new victim's detail (why it was opened). */
  async open(victimId, message = null) {
    if (victimId !== this.victimId) {
      this.clearForms();
      this.message = message;
      this.data = null;
    }
    this.victimId = victimId;
    this.root.hidden = false;
    this.render();
    await this.reload();
  }

  close() {
    this.victimId = null;
    this.root.hidden = true;
    this.onClose();
  }

  async reload() {
    const id = this.victimId;
    const serial = ++this.loadSerial;
    try {
      const data = await getJson(`/victims/${id}`);
      if (serial !== this.loadSerial || id !== this.victimId) return; // a newer load won
      if (data.merged_into_id) return this.follow(id, data.merged_into_id);
      this.clearLoadError();
      const unchanged = this.data && JSON.stringify(this.data) === JSON.stringify(data);
      this.data = data;
      // The photo may take long on a poor link: the detail shows without it, the photo follows.
      const path = data.snapshot_url;
      this.loadSnapshot(path).then(() => this.showSnapshot(id, path));
      if (unchanged && !this.dirty) return; // nothing new: leave the view (and any finger on it) alone
    } catch (error) {
      if (error instanceof ApiError && error.unauthorised) return this.onUnauthorised(error.message);
      if (serial === this.loadSerial) this.message = { text: `Could not load victim #${id}: ${error.message}`, error: true, loadError: true };
    }
    if (serial === this.loadSerial) this.render();
  }

  // Left standing, "Could not load" over a detail read since would have a medic doubt what it shows.
  clearLoadError() {
    if (!this.message?.loadError) return;
    this.message = null;
    this.dirty = true;
  }

  // Someone merged the open report into another (on another tablet, or a robot's second report):
  // the person is now that victim. Say so above its detail, and move the list's and map's choice too.
  follow(from, into) {
    this.onFollow(into);
    return this.open(into, { text: `Victim #${from} was merged into #${into}.`, error: false });
  }

  // A reload while the photo is on its way waits for the same answer rather than asking again.
  loadSnapshot(path) {
    if (path !== this.snapshotPath) this.snapshotLoad = this.fetchSnapshot(path);
    return this.snapshotLoad;
  }

  // Into the detail as it stands, in place of its placeholder: a whole redraw could move what a
  // finger is about to tap.
  showSnapshot(id, path) {
    if (id !== this.victimId || path !== this.snapshotPath || !this.snapshotUrl || !this.data) return;
    this.root.querySelector(".snapshot.none")?.replaceWith(this.snapshotImage(this.data));
  }

  snapshotImage(v) {
    return h("img", { class: "snapshot", src: this.snapshotUrl, alt: `Robot snapshot of victim ${v.id}` });
  }

  async fetchSnapshot(path) {
    if (this.snapshotUrl) URL.revokeObjectURL(this.snapshotUrl);
    this.snapshotUrl = null;
    this.snapshotPath = path;
    if (!path) return;
    let url;
    try {
      url = await blobUrl(path);
    } catch {
      // The rest of the detail matters more than the photo; but say so, and ask again at the next
      // update (the same path would otherwise be taken as on its way, for good).
      if (path === this.snapshotPath) {
        this.snapshotPath = null;
        this.root.querySelector(".snapshot.none")?.replaceChildren(PHOTO_FAILED);
      }
      return;
    }
    // Answers arrive in any order: a photo for a victim left meanwhile must not show on the next
    // one's detail (nor a second copy of this one replace the first).
    if (path !== this.snapshotPath || this.snapshotUrl) return URL.revokeObjectURL(url);
    this.snapshotUrl = url;
  }

  async act(path, body, done) {
    // One action at a time. A second tap (a glove, a slow link) while the first is on its way would
    // send it twice: a mark logged twice, or the hub's refusal of the repeat ("already merged", "only
    // a responder's mark can be undone") saying "Not saved" over an action that was saved.
    if (this.acting !== null) {
      this.message =
        this.acting === this.victimId
          ? { text: "Sending: the hub has not answered yet (a second tap is not sent again).", error: false }
          : { text: `Not sent: the action on victim #${this.acting} still waits for the hub's answer. Tap again once it has come.`, error: true };
      this.render();
      return;
    }
    const id = this.victimId;
    this.acting = id;
    let outcome;
    try {
      await postJson(`/victims/${id}/${path}`, body);
      outcome = { text: done, error: false };
    } catch (error) {
      outcome = { text: notSaved(error), error: true };
    } finally {
      this.acting = null;
    }
    if (this.victimId === null) return; // closed meanwhile: nothing on screen to say it on
    this.tell(id, outcome);
    this.dirty = true; // the message changed even if the victim did not
    await this.reload();
  }

  /** The answer to an action on victim ``id``, said on whichever detail is open now. */
  tell(id, outcome) {
    if (id !== this.victimId) {
      // The responder opened another victim meanwhile: say whose action this was ("Marked deceased."
      // over someone else's detail would name the wrong person), and keep what was typed there.
      this.message = { ...outcome, text: `Victim #${id}: ${outcome.text}` };
      return;
    }
    this.message = outcome;
    if (!outcome.error) this.clearForms();
  }

  clearForms() {
    this.overrideOpen = false;
    this.pendingState = null;
    this.draft = null;
    this.dupReason = "";
    this.mergeOther = "";
    this.stateNote = "";
  }

  duplicateHint(d, v, needReason) {
    const other = this.store.victims.get(d.victim_id);
    const tag = other ? tagOf(other) : null;
    const acuity = other ? other.acuity : d.acuity;
    const level = acuity === null || acuity === undefined ? (tag?.label ?? "Not triaged") : `ESI ${acuity}${tag ? ` ${tag.label}` : ""}`;
    const how = d.same_robot ? `the same robot came back (${d.robots.join(", ")})` : `reported by ${d.robots.join(", ")}`;
    const button = (label, path, done) =>
      h(
        "button",
        {
          type: "button",
          class: "btn",
          onclick: () => {
            const text = needReason();
            if (text) this.act(path, { other_victim_id: d.victim_id, reason: text }, done);
          },
        },
        label,
      );
    return h(
      "div",
      { class: "observation possible-duplicate", "data-testid": "possible-duplicate" },
      h("span", {}, `#${d.victim_id} · ${level} · ${d.distance_m.toFixed(1)} m away (one person may be up to ${d.within_m.toFixed(1)} m apart) · ${how}`),
      h(
        "span",
        { class: "actions" },
        button("Same person: merge", "merge", `Victim #${d.victim_id} merged into #${v.id}.`),
        button("Two people", "keep-apart", `#${d.victim_id} and #${v.id} kept apart as two people.`),
      ),
    );
  }

  // ---- rendering ----------------------------------------------------------------------------

  render() {
    this.dirty = false;
    const v = this.data;
    const focusedId = document.activeElement?.id;
    const header = h(
      "div",
      { class: "detail-head" },
      h("h2", { id: "detail-title" }, v ? `Victim #${v.id}` : `Victim #${this.victimId}`),
      h("button", { type: "button", class: "btn close", onclick: () => this.close(), "aria-label": "Close victim detail" }, "✕ Close"),
    );
    if (!v) {
      this.root.replaceChildren(...[header, this.messageBox(), h("p", {}, "Loading…")].filter(Boolean));
      return;
    }
    const scrollTop = this.root.querySelector(".detail-body")?.scrollTop ?? 0;
    const body = h(
      "div",
      { class: "detail-body" },
      this.summarySection(v),
      this.acuitySection(v),
      this.stateSection(v),
      this.interviewSection(v),
      this.vitalsSection(v),
      this.historySection(v),
      this.duplicatesSection(v),
    );
    // The outcome of an action stays in sight above the scrolling part, wherever the button was.
    this.root.replaceChildren(...[header, this.messageBox(), body].filter(Boolean));
    body.scrollTop = scrollTop;
    if (focusedId) document.getElementById(focusedId)?.focus({ preventScroll: true });
  }

  messageBox() {
    if (!this.message) return null;
    return h("p", { class: `message${this.message.error ? " error" : ""}`, role: this.message.error ? "alert" : "status" }, this.message.text);
  }

  summarySection(v) {
    const tag = tagOf(v);
    const photo =
      this.snapshotUrl && this.snapshotPath === v.snapshot_url
        ? this.snapshotImage(v)
        : h("div", { class: "snapshot none" }, v.snapshot_url ? "Loading photo…" : "No photo");
    return h(
      "section",
      { class: "summary" },
      photo,
      h(
        "div",
        { class: "summary-text" },
        h("div", { class: `big-tag tag-${tag.colour}`, "data-testid": "detail-tag" }, h("span", { class: "big-esi" }, tag.short), h("span", {}, tag.label)),
        h("p", {}, h("strong", {}, STATES[v.state])),
        h("p", {}, place(v)),
        h("p", {}, `Found ${clockTime(v.found_at)} · by ${v.robots.join(", ") || "—"}`),
        v.x_m !== null ? h("button", { type: "button", class: "btn", onclick: () => this.onShowOnMap(v) }, "Show on map") : null,
        duplicateWarning(v),
      ),
    );
  }

  acuitySection(v) {
    const latestModel = [...v.assessments].reverse().find((a) => a.source === "model");
    const probs = latestModel?.probabilities;
    const rules = latestModel?.rules_fired ?? [];
    const actions = h(
      "div",
      { class: "actions" },
      h(
        "button",
        {
          type: "button",
          class: "btn primary",
          disabled: v.acuity === null,
          onclick: () => this.act("confirm", { reason: null, acuity: v.acuity }, `Confirmed ESI ${v.acuity}.`),
        },
        v.acuity === null ? "Nothing to confirm" : `Confirm ESI ${v.acuity}`,
      ),
      h(
        "button",
        { type: "button", class: "btn", "aria-expanded": String(this.overrideOpen), onclick: () => ((this.overrideOpen = !this.overrideOpen), (this.draft = null), this.render()) },
        this.overrideOpen ? "Cancel change" : "Change acuity…",
      ),
    );
    return h(
      "section",
      { class: "acuity" },
      h("h3", {}, "Acuity"),
      h(
        "p",
        {},
        v.acuity === null
          ? `Not triaged yet${v.triage_error ? `: ${v.triage_error}` : ""}`
          : `ESI ${v.acuity} · ${CATEGORIES[v.mci_category]?.label ?? v.mci_category} · set by ${v.acuity_source === "responder" ? "a responder" : "the model"}`,
      ),
      probs ? this.probabilityBars(probs, latestModel) : null,
      rules.length ? h("div", { class: "rules" }, h("h4", {}, "Rules that fired"), h("ul", {}, rules.map((r) => h("li", {}, r)))) : null,
      actions,
      this.overrideOpen ? this.overrideForm(v) : null,
    );
  }

  probabilityBars(probs, assessment) {
    const rows = [1, 2, 3, 4, 5].map((level) => {
      const p = probs[level] ?? probs[String(level)] ?? 0;
      const bar = h("span", { class: "prob-bar" });
      bar.style.width = `${Math.round(p * 100)}%`;
      return h("div", { class: "prob-row" }, h("span", { class: "prob-level" }, `ESI ${level}`), h("span", { class: "prob-track" }, bar), h("span", { class: "prob-value" }, pct(p)));
    });
    return h("div", { class: "probs", "data-testid": "probabilities" }, h("h4", {}, `Model ${assessment.model_name ?? ""} ${assessment.model_version ?? ""}`), rows);
  }

  overrideForm(v) {
    this.draft ??= { acuity: v.acuity ?? 1, category: v.mci_category ?? DEFAULT_CATEGORY[v.acuity ?? 1], reason: "" };
    const draft = this.draft;
    const reason = h("textarea", { id: "override-reason", rows: 2, minlength: 3, maxlength: 1000, required: true, placeholder: "Why? (required, kept in the history)" });
    reason.value = draft.reason;
    reason.addEventListener("input", () => (draft.reason = reason.value));
    const error = h("p", { class: "message error", hidden: true, role: "alert" });
    const levelButtons = [1, 2, 3, 4, 5].map((level) =>
      h("button", { type: "button", class: "choice", "data-acuity": level, onclick: () => ((draft.acuity = level), (draft.category = DEFAULT_CATEGORY[level]), refresh()) }, `ESI ${level}`),
    );
    const categoryButtons = Object.entries(CATEGORIES).map(([key, c]) =>
      h("button", { type: "button", class: `choice tag-${c.colour}`, "data-category": key, onclick: () => ((draft.category = key), refresh()) }, c.label),
    );
    const refresh = () => {
      for (const b of levelButtons) b.setAttribute("aria-pressed", String(Number(b.dataset.acuity) === draft.acuity));
      for (const b of categoryButtons) b.setAttribute("aria-pressed", String(b.dataset.category === draft.category));
    };
    refresh();
    const submit = () => {
      const text = reason.value.trim();
      if (text.length < 3) {
        error.textContent = "A reason of at least 3 characters is required.";
        error.hidden = false;
        reason.focus();
        return;
      }
      const { acuity, category } = draft;
      this.act("override", { acuity, mci_category: category, reason: text }, `Acuity set to ESI ${acuity} (${CATEGORIES[category].label}).`);
    };
    return h(
      "div",
      { class: "override-form" },
      h("div", { class: "choices", role: "group", "aria-label": "ESI level" }, levelButtons),
      h("div", { class: "choices", role: "group", "aria-label": "START category" }, categoryButtons),
      h("label", { for: "override-reason" }, "Reason"),
      reason,
      error,
      h("button", { type: "button", class: "btn primary", "data-testid": "override-submit", onclick: submit }, "Save new acuity"),
    );
  }

  stateSection(v) {
    // Optional, and sent with whichever mark is tapped next: "no pulse 14:02", "moved to the blue tent".
    const note = h("input", { type: "text", id: "state-note", maxlength: 500, placeholder: "Note (optional, kept in the history)", autocomplete: "off", "aria-label": "Note for the status change" });
    note.value = this.stateNote;
    note.addEventListener("input", () => (this.stateNote = note.value));
    const noted = () => ({ note: note.value.trim() || null });
    const button = (state) => {
      const current = v.state === state;
      const confirming = this.pendingState === state;
      return h(
        "button",
        {
          type: "button",
          class: `btn state-btn${current ? " current" : ""}${confirming ? " danger" : ""}`,
          "data-state": state,
          disabled: current,
          onclick: () => {
            // Both take the place off the route: one more deliberate tap.
            if (state in CONFIRM_STATE && !confirming) return this.armState(state);
            this.act("state", { state, ...noted() }, `Marked ${STATES[state].toLowerCase()}.`);
          },
        },
        current ? `✓ ${STATES[state]}` : confirming ? CONFIRM_STATE[state] : STATES[state],
      );
    };
    // A mark made by mistake (or a person there after all) is undone here: the victim waits again.
    const undo = RESPONDER_STATES.includes(v.state)
      ? h("button", { type: "button", class: "btn", "data-testid": "reopen", onclick: () => this.act("reopen", noted(), "Back to waiting: on the route again.") }, "Undo: back to waiting")
      : null;
    return h("section", {}, h("h3", {}, "Responder status"), note, h("div", { class: "actions" }, RESPONDER_STATES.map(button), undo));
  }

  // One tap arms a mark that takes the place off the route; it lapses unless confirmed in time.
  armState(state) {
    clearTimeout(this.pendingTimer);
    this.pendingState = state;
    const id = this.victimId;
    this.pendingTimer = setTimeout(() => {
      if (this.pendingState !== state || this.victimId !== id) return;
      this.pendingState = null;
      this.render();
    }, CONFIRM_STATE_MS);
    this.render();
  }

  interviewSection(v) {
    const facts = [
      ["Interview", INTERVIEWS[v.interview]?.label ?? "—"],
      ["Complaint", v.complaint ? `${v.complaint}${v.complaint_category ? ` (${v.complaint_category})` : ""}` : "—"],
      ["Mental status", v.mental_status ?? "—"],
      ["Follows commands", yesNo(v.follows_commands)],
      ["Walks", yesNo(v.ambulatory)],
      ["Injury seen", yesNo(v.injury)],
      ["Age", ageText(v.age_years)],
      ["Pain", v.pain_0_10 === null ? "—" : `${v.pain_0_10} / 10`],
    ];
    const transcript = v.transcripts.map((t) =>
      h(
        "li",
        {},
        h("span", { class: "q" }, `Robot: ${t.question}`),
        h("span", { class: "a" }, t.responded ? `Victim: “${t.recognised_text ?? "(not understood)"}”` : "No response"),
        h("span", { class: "meta" }, `${clockTime(t.created_at)} · ${t.stt_engine}${t.stt_confidence !== null ? ` · confidence ${pct(t.stt_confidence)}` : ""}`),
      ),
    );
    const warning = interviewWarning(v);
    return h(
      "section",
      {},
      h("h3", {}, "What the robot learned"),
      warning ? h("p", { class: "message error", "data-testid": "interview-incomplete" }, `${warning[0].toUpperCase()}${warning.slice(1)}: a “—” below may never have been asked. Ask in person.`) : null,
      h("dl", { class: "facts" }, facts.flatMap(([k, val]) => [h("dt", {}, k), h("dd", {}, val)])),
      h("h4", {}, "Interview"),
      transcript.length ? h("ul", { class: "transcript" }, transcript) : h("p", {}, "No interview recorded."),
    );
  }

  vitalsSection(v) {
    if (!v.vitals.length) return h("section", {}, h("h3", {}, "Vitals"), h("p", {}, "No vitals recorded."));
    const rows = [...v.vitals].reverse().map((r) =>
      h(
        "tr",
        {},
        h("td", {}, clockTime(r.created_at)),
        VITALS.map(([key, , unit, digits]) => h("td", {}, vitalText(r, key, unit, digits))),
        h("td", {}, r.sensor),
      ),
    );
    return h(
      "section",
      {},
      h("h3", {}, "Vitals"),
      h(
        "div",
        { class: "table-wrap" },
        h("table", { class: "vitals" }, h("thead", {}, h("tr", {}, h("th", {}, "Time"), VITALS.map(([, label]) => h("th", {}, label)), h("th", {}, "Sensor"))), h("tbody", {}, rows)),
      ),
    );
  }

  historySection(v) {
    // Acuities and responders' marks in one list, newest first: what happened to this person, when.
    const entries = [
      ...v.assessments.map((a) => ({ at: a.created_at, item: assessmentItem(a) })),
      ...(v.state_changes ?? []).map((c) => ({ at: c.at, item: stateChangeItem(c) })),
    ];
    entries.sort((a, b) => Date.parse(b.at) - Date.parse(a.at));
    return h("section", {}, h("h3", {}, "History"), entries.length ? h("ol", { class: "history" }, entries.map((e) => e.item)) : h("p", {}, "No assessment yet."));
  }

  duplicatesSection(v) {
    const reason = h("input", { type: "text", id: "dup-reason", maxlength: 200, placeholder: "Why? (required)", autocomplete: "off" });
    reason.value = this.dupReason;
    reason.addEventListener("input", () => (this.dupReason = reason.value));
    const needReason = () => {
      const text = reason.value.trim();
      if (text.length >= 3) return text;
      this.message = { text: "Merging or splitting needs a reason of at least 3 characters.", error: true };
      this.render();
      return null;
    };
    const others = this.store
      .sortedVictims(byUrgency)
      .filter((o) => o.id !== v.id)
      .map((o) => ({ o, d: v.x_m !== null && o.x_m !== null ? Math.hypot(o.x_m - v.x_m, o.y_m - v.y_m) : Infinity }))
      .sort((a, b) => a.d - b.d)
      .slice(0, 20);
    const select = h(
      "select",
      { id: "merge-other", "aria-label": "Victim reported twice" },
      h("option", { value: "" }, "Choose the other report…"),
      others.map(({ o, d }) => h("option", { value: o.id }, `#${o.id} · ${tagOf(o).label} · ${Number.isFinite(d) ? `${d.toFixed(1)} m away` : "position unknown"}`)),
    );
    select.value = this.mergeOther;
    select.addEventListener("change", () => (this.mergeOther = select.value));
    const merge = h(
      "button",
      {
        type: "button",
        class: "btn",
        onclick: () => {
          const other = Number(select.value);
          if (!other) return ((this.message = { text: "Choose the other report first.", error: true }), this.render());
          const text = needReason();
          if (text) this.act("merge", { other_victim_id: other, reason: text }, `Victim #${other} merged into #${v.id}.`);
        },
      },
      "Merge into this victim",
    );
    const splits =
      v.observations.length > 1
        ? v.observations.map((o) =>
            h(
              "div",
              { class: "observation" },
              h("span", {}, `${o.robot_id} · ${o.encounter_id} · seen ${clockTime(o.first_seen_at)}`),
              h(
                "button",
                {
                  type: "button",
                  class: "btn",
                  onclick: () => {
                    const text = needReason();
                    if (text) this.act("split", { observation_id: o.id, reason: text }, `Report ${o.encounter_id} split off as a separate person.`);
                  },
                },
                "Split off",
              ),
            ),
          )
        : [h("p", {}, "One report only: nothing to split.")];
    const undos = (v.merges ?? [])
      .filter((m) => m.survivor_id === v.id && !m.undone_at)
      .map((m) =>
        h(
          "div",
          { class: "observation" },
          h("span", {}, `#${m.absorbed_id} merged in by ${m.actor} at ${clockTime(m.at)}: ${m.reason}`),
          h(
            "button",
            {
              type: "button",
              class: "btn",
              onclick: () => {
                const text = needReason();
                if (text) this.act("split", { merge_id: m.id, reason: text }, `Merge undone: #${m.absorbed_id} is separate again.`);
              },
            },
            "Undo merge",
          ),
        ),
      );
    const separated = (v.merges ?? [])
      .filter((m) => m.undone_at)
      .map((m) =>
        h(
          "p",
          { class: "merge-undone" },
          `#${m.absorbed_id} kept apart from #${m.survivor_id} by ${m.undone_by ?? "?"} at ${clockTime(m.undone_at)}` +
            (m.undo_reason ? `: ${m.undo_reason}` : ""),
        ),
      );
    const hints = (v.possible_duplicates ?? []).map((d) => this.duplicateHint(d, v, needReason));
    return h(
      "section",
      { id: "reported-twice" },
      h("h3", {}, "Reported twice?"),
      h("label", { for: "dup-reason" }, "Reason"),
      reason,
      hints.length ? h("h4", {}, "May be the same person") : null,
      hints,
      h("div", { class: "merge-row" }, select, merge),
      h("h4", {}, "Reports of this victim"),
      splits,
      undos.length ? h("h4", {}, "Merged into this victim") : null,
      undos,
      separated.length ? h("h4", {}, "Kept apart") : null,
      separated,
    );
  }
}

// Said at the top, since a person shown twice sends a second medic to someone already cared for.
function duplicateWarning(v) {
  const hints = v.possible_duplicates ?? [];
  if (!hints.length) return null;
  const which = hints.map((d) => `#${d.victim_id} (${d.distance_m.toFixed(1)} m away)`).join(", ");
  return h("p", { class: "dup-warning", "data-testid": "dup-warning" }, `May be reported twice: ${which}. See “Reported twice?” below.`);
}

function assessmentItem(a) {
  return h(
    "li",
    { class: `history-item source-${a.source}`, "data-testid": "history-item" },
    h("span", { class: "history-head" }, `${clockTime(a.created_at)} · ${SOURCES[a.source] ?? a.source} · ESI ${a.acuity} ${CATEGORIES[a.mci_category]?.label ?? a.mci_category}`),
    a.actor ? h("span", {}, `by ${a.actor}`) : null,
    a.reason ? h("span", { class: "history-reason" }, `Reason: ${a.reason}`) : null,
    a.model_name ? h("span", { class: "meta" }, `model ${a.model_name} ${a.model_version ?? ""}`) : null,
    a.rules_fired.length ? h("span", { class: "meta" }, `rules: ${a.rules_fired.join(", ")}`) : null,
  );
}

function stateChangeItem(c) {
  const undone = RESPONDER_STATES.includes(c.from_state) && !RESPONDER_STATES.includes(c.to_state);
  const what = undone ? `Undone: ${STATES[c.from_state]} → ${STATES[c.to_state]}` : `Marked ${STATES[c.to_state] ?? c.to_state}`;
  return h(
    "li",
    { class: "history-item source-state", "data-testid": "history-state" },
    h("span", { class: "history-head" }, `${clockTime(c.at)} · ${what}`),
    h("span", {}, `by ${c.actor}`),
    c.note ? h("span", { class: "history-reason" }, `Note: ${c.note}`) : null,
  );
}

function notSaved(error) {
  if (error instanceof ApiError && error.status === 403) return "Not saved: This token may only read: sign in with a responder token to act.";
  // The hub may have acted on it before the link went quiet: the reload below shows what it has.
  if (error instanceof ApiError && error.timedOut) return `Maybe not saved: ${error.message}. Check the detail below before trying again.`;
  return `Not saved: ${error.message}`;
}

// Completed years, as a medic counts age (7.6 is 7, not 8: JumpSTART's 1 to 8 years turns on it),
// and months under 2 when the age has them: an infant of 0.6 years is not "1 years". An age given in
// whole years (the interview's, the records') says no more than that: 0 is "under 1 year", not "0 months".
function ageText(years) {
  if (years === null || years === undefined) return "—";
  if (Number.isInteger(years)) return years === 0 ? "under 1 year" : `${years} ${years === 1 ? "year" : "years"}`;
  if (years >= 2) return `${Math.floor(years)} years`;
  const months = Math.floor(years * 12);
  return `${months} ${months === 1 ? "month" : "months"}`;
}

function yesNo(value) {
  return value === null || value === undefined ? "—" : value ? "yes" : "no";
}

function vitalText(reading, key, unit, digits) {
  const value = reading[key];
  if (value !== null && value !== undefined) return `${Number(value).toFixed(digits)} ${unit}`;
  const absent = reading.measurements?.[key]?.absent_reason;
  return absent ? `— (${absent.replaceAll("-", " ")})` : "—";
}
