// ARTEMIS responders' tablet app: wiring of login, live stream, list, map, detail and alerts.
// Plain ES modules, no build step: it runs from these files on any tablet browser, offline.

import { ApiError, getJson, getToken, setToken, takeTokenFromAddress } from "./js/api.js";
import { $ } from "./js/dom.js";
import { clockTime } from "./js/format.js";
import { Store } from "./js/store.js";
import { Stream } from "./js/stream.js";
import { VictimList } from "./js/list.js";
import { SiteMap } from "./js/map.js";
import { VictimDetail } from "./js/detail.js";
import { Alerts } from "./js/alerts.js";
import { RobotStrip } from "./js/robots.js";

const PROBE_EVERY_MS = 15_000; // a dead Wi-Fi link can leave a websocket looking open for minutes
// The probe's answer is a few hundred bytes: none within this on a link said to be live means it is not.
const PROBE_TIMEOUT_MS = 5_000;

takeTokenFromAddress();
const token = getToken();
if (token) startApp(token);
else showLogin();

function showLogin(error) {
  $("#app").hidden = true;
  $("#login").hidden = false;
  const errorEl = $("#login-error");
  errorEl.hidden = !error;
  errorEl.textContent = error ?? "";
  const input = $("#token-input");
  $("#token-show").onchange = (e) => (input.type = e.target.checked ? "text" : "password");
  $("#login-form").onsubmit = async (e) => {
    e.preventDefault();
    const candidate = input.value.trim();
    $("#login-submit").disabled = true;
    try {
      await getJson("/victims?limit=1", candidate); // the hub says whether this token may read
      setToken(candidate);
      location.reload(); // a clean start with the new identity
    } catch (err) {
      errorEl.textContent = err instanceof ApiError && err.unauthorised ? "Token rejected by the incident server." : `Cannot check the token: ${err.message}`;
      errorEl.hidden = false;
    } finally {
      $("#login-submit").disabled = false;
    }
  };
  input.focus();
}

function signOut() {
  setToken(null);
  location.reload();
}

function startApp(token) {
  $("#login").hidden = true;
  $("#app").hidden = false;
  const store = new Store();
  const connection = $("#connection");
  let stream = null;

  const unauthorised = (message) => {
    if (stream) stream.stop();
    setToken(null);
    showLogin(`Signed out: ${message}`);
  };

  const alerts = new Alerts($("#alerts"), $("#sound"), store, { onShow: (id) => openVictim(id) });
  const list = new VictimList($("#board"), $("#filters"), $("#victims"), store, { onSelect: (id) => openVictim(id) });
  const map = new SiteMap($("#map"), store, {
    onSelectVictim: (id) => openVictim(id),
    onRouteFrom: (x, y) => planRoute(x, y),
  });
  const detail = new VictimDetail($("#detail"), store, {
    onClose: () => {
      list.select(null);
      map.select(null);
    },
    onFollow: (id) => {
      list.select(id);
      map.select(id);
    },
    onShowOnMap: (v) => {
      // The detail covers the map (a sheet in portrait, the map's pane in landscape): hide it,
      // keep the selection, which the map rings (and circles with the robot's uncertainty).
      $("#detail").hidden = true;
      map.centreOn(v.x_m, v.y_m);
    },
    onUnauthorised: unauthorised,
  });
  new RobotStrip($("#robots"), store, { onUnauthorised: unauthorised });
  $("#logout").onclick = () => signOut();

  function openVictim(id) {
    list.select(id);
    map.select(id);
    detail.open(id);
  }

  async function planRoute(x, y) {
    try {
      const incident = store.incident;
      if (!incident) throw new Error("no incident known yet");
      const route = await getJson(`/incidents/${encodeURIComponent(incident.id)}/route?from=${x.toFixed(2)},${y.toFixed(2)}`);
      map.showRoute(route, null);
    } catch (error) {
      map.showRoute(null, error.message);
    }
  }

  store.subscribe((change) => {
    if (change.alerts?.length) alerts.raise(change.alerts);
    if (change.site) $("#incident-name").textContent = store.incident?.name ?? "";
  });

  const stale = $("#stale");
  const setConnection = (state, text, why = null) => {
    connection.dataset.state = state;
    connection.textContent = text;
    // Out-of-date data must look out of date, not only a small pill in the corner. Connecting
    // again after a failed probe can take minutes on a dead link: what is shown is old meanwhile.
    const loaded = store.lastChangeAt !== null;
    stale.hidden = state === "live" || (state === "connecting" && !loaded);
    const asOf = store.lastChangeAt ? ` Last update received ${clockTime(store.lastChangeAt)}.` : "";
    stale.textContent = `Not live: the list and map may be out of date.${asOf}${why ? ` ${why}.` : ""} Reconnecting by itself.`;
    document.body.classList.toggle("not-live", !stale.hidden);
  };
  let countdown = null;

  stream = new Stream(token, {
    onHello: async (_lastSeq, resumed) => {
      try {
        // A fresh start (or a hub with a new database) loads everything; a resume only re-reads the
        // site map, which has no stream event. Events keep flowing into the store's buffer meanwhile.
        if (resumed) await store.loadIncident().then(() => store.notify({ site: true }));
        else await store.load();
        stream.loaded();
      } catch (error) {
        if (error instanceof ApiError && error.unauthorised) return unauthorised(error.message);
        // Even if the link was renewed meanwhile: a connection that resumed builds on this load.
        stream.retryLoad(`Load failed: ${error.message}`);
      }
    },
    onEvent: (event) => store.apply(event),
    onState: (state, info) => {
      clearInterval(countdown);
      if (state === "live") setConnection("live", "● LIVE");
      else if (state === "connecting") setConnection("connecting", "Connecting…");
      else if (state === "refused") unauthorised(info.reason || "token refused");
      else {
        const since = store.lastChangeAt ? ` · data as of ${clockTime(store.lastChangeAt)}` : "";
        const what = info.loadFailed ? "LOAD FAILED" : "OFFLINE";
        const tick = () => {
          const s = Math.max(0, Math.ceil((info.retryAt - Date.now()) / 1000));
          setConnection("offline", `${what} · retry in ${s} s${since}`, info.loadFailed ? info.reason : null);
        };
        tick();
        countdown = setInterval(tick, 500);
      }
    },
  });
  stream.start();

  // Liveness probe, and fresh robot ages from the hub's clock.
  setInterval(async () => {
    if (connection.dataset.state !== "live") return;
    try {
      await getJson("/robots", undefined, { timeoutMs: PROBE_TIMEOUT_MS });
    } catch (error) {
      if (error instanceof ApiError && error.unauthorised) return unauthorised(error.message);
      stream.restart(); // no answer in time counts as no answer: the socket is likely dead too
    }
  }, PROBE_EVERY_MS);
}
