// Wording and colours shared by the list, the map and the detail view.

// START colours (docs/triage-references.md): the tag colours responders already know.
export const CATEGORIES = {
  immediate: { label: "Immediate", colour: "red" },
  delayed: { label: "Delayed", colour: "yellow" },
  minor: { label: "Minor", colour: "green" },
  expectant: { label: "Expectant", colour: "black" },
};

export const STATES = {
  unassessed: "Unassessed",
  awaiting_triage: "Awaiting triage",
  triaged: "Triaged",
  reached: "Reached",
  treated: "Treated",
  transported: "Transported",
  deceased: "Deceased",
  not_found: "No one found",
};

// How far the robot's interview got (InterviewStatus in shared/artemis_shared/messages.py). Short of
// "completed", an unknown answer means "not asked", and a medic must ask in person.
export const INTERVIEWS = {
  completed: { label: "Completed", incomplete: null },
  timed_out: { label: "Ran out of time: the last questions were not asked", incomplete: "interview ran out of time" },
  cut_short: { label: "Cut short (robot stopped): responsiveness not assessed", incomplete: "interview cut short" },
  not_held: { label: "Not held (the robot could not talk with the person): nothing assessed", incomplete: "no interview" },
};

/** A short warning for the list when the interview left questions unasked, else null. */
export function interviewWarning(victim) {
  return INTERVIEWS[victim.interview]?.incomplete ?? null;
}

// Responder-driven states: the person has been reached and is no longer waiting for help.
export const RESPONDER_STATES = ["reached", "treated", "transported", "deceased", "not_found"];

// A responder found no one there (a false detection, or the person moved on): not a casualty.
export const isCasualty = (victim) => victim.state !== "not_found";

/** The tag a victim wears on the map and in the list: START colour class and what it says. */
export function tagOf(victim) {
  if (victim.state === "deceased") return { colour: "black", label: "Deceased", short: "✝" };
  if (victim.state === "not_found") return { colour: "none", label: "No one found", short: "∅" };
  const category = CATEGORIES[victim.mci_category];
  if (!category || victim.acuity === null || victim.acuity === undefined) {
    return { colour: "none", label: "Not triaged", short: "?" };
  }
  return { colour: category.colour, label: category.label, short: String(victim.acuity) };
}

export function metres(value, digits = 1) {
  return value === null || value === undefined ? "—" : `${Number(value).toFixed(digits)} m`;
}

// Where to look: the robots state a 1-sigma in the worst direction, from their pose covariance; a
// circle of twice it holds 86-95% of such errors when the sigma is right (README "Measured").
export function searchRadius(victim) {
  return twoSigma(victim.location_uncertainty_m);
}

// How far off a robot's own position (and so the path it just walked) may be, the same way.
export function robotRadius(robot) {
  return twoSigma(robot.pose_uncertainty_m);
}

function twoSigma(sigma) {
  return sigma ? 2 * sigma : null;
}

export function place(victim) {
  if (victim.x_m === null || victim.x_m === undefined) return "position unknown";
  const radius = searchRadius(victim);
  const within = radius ? ` ±${radius.toFixed(1)} m` : "";
  return `x ${victim.x_m.toFixed(1)} m, y ${victim.y_m.toFixed(1)} m${within}`;
}

export function clockTime(iso) {
  return new Date(iso).toLocaleTimeString([], { hour: "2-digit", minute: "2-digit", second: "2-digit" });
}

/** "45 s", "12 min", "2 h 5 min": ages readable at a glance. */
export function duration(seconds) {
  if (seconds === null || seconds === undefined || !Number.isFinite(seconds)) return "—";
  const s = Math.max(0, Math.round(seconds));
  if (s < 90) return `${s} s`;
  const m = Math.round(s / 60);
  if (m < 90) return `${m} min`;
  return `${Math.floor(m / 60)} h ${m % 60} min`;
}

/** Whether a responder has been to this victim (or found no one there): nobody need go again. */
export const isHandled = (victim) => RESPONDER_STATES.includes(victim.state);

/**
 * Those still waiting for a responder first, handled ones after: an ESI 1 already treated must not
 * stand above an ESI 3 nobody has reached. Within each, the hub's own order (#5): most urgent
 * first, untriaged last, then the earliest found.
 */
export function byUrgency(a, b) {
  if (isHandled(a) !== isHandled(b)) return isHandled(a) ? 1 : -1;
  const aa = a.acuity ?? 99;
  const bb = b.acuity ?? 99;
  if (aa !== bb) return aa - bb;
  const ta = Date.parse(a.found_at);
  const tb = Date.parse(b.found_at);
  if (ta !== tb) return ta - tb;
  return a.id - b.id;
}

export function pct(p) {
  return `${Math.round(p * 100)}%`;
}
