// What the tablet knows: victims, robots, their tracks and the site, kept current by stream events.

import { allVictims, getJson, hubNow } from "./api.js";
import { RESPONDER_STATES } from "./format.js";

const TRACK_PAGE = 20_000; // the hub's largest page of track points
// A robot reports its pose at up to 15 Hz, for hours: kept as it came, the track outgrows the tablet.
// A point this close to the last one kept adds nothing a responder could walk by, so it is not
// kept, except the newest, which is always the track's end (where the robot is now).
const TRACK_STEP_M = 0.2;

export class Store {
  constructor() {
    this.victims = new Map();
    this.robots = new Map();
    this.tracks = new Map(); // robot_id -> [{t, x_m, y_m, yaw_rad}], oldest first, thinned (addToTrack)
    this.incident = null;
    this.duplicates = new Map(); // victim id -> ids of other reports the hub says may be this person
    this.duplicatesTimer = null;
    this.lastChangeAt = null; // hub time of the last load or event (shown while offline)
    this.listeners = [];
    this.loading = false;
    this.loadSerial = 0; // the newest load() begun (an older one still on its way is superseded)
    this.buffer = []; // events that arrive while the REST state loads, applied after it
  }

  subscribe(listener) {
    this.listeners.push(listener);
  }

  notify(change) {
    for (const listener of this.listeners) listener(change);
  }

  /**
   * Fresh state from REST. Events arriving meanwhile are buffered and applied on top, in order. A load
   * started while another is on its way supersedes it: the older one's answers, even if they come
   * last, and its failure are dropped (it stopped the newer one buffering, and could overwrite it).
   */
  async load() {
    const serial = ++this.loadSerial;
    // Whatever an earlier, failed load buffered is older than the state about to be read: applied on
    // top of it, it would turn back the clock (a victim merged since would be listed alive again).
    this.buffer = [];
    this.loading = true;
    // A first load finds who is there; a later one fills a gap, and a level 1 found in it is news.
    const before = this.lastChangeAt === null ? null : this.victims;
    try {
      if (!(await this.read(() => serial === this.loadSerial))) return;
    } catch (error) {
      if (serial !== this.loadSerial) return;
      throw error;
    } finally {
      if (serial === this.loadSerial) this.loading = false;
    }
    const buffered = this.buffer.splice(0);
    for (const event of buffered) this.apply(event, { quiet: true });
    const alerts = before ? [...this.victims.values()].filter((v) => isNewLevelOne(before.get(v.id), v)) : [];
    // reloaded: whatever changed while the stream was away came in this load, naming no one.
    this.notify({ victims: true, robots: true, tracks: true, site: true, alerts, reloaded: true });
  }

  /** Read everything and take it in, unless `current()` says a newer load began meanwhile. */
  async read(current) {
    const [victims, robots] = await Promise.all([allVictims(), getJson("/robots")]);
    const tracks = await Promise.all(robots.map((r) => fetchTrack(r.robot_id)));
    if (!current()) return false;
    this.victims = new Map(victims.map((v) => [v.id, v]));
    this.robots = new Map(robots.map((r) => [r.robot_id, r]));
    this.tracks = new Map(robots.map((r, i) => [r.robot_id, tracks[i]]));
    await this.loadIncident();
    const duplicates = await this.fetchDuplicates();
    if (!current()) return false;
    this.duplicates = duplicates;
    this.lastChangeAt = new Date(hubNow()).toISOString();
    return true;
  }

  /** The site map is read on every (re)connect, and "site" events keep it current in between. */
  async loadIncident() {
    const incidents = await getJson("/incidents");
    this.incident = pickIncident(incidents, [...this.victims.values(), ...this.robots.values()]);
  }

  /** Which reports may be one person: the hub's pairs, as a map both ways. */
  async fetchDuplicates() {
    if (!this.incident) return new Map();
    try {
      const pairs = await getJson(`/incidents/${encodeURIComponent(this.incident.id)}/possible-duplicates`);
      const map = new Map();
      for (const { victim_ids: [a, b] } of pairs) {
        map.set(a, [...(map.get(a) ?? []), b]);
        map.set(b, [...(map.get(b) ?? []), a]);
      }
      return map;
    } catch {
      return this.duplicates; // a help to the list, not its substance: keep the last answer
    }
  }

