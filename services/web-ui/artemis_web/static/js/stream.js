// The hub's change stream over a websocket, resumed from the last processed sequence number.
//
// Protocol (hub #5): connect to /api/v1/stream?after=<seq>&token=<token>; the hub says
// {"kind":"hello","last_seq":N,"log_id":L}, then sends every event with seq > after, in order.
// Reconnecting with the last seq we applied therefore loses nothing, however long we were away.
// log_id names the hub's event log: a new one (a database replaced) means our seqs mean nothing.

const MIN_DELAY_MS = 500;
const MAX_DELAY_MS = 10_000;
const POLICY_VIOLATION = 1008; // the hub refused the token
// A socket that opens onto a dead link, or onto a hub that never greets, would say "connecting"
// for as long as the browser keeps it (minutes): it is given up on and tried again instead.
export const HELLO_TIMEOUT_MS = 10_000;

export class Stream {
  /**
   * @param {object} handlers
   *   onHello(lastSeq, resumed) - called on every (re)connect, before any event of it
   *   onEvent(event)            - one change; lastSeq advances only after it returns
   *   onState(state, detail)    - "connecting" | "live" | "offline" | "refused"; offline's detail:
   *                               {reason, retryAt, loadFailed (true after retryLoad)}
   */
  constructor(token, handlers) {
    this.token = token;
    this.handlers = handlers;
    this.lastSeq = null; // null: never connected, so the hub starts us at "now" and we load REST
    this.logId = null; // the hub's event log that lastSeq counts in
    this.socket = null;
    this.failures = 0;
    this.loadFailures = 0; // loads failed in a row since the last one that succeeded (retryLoad)
    this.timer = null;
    this.stopped = false;
    this.retryAt = null;
  }

  start() {
    this.stopped = false;
    this.connect();
  }

  stop() {
    this.stopped = true;
    clearTimeout(this.timer);
    if (this.socket) this.socket.close(1000, "signed out");
    this.socket = null;
  }

  /** Drop the connection and reconnect now (e.g. a REST probe says the old socket is dead). */
  restart() {
    if (this.stopped) return;
    clearTimeout(this.timer);
    if (this.socket) {
      const old = this.socket;
      this.socket = null;
      old.close(4000, "restart");
    }
    this.connect();
  }

  /**
   * The hub greeted, but the REST load that must follow failed: drop this connection and load again
   * after a back-off. Reconnected at once, a hub that greets but cannot be read was asked again and
   * again within milliseconds, and the failure was never on screen long enough to be read.
   */
  retryLoad(reason) {
    if (this.stopped) return;
    clearTimeout(this.timer);
    const old = this.socket;
    this.socket = null;
    old?.close(4002, "load failed");
    this.lastSeq = null; // nothing was loaded: the next connection must load everything
    this.loadFailures += 1;
    this.failures = this.loadFailures; // every greeting resets failures: the back-off counts loads here
    this.retryLater(reason, { loadFailed: true });
  }

  /** The load after a greeting succeeded: a later failure backs off from the start again. */
  loaded() {
    this.loadFailures = 0;
  }

  connect() {
    this.handlers.onState("connecting", { attempt: this.failures + 1 });
    const scheme = location.protocol === "https:" ? "wss" : "ws";
    const params = new URLSearchParams({ token: this.token });
    const resumed = this.lastSeq !== null;
    if (resumed) params.set("after", String(this.lastSeq));
    const socket = new WebSocket(`${scheme}://${location.host}/api/v1/stream?${params}`);
    this.socket = socket;
    let helloSeen = false;
    const unanswered = setTimeout(() => {
      if (socket !== this.socket || helloSeen) return;
      this.socket = null;
      socket.close(4001, "no greeting");
      this.failures += 1;
      this.retryLater(`no answer from the hub in ${HELLO_TIMEOUT_MS / 1000} s`);
    }, HELLO_TIMEOUT_MS);

    socket.onmessage = (message) => {
      if (socket !== this.socket) return;
      const event = JSON.parse(message.data);
      if (event.kind === "hello") {
        helloSeen = true;
        clearTimeout(unanswered);
        this.failures = 0;
        // A hub with another log, or one shorter than what we processed, was reset (a new
        // database): start over. A log that had no event yet when we first heard of it has none.
        const logId = event.log_id ?? null;
        const replaced = this.logId !== null && logId !== this.logId;
        const reset = resumed && (replaced || event.last_seq < this.lastSeq);
        this.logId = logId;
        if (!resumed || reset) this.lastSeq = event.last_seq;
        this.handlers.onHello(event.last_seq, resumed && !reset);
        this.handlers.onState("live", {});
        return;
      }
      if (typeof event.seq !== "number" || event.seq <= this.lastSeq) return; // a duplicate
      this.handlers.onEvent(event);
      this.lastSeq = event.seq;
    };

    socket.onclose = (close) => {
      clearTimeout(unanswered);
      if (socket !== this.socket || this.stopped) return;
      this.socket = null;
      if (close.code === POLICY_VIOLATION) {
        this.handlers.onState("refused", { reason: close.reason });
        return;
      }
      if (!helloSeen) this.failures += 1;
      this.retryLater(close.reason || `connection lost (${close.code})`);
    };
  }

  retryLater(reason, detail = {}) {
    // Exponential back-off with jitter, so a hub restart is not met by every tablet at once.
    const delay = Math.min(MAX_DELAY_MS, MIN_DELAY_MS * 2 ** Math.min(this.failures, 6)) * (0.75 + Math.random() / 2);
    this.retryAt = Date.now() + delay;
    this.handlers.onState("offline", { reason, retryAt: this.retryAt, ...detail });
    this.timer = setTimeout(() => this.connect(), delay);
  }
}
