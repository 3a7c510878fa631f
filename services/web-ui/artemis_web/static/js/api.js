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

/** Every victim, page by page (the hub caps a page at 500). */
export async function allVictims() {
  const items = [];
  for (let offset = 0; ; offset += 500) {
    const page = await getJson(`/victims?limit=500&offset=${offset}`);
    items.push(...page.items);
    if (items.length >= page.total || page.items.length === 0) return items;
  }
}

/** A snapshot needs the bearer header, so it cannot be a plain <img src>: fetch it into a blob URL. */
export async function blobUrl(path) {
  const relative = path.startsWith("/api/v1") ? path.slice("/api/v1".length) : path;
  const response = await request("GET", relative);
  return URL.createObjectURL(await response.blob());
}