  // Any victim's change may make or unmake a pair: asked again at most every 3 s on a busy site.
  duplicatesSoon() {
    if (this.duplicatesTimer !== null) return;
    this.duplicatesTimer = setTimeout(async () => {
      this.duplicatesTimer = null;
      this.duplicates = await this.fetchDuplicates();
      this.notify({ victims: true });
    }, 3000);
  }

  apply(event, { quiet = false } = {}) {
    if (this.loading) {
      this.buffer.push(event);
      return;
    }
    this.lastChangeAt = new Date(hubNow()).toISOString(); // when we heard it, not when it happened
    const change = { alerts: [] };
    const payload = event.payload;
    switch (event.kind) {
      case "victim": {
        const before = this.victims.get(payload.id);
        if (payload.merged_into_id !== null && payload.merged_into_id !== undefined) {
          this.victims.delete(payload.id);
        } else {
          this.victims.set(payload.id, payload);
          if (!quiet && isNewLevelOne(before, payload)) change.alerts.push(payload);
        }
        change.victims = true;
        change.victimIds = [payload.id];
        this.duplicatesSoon();
        break;
      }
      case "robot":
        this.robots.set(payload.robot_id, payload);
        change.robots = true;
        break;
      case "track": {
        const points = this.tracks.get(payload.robot_id) ?? [];
        addToTrack(points, payload.points);
        this.tracks.set(payload.robot_id, points);
        change.tracks = true;
        break;
      }
      case "merge":
        change.victims = true; // both victims' own events follow; this only asks the detail to refresh
        change.victimIds = [payload.survivor_id, payload.absorbed_id];
        break;
      case "site":
        if (this.incident) this.incident = { ...this.incident, site: payload };
        change.site = true;
        break;
      default:
        return; // a kind this version does not know: ignore rather than break
    }
    this.notify(change);
  }

  sortedVictims(compare) {
    return [...this.victims.values()].sort(compare);
  }
}

function isNewLevelOne(before, after) {
  if (after.acuity !== 1 || RESPONDER_STATES.includes(after.state)) return false;
  return !before || before.acuity !== 1;
}

/**
 * Appends `fresh` to `points`, thinned: only the last element is ever replaced (by a newer point
 * within TRACK_STEP_M of the one kept before it), so whoever drew the rest need not draw it again.
 * A point dropped lies within TRACK_STEP_M of a kept one: the path drawn is still where it drove.
 */
export function addToTrack(points, fresh) {
  for (const p of fresh) {
    const n = points.length;
    // Already drawn: a track event buffered during a load whose REST read included its points. Put
    // on again, it drew a line from where the robot is back to where it was, over ground nobody walked.
    // Only older points go: a robot whose clock stepped back dates new poses at its last time.
    if (n > 0 && Date.parse(p.t) < Date.parse(points[n - 1].t)) continue;
    if (n >= 2 && Math.hypot(points[n - 1].x_m - points[n - 2].x_m, points[n - 1].y_m - points[n - 2].y_m) < TRACK_STEP_M) points[n - 1] = p;
    else points.push(p);
  }
  return points;
}

async function fetchTrack(robotId) {
  const points = [];
  let since = null;
  for (;;) {
    const query = new URLSearchParams({ limit: String(TRACK_PAGE) });
    if (since) query.set("since", since);
    const page = await getJson(`/robots/${encodeURIComponent(robotId)}/track?${query}`);
    addToTrack(points, page);
    if (page.length < TRACK_PAGE) return points;
    since = page[page.length - 1].t;
  }
}

/** The hub serves one incident; its victims and robots name it. With none yet, the newest incident. */
function pickIncident(incidents, things) {
  const named = things.find((t) => t.incident_id)?.incident_id;
  return incidents.find((i) => i.id === named) ?? incidents[incidents.length - 1] ?? null;
}
