// REST calls to the hub through this server's same-origin relay (/api/v1/…).

const TOKEN_KEY = "artemis-token";
// A dead Wi-Fi link neither answers nor fails: without a limit a request (and whatever awaits it,
// the liveness probe, a load) hangs for minutes while the app still says "live". Long enough for a
// 20,000-point track page (~1.5 MB) over a poor site link.
const REQUEST_TIMEOUT_MS = 30_000;

export class ApiError extends Error {
  constructor(status, detail, { timedOut = false } = {}) {
    super(detail);
    this.status = status;
    this.timedOut = timedOut; // no answer in time: the link may be dead, the hub may have acted
  }
  get unauthorised() {
    return this.status === 401 || this.status === 403;
  }
}

// The tablet's clock may be minutes off the hub's; ages ("last seen 40 s ago") use the hub's clock,
// estimated from the Date header of every answer.
let clockOffsetMs = 0;

/** Milliseconds on the hub's clock, now. */
export function hubNow() {
  return Date.now() + clockOffsetMs;
}

export function getToken() {
  return localStorage.getItem(TOKEN_KEY);
}

export function setToken(token) {
  if (token) localStorage.setItem(TOKEN_KEY, token);
  else localStorage.removeItem(TOKEN_KEY);
}

/** The demo prints http://…:8080/#token=…: keep that token on this tablet and drop it from the address. */
export function takeTokenFromAddress() {
  const fromHash = new URLSearchParams(location.hash.slice(1)).get("token");
  if (fromHash) {
    setToken(fromHash);
    history.replaceState(null, "", location.pathname + location.search);
  }
}

async function request(method, path, body, token = getToken(), timeoutMs = REQUEST_TIMEOUT_MS) {
  const headers = { Authorization: `Bearer ${token}` };
  if (body !== undefined) headers["Content-Type"] = "application/json";
  // The same signal bounds reading the body too (fetch rejects a body read once it fires).
  const signal = AbortSignal.timeout(timeoutMs);
  let response;
  try {
    response = await fetch(`/api/v1${path}`, {
      method,
      headers,
      body: body === undefined ? undefined : JSON.stringify(body),
      cache: "no-store",
      signal,
    });
  } catch (error) {
    throw unreachable(error, timeoutMs);
  }
  const date = Date.parse(response.headers.get("date") ?? "");
  if (Number.isFinite(date)) clockOffsetMs = date + 500 - Date.now(); // Date has 1 s resolution
  if (!response.ok) throw new ApiError(response.status, await errorDetail(response));
  return response;
}

function unreachable(error, timeoutMs) {
  if (error.name === "TimeoutError") return new ApiError(0, `no answer from the web server in ${timeoutMs / 1000} s`, { timedOut: true });
  return new ApiError(0, `web server unreachable (${error.message})`);
}

async function errorDetail(response) {
  try {
    const body = await response.json();
    if (typeof body.detail === "string") return body.detail;
    if (Array.isArray(body.detail)) return body.detail.map((d) => `${(d.loc ?? []).slice(1).join(".")}: ${d.msg}`).join("; ");
  } catch {
    /* not JSON: fall through */
  }
  return `the hub answered ${response.status}`;
}

/** options.timeoutMs: a shorter limit than REQUEST_TIMEOUT_MS, for a question that must be quick. */
export async function getJson(path, token, { timeoutMs } = {}) {
  return (await request("GET", path, undefined, token, timeoutMs)).json();
}

export async function postJson(path, body) {
  return (await request("POST", path, body)).json();
}

const VICTIM_PAGE = 500; // the hub's largest page
// The hub pages by offset over an order that moves (most urgent first): a victim whose acuity changes
// between two pages shifts everyone between its old and new place by one, and the one pushed across
// a page's edge was never read. Pages overlap by this many, so that a shift shows (see overlaps).
const VICTIM_OVERLAP = 100;
const VICTIM_READS = 5;

/** Every victim, page by page; read again from the start if the list moved too far meanwhile. */
export async function allVictims() {
  for (let read = 1; ; read += 1) {
    const victims = await readVictimPages();
    if (victims) return victims;
    if (read === VICTIM_READS) throw new Error("the victim list changed too fast to be read");
  }
}

async function readVictimPages() {
  const read = new Map();
  let before = null;
  for (let offset = 0; ; offset += VICTIM_PAGE - VICTIM_OVERLAP) {
    const { items } = await getJson(`/victims?limit=${VICTIM_PAGE}&offset=${offset}`);
    if (before && !overlaps(before, items)) return null;
    for (const v of items) read.set(v.id, v); // the later read is the newer
    if (items.length < VICTIM_PAGE) return [...read.values()];
    before = items;
  }
}

/**
 * Whether nobody unread can lie before `page`: true when one victim of the page before is in it with
 * the same place in the order. Victims whose place did not change keep their order among themselves,
 * so all of them not read yet come after it; one whose place changed comes with its own stream event.
 */
function overlaps(before, page) {
  const now = new Map(page.map((v) => [v.id, orderKey(v)]));
  return before.some((v) => now.get(v.id) === orderKey(v));
}

// What the hub sorts its list by (besides the id, which does not change).
const orderKey = (v) => `${v.acuity}|${v.found_at}`;

/** A snapshot needs the bearer header, so it cannot be a plain <img src>: fetch it into a blob URL. */
export async function blobUrl(path) {
  const relative = path.startsWith("/api/v1") ? path.slice("/api/v1".length) : path;
  const response = await request("GET", relative);
  return URL.createObjectURL(await response.blob());
}
