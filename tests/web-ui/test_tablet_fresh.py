"""What the tablet shows after a gap is what is true now: a load that failed once, a full reload with a
victim's detail open, a long list read page by page while it moves, and ages on the hub's clock.

A module of its own (its own hub): its overrides would change the order the other modules' tests check.
"""

import json
import re
import time
from typing import Any

import pytest
from helpers.hub import RESPONDER
from helpers.processes import wait_until
from helpers.tablet import LANDSCAPE, LIVE, STREAM_S, open_app, open_victim

pytestmark = [pytest.mark.browser, pytest.mark.e2e, pytest.mark.timeout(90)]


# A hub's list of 700 (more than one page), in its order, served to the tablet's own paging code; between
# the first page and the next, `change` happens to it (as a responder's override or a merge would).
PAGED_LIST = """async (change) => {
  const { allVictims } = await import("./js/api.js");
  let victims = Array.from({ length: 700 }, (_, i) => ({
    id: i + 1, acuity: i < 600 ? 2 : 3, found_at: new Date(Date.UTC(2026, 0, 1, 0, 0, i)).toISOString(),
  }));
  const order = (a, b) => a.acuity - b.acuity || a.found_at.localeCompare(b.found_at) || a.id - b.id;
  const changes = {
    "acuity": () => (victims.find((v) => v.id === 10).acuity = 5), // #10 goes to the end
    "merges": () => (victims = victims.filter((v) => v.id > 150)), // 150 merged away at once
  };
  let pages = 0;
  const real = window.fetch;
  window.fetch = async (url, init) => {
    const u = new URL(url, location.href);
    if (u.pathname !== "/api/v1/victims") return real(url, init);
    if (pages++ === 1) changes[change]();
    const [limit, offset] = [Number(u.searchParams.get("limit")), Number(u.searchParams.get("offset"))];
    const items = [...victims].sort(order).slice(offset, offset + limit);
    return new Response(JSON.stringify({ items, total: victims.length, limit, offset }), { status: 200 });
  };
  try {
    const read = await allVictims();
    return { read: read.map((v) => v.id), hub: victims.map((v) => v.id) };
  } finally {
    window.fetch = real;
  }
}"""


@pytest.mark.parametrize("change", ["acuity", "merges"])
def test_a_long_list_read_page_by_page_while_it_moves_misses_no_one(
    site: Any, new_page: Any, change: str
) -> None:
    """Paged by offset over a moving order: #10's new acuity moved #501 onto the first page after it was
    read, and #501 was listed nowhere (150 merged away moved 150 people so)."""
    site.victim("r1", "ada", 1, 1, complaint="my arm hurts")
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    result = page.evaluate(PAGED_LIST, change)
    assert set(result["hub"]) - set(result["read"]) == set()


class GapRelay:
    """The stream through the test: it can go quiet (losing what the hub says), and every connection after
    the first reaches "another database", so the tablet loads everything afresh (a full reload)."""

    def __init__(self, page: Any) -> None:
        self.page = page
        self.sockets: list[Any] = []
        self.on = True
        self.dropped: list[dict[str, Any]] = []
        page.route_web_socket(re.compile(r"/api/v1/stream"), self.connect)

    def connect(self, ws: Any) -> None:
        replaced = bool(self.sockets)

        def hub_says(message: str | bytes) -> None:
            event = json.loads(message)
            if not self.on:
                self.dropped.append(event)
                return
            if replaced and event["kind"] == "hello":
                event["log_id"] = "1@another-database"
            ws.send(json.dumps(event))

        ws.connect_to_server().on_message(hub_says)
        self.sockets.append(ws)

    def lose(self, victim_id: int) -> None:
        """Wait until the hub's news of this victim was lost on the quiet link."""

        def lost() -> bool:
            self.page.evaluate("true")  # lets Playwright run the relay above
            return any(e["kind"] == "victim" and e["payload"]["id"] == victim_id for e in self.dropped)

        wait_until(lost, STREAM_S, f"the news of victim {victim_id} to be lost")

    def reload(self) -> None:
        """The link comes back: the tablet reconnects and, the log being another, loads everything."""
        self.on = True
        self.sockets[-1].close()


def test_a_full_reload_reads_the_open_victims_detail_again(site: Any, new_page: Any) -> None:
    """The detail was read again only on a stream event naming its victim: after a full reload (here,
    a hub whose database was replaced) it showed the acuity from before the gap."""
    victim = site.victim("r1", "bea", 5, 5, complaint="my foot hurts")
    page = new_page(*LANDSCAPE)
    relay = GapRelay(page)
    open_app(page, site)
    tag = open_victim(page, victim).locator("[data-testid=detail-tag]")
    assert "Not triaged" in tag.inner_text()
    relay.on = False  # the link goes quiet while a responder elsewhere triages
    site.override(victim, 1, "immediate", "not breathing after airway opened")
    relay.lose(victim)
    relay.reload()
    row = page.locator(f'.victim-row[data-victim-id="{victim}"]')
    row.locator(".row-title", has_text="ESI 1").wait_for()  # the list, loaded afresh, has it
    tag.locator("text=Immediate").wait_for(timeout=STREAM_S * 1000)


def test_a_level_one_that_came_in_a_gap_is_alerted_after_the_full_reload(site: Any, new_page: Any) -> None:
    """A full reload took in victims quietly: a level 1 the stream missed raised no alert, ever."""
    site.victim("r1", "eve", 17, 5, complaint="my wrist hurts")
    page = new_page(*LANDSCAPE)
    relay = GapRelay(page)
    open_app(page, site)
    relay.on = False
    found = site.victim("r1", "fay", 21, 5, complaint="I cannot breathe")
    site.override(found, 1, "immediate", "airway obstructed")
    relay.lose(found)
    assert page.locator("[data-testid=alert]").count() == 0
    relay.reload()
    page.locator(f'.victim-row[data-victim-id="{found}"]').wait_for()
    page.locator("[data-testid=alert]", has_text=f"victim #{found}").wait_for()


def test_a_detail_that_failed_to_load_once_says_so_no_longer_once_it_loads(site: Any, new_page: Any) -> None:
    """ "Could not load victim #…" stayed over the detail after the next read of it succeeded."""
    victim = site.victim("r1", "cai", 9, 5, complaint="my back hurts")
    page = new_page(*LANDSCAPE)
    failing = {"once": False}

    def detail_read(route: Any) -> None:
        if failing["once"]:
            failing["once"] = False
            route.fulfill(status=502, json={"detail": "hub unreachable: ConnectError"})
        else:
            route.continue_()

    page.route(re.compile(rf"/api/v1/victims/{victim}$"), detail_read)
    open_app(page, site)
    detail = open_victim(page, victim)
    failing["once"] = True
    site.override(victim, 2, "immediate", "pale and sweating")  # its event has the detail read again
    detail.locator(".message", has_text=f"Could not load victim #{victim}").wait_for()
    site.override(victim, 1, "immediate", "now unresponsive")
    detail.locator("[data-testid=detail-tag]", has_text="1").wait_for()
    detail.locator(".message").wait_for(state="detached")


def test_a_load_that_fails_says_so_until_one_succeeds_and_is_tried_again_after_a_pause(
    site: Any, new_page: Any
) -> None:
    """A failed load reconnected at once: "Load failed" was replaced within the same task (never drawn),
    the tablet said LIVE over an empty list ("No victims reported yet"), and asked the hub again and
    again within milliseconds."""
    victim = site.victim("r1", "dan", 13, 5, complaint="my ribs hurt")
    page = new_page(*LANDSCAPE)
    asked: list[float] = []

    def robots(route: Any) -> None:
        asked.append(time.monotonic())
        if len(asked) <= 2:
            route.fulfill(status=502, json={"detail": "hub unreachable: ConnectError"})
        else:
            route.continue_()

    page.route("**/api/v1/robots", robots)
    page.goto(f"{site.web_url}/#token={RESPONDER}")
    page.locator("#connection", has_text="LOAD FAILED").wait_for()
    assert "Load failed: hub unreachable: ConnectError" in page.locator("#stale").inner_text()
    assert page.locator("#victims").inner_text() == "Victim list not loaded yet."
    page.locator(f'.victim-row[data-victim-id="{victim}"]').wait_for(timeout=STREAM_S * 1000)
    page.locator("#connection", has_text=LIVE).wait_for()
    page.locator("#stale").wait_for(state="hidden")
    assert len(asked) == 3 and asked[1] - asked[0] > 0.3 and asked[2] - asked[1] > 0.3


# Two full loads on their way at once (a reconnect while the first was loading): the first, answered last
# or failing last, came after the second, which had the newer state.
TWO_LOADS = """async (older) => {
  const { Store } = await import("./js/store.js");
  const store = new Store();
  let release;
  const gate = new Promise((resolve) => (release = resolve));
  const victim = (id) => ({ id, acuity: 3, found_at: "2026-01-01T00:00:00Z", state: "triaged" });
  const json = (body, status = 200) => new Response(JSON.stringify(body), { status });
  let reads = 0;
  const real = window.fetch;
  window.fetch = async (url, init) => {
    const path = new URL(url, location.href).pathname;
    if (path === "/api/v1/robots" || path === "/api/v1/incidents") return json([]);
    if (path !== "/api/v1/victims") return real(url, init);
    if (reads++ > 0) return json({ items: [victim(2)], total: 1, limit: 500, offset: 0 });
    await gate; // the first load's read, answered after the second load is done
    if (older === "fails") return json({ detail: "hub busy" }, 503);
    return json({ items: [victim(1)], total: 1, limit: 500, offset: 0 });
  };
  try {
    const first = store.load();
    await store.load();
    release();
    const error = await first.then(() => null, (e) => String(e));
    return { ids: [...store.victims.keys()], loading: store.loading, error };
  } finally {
    window.fetch = real;
  }
}"""


@pytest.mark.parametrize("older", ["answers", "fails"])
def test_a_load_superseded_by_a_newer_one_leaves_the_newer_state(
    site: Any, new_page: Any, older: str
) -> None:
    """The older load's late answer overwrote the newer list (a victim merged meanwhile listed again), and
    its late failure had the app drop the connection the newer load was built on."""
    site.victim("r1", "ada", 1, 1, complaint="my arm hurts")
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    result = page.evaluate(TWO_LOADS, older)
    assert result == {"ids": [2], "loading": False, "error": None}
