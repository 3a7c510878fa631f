"""The responders' tablet app in real headless Chromium against the real incident server (issue #8).

One hub and one web relay serve the whole module; the tests run in file order and build on each
other's data (a live victim, an override), which is how a shift on one tablet goes too.
"""

import json
import re
from dataclasses import dataclass
from typing import Any

import pytest
from helpers.hub import RESPONDER, bearer
from helpers.processes import wait_until

from artemis_shared.messages import InterviewStatus, Measurement, RobotMode, VitalsReading

pytestmark = [pytest.mark.browser, pytest.mark.e2e, pytest.mark.timeout(90)]

LANDSCAPE = (1280, 800)
PORTRAIT = (800, 1280)
LIVE = "● LIVE"
# A responder has been there (format.js RESPONDER_STATES): the list puts these after those waiting.
HANDLED = {"reached", "treated", "transported", "deceased", "not_found"}
# What the hub's news may take to reach the tablet (hub, relay, websocket, a redraw) on a slow, loaded
# host: the same bound as the pages' own waits (the context's default timeout).
STREAM_S = 10


@dataclass
class Seeded:
    a: int  # heart rate 128: the model (stand-in) says ESI 3
    b: int  # responder: ESI 1
    c: int  # responder: ESI 2
    d: int  # untriaged, found before e
    e: int  # untriaged


@pytest.fixture(scope="module")
def seeded(site: Any) -> Seeded:
    response = site.http.put(
        "/api/v1/incidents/inc/site", json=site.SITE, headers={"Authorization": f"Bearer {site.ADMIN}"}
    )
    assert response.status_code == 200, response.text
    site.track("r1", [(1, 1), (4, 2), (5, 3), (11, 3), (12, 12), (14, 15), (20, 12), (24, 8)], ago_s=5)
    site.status("r1", 24, 8, 0.6)
    site.track("r2", [(28, 2), (20, 3), (19, 4)], ago_s=120)
    site.status("r2", 19, 4, 3.14, ago_s=60)  # silent for a minute: must show grey
    a = site.victim("r1", "alice", 4, 3, ago_s=300, complaint="my chest hurts", heart_rate=128, snapshot=True)
    b = site.victim("r1", "bob", 12, 15, ago_s=290, complaint="my leg is trapped")
    c = site.victim("r1", "carol", 25, 8, ago_s=280, complaint="I cannot breathe well")
    d = site.victim("r2", "dave", 20, 4, ago_s=270)
    e = site.victim("r1", "erin", 3, 17, ago_s=260, complaint="headache")
    site.override(b, 1, "immediate", "crushed leg, heavy bleeding")
    site.override(c, 2, "immediate", "laboured breathing on scene")
    wait_until(lambda: site.victim_detail(a)["acuity"] == 3, 20, "the model's acuity for victim a")
    return Seeded(a, b, c, d, e)


def open_app(page: Any, site: Any, *, login: bool = False) -> None:
    if login:
        page.goto(site.web_url + "/")
        page.locator("#login").wait_for(state="visible")
        page.fill("#token-input", RESPONDER)
        page.click("#login-submit")
    else:
        page.goto(f"{site.web_url}/#token={RESPONDER}")
    page.locator("#connection", has_text=LIVE).wait_for()
    page.locator(".victim-row").first.wait_for()


def list_ids(page: Any) -> list[int]:
    return [int(x) for x in page.locator(".victim-row").evaluate_all("rs => rs.map(r => r.dataset.victimId)")]


def wait_list(page: Any, site: Any, check: Any, what: str, timeout_s: float = STREAM_S) -> None:
    """Wait until check(list ids) holds; on failure say what the tablet and the hub had."""
    try:
        wait_until(lambda: check(list_ids(page)), timeout_s, what)
    except pytest.fail.Exception:
        hub = [(v["id"], v["acuity"], v["state"]) for v in site.victims()]
        pytest.fail(f"{what}: the tablet lists {list_ids(page)}, the hub has {hub}")


def scroll_to(locator: Any) -> None:
    """Scroll a node of the victim detail into view. Every reload that brings news re-draws the
    whole detail (a stream event, an action's own reload), and scroll_into_view_if_needed fails on
    a node detached after it was found: each try finds the node anew, until one was still there."""
    wait_until(
        lambda: locator.evaluate("el => (el.scrollIntoView({ block: 'nearest' }), el.isConnected)"),
        STREAM_S,
        f"{locator} to stay in the detail while it is scrolled to",
    )


def tablet_order(victims: list[dict[str, Any]]) -> list[int]:
    """The hub's order (most urgent first) with those already handled moved after those waiting."""
    return [v["id"] for v in sorted(victims, key=lambda v: v["state"] in HANDLED)]  # a stable sort


def small_targets(page: Any) -> list[str]:
    """Visible controls smaller than 44 x 44 CSS px (gloved fingers)."""
    result: list[str] = page.evaluate(
        """() => [...document.querySelectorAll('button, select, input, textarea, [role=button]')]
            .filter(el => el.getClientRects().length && getComputedStyle(el).visibility !== 'hidden')
            .map(el => [el, el.getBoundingClientRect()])
            .filter(([el, r]) => r.width > 0 && (r.width < 44 || r.height < 44))
            .map(([el, r]) => `${el.tagName}#${el.id} "${(el.textContent || '').trim().slice(0, 20)}"
                ${Math.round(r.width)}x${Math.round(r.height)}`)"""
    )
    return result


def test_login_then_the_list_is_most_urgent_first(
    site: Any, seeded: Seeded, new_page: Any, shoot: Any
) -> None:
    page = new_page(*LANDSCAPE)
    page.goto(site.web_url + "/")
    page.fill("#token-input", "not-a-token-of-this-incident")
    page.click("#login-submit")
    page.locator("#login-error", has_text="rejected").wait_for()
    shoot(page, "01-login-rejected-1280x800")

    open_app(page, site, login=True)
    site.status("r1", 24, 8, 0.6)
    expected = [seeded.b, seeded.c, seeded.a, seeded.d, seeded.e]
    hub_order = [v["id"] for v in site.victims()]
    assert hub_order == expected
    wait_until(lambda: list_ids(page) == expected, 5, "the list in the hub's order")
    assert page.locator('[data-testid="count-red"] .count-n').inner_text() == "2"
    assert page.locator('[data-testid="count-yellow"] .count-n').inner_text() == "1"
    assert page.locator('[data-testid="count-none"] .count-n').inner_text() == "2"
    # The map: one marker per victim with the ESI number on it, coloured by START category.
    marker = page.locator(f'.victim[data-victim-id="{seeded.b}"]')
    assert "tag-red" in (marker.get_attribute("class") or "") and marker.locator(".esi").text_content() == "1"
    assert page.locator(".rubble").count() == 3
    assert page.locator(".track").count() == 2
    page.locator('.robot-chip[data-robot-id="r2"][data-silent="true"]').wait_for()
    page.locator('.robot-chip[data-robot-id="r1"][data-silent="false"]').wait_for()
    assert "silent" in (page.locator('.robot[data-robot-id="r2"]').get_attribute("class") or "")

    page.click('[data-filter="unassessed"]')
    wait_until(lambda: list_ids(page) == [seeded.d, seeded.e], 5, "the unassessed filter")
    page.click('[data-filter="all"]')

    page.click("[data-testid=route-button]")
    page.click("text=From site origin")
    page.locator("[data-testid=route-summary]").wait_for()
    assert page.locator(".route").count() == 1
    assert small_targets(page) == []
    shoot(page, "02-list-map-route-1280x800")
    # A reload keeps the token (localStorage), the address no longer shows it.
    page.reload()
    page.locator("#connection", has_text=LIVE).wait_for()
    assert "token" not in page.url


def test_a_live_update_arrives_over_the_websocket(
    site: Any, seeded: Seeded, new_page: Any, shoot: Any
) -> None:
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    page.evaluate("window.__sameDocument = true")  # gone if the page reloaded
    robot = page.locator('.robot[data-robot-id="r1"]')
    x_before = robot.get_attribute("data-x")

    new = site.victim("r1", "frank", 8, 12, complaint="I am bleeding from my head")
    site.override(new, 1, "immediate", "arterial bleeding")
    site.status("r1", 9, 12, 1.2)

    # Same acuity as b, found later: right after b.
    wait_list(page, site, lambda ids: ids[:2] == [seeded.b, new], "the new ESI 1 victim in the list")
    page.locator("[data-testid=alert]", has_text=f"victim #{new}").wait_for()
    wait_until(lambda: robot.get_attribute("data-x") == "9", STREAM_S, "the robot marker to move")
    assert x_before != "9"
    assert page.evaluate("window.__sameDocument") is True
    assert page.locator('[data-testid="count-red"] .count-n').inner_text() == "3"
    shoot(page, "03-live-level1-alert-1280x800")
    page.locator("[data-testid=alert] >> text=Acknowledge").click()
    assert page.locator("[data-testid=alert]").count() == 0


def test_an_override_with_its_reason_appears_in_the_history(
    site: Any, seeded: Seeded, new_page: Any, shoot: Any
) -> None:
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    page.click(f'.victim-row[data-victim-id="{seeded.a}"]')
    detail = page.locator("#detail")
    detail.locator("[data-testid=probabilities]", has_text="61%").wait_for()
    detail.locator(".rules", has_text=site.MODEL_RULE).wait_for()
    detail.locator("img.snapshot").wait_for()
    # Shown (it has a fixed size) is not decoded: wait for the decode, then read what it holds.
    photo = page.wait_for_function(
        """() => {
            const img = document.querySelector("#detail img.snapshot");
            return img?.complete && { width: img.naturalWidth };
        }"""
    )
    assert photo.json_value() == {"width": 64}
    assert "128 bpm" in detail.locator("table.vitals").inner_text()
    assert "error" in detail.locator("table.vitals").inner_text()  # SpO2 absent, with its reason
    assert "my chest hurts" in detail.locator(".transcript").inner_text()

    detail.locator("text=Change acuity…").click()
    detail.locator('[data-acuity="2"]').click()
    detail.locator("[data-testid=override-submit]").click()  # no reason yet: refused in the form
    detail.locator(".override-form .message.error").wait_for()
    assert len(site.victim_detail(seeded.a)["assessments"]) == 1  # nothing was sent

    reason = "pale and sweating, radial pulse weak"
    detail.locator("#override-reason").fill(reason)
    # New vitals arrive while the medic is typing: the view re-draws, the draft must survive it.
    site.ingest(
        VitalsReading(
            incident_id="inc",
            robot_id="r1",
            encounter_id="r1-alice",
            seq=site.next_seq("r1"),
            sensor="radar-hr",
            heart_rate_bpm=Measurement(value=131),
        )
    )
    detail.locator("table.vitals", has_text="131 bpm").wait_for()
    # The new vitals are re-triaged (the model's row joins the history): let that land first, so
    # that the override below is the newest entry.
    wait_until(lambda: len(site.victim_detail(seeded.a)["assessments"]) == 2, 10, "the re-triage")
    assert detail.locator("#override-reason").input_value() == reason
    assert detail.locator('[data-acuity="2"]').get_attribute("aria-pressed") == "true"
    detail.locator("[data-testid=override-submit]").click()
    newest = detail.locator("[data-testid=history-item]").first
    newest.locator(".history-reason", has_text=reason).wait_for()
    scroll_to(newest)
    assert "Responder override" in newest.inner_text() and "by medic-1" in newest.inner_text()
    assert "Model" in detail.locator("[data-testid=history-item]").nth(1).inner_text()
    assert detail.locator("[data-testid=detail-tag]").inner_text().startswith("2")
    stored = site.victim_detail(seeded.a)["assessments"][-1]
    assert (stored["source"], stored["acuity"], stored["reason"]) == ("responder-override", 2, reason)
    row = page.locator(f'.victim-row[data-victim-id="{seeded.a}"]')
    wait_until(lambda: "ESI 2" in row.inner_text(), STREAM_S, "the list to follow the override (stream)")
    assert small_targets(page) == []
    shoot(page, "04-detail-override-history-1280x800")

    detail.locator('[data-state="reached"]').click()
    detail.locator('[data-state="reached"]', has_text="✓").wait_for()
    assert site.victim_detail(seeded.a)["state"] == "reached"


def test_it_reconnects_after_the_hub_restarts_and_misses_nothing(
    site: Any, seeded: Seeded, new_page: Any, shoot: Any, traffic: Any
) -> None:
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    site.stop_hub()
    page.locator('#connection[data-state="offline"]').wait_for()
    shoot(page, "05-offline-1280x800")
    # Keep the tablet from reconnecting until the restarted hub has new events, so that the
    # resume (after=<last seq>) is what must deliver them.
    page.context.set_offline(True)
    site.start_hub()
    late = site.victim("r1", "gina", 27, 3, complaint="my arm is broken")
    site.override(seeded.e, 4, "minor", "walking wounded after all")
    page.wait_for_timeout(1500)  # time for a (blocked) reconnect attempt against the running hub
    assert page.locator("#connection").get_attribute("data-state") != "live"
    assert late not in list_ids(page)
    page.locator("#stale", has_text="may be out of date").wait_for()
    page.context.set_offline(False)

    page.locator("#connection", has_text=LIVE).wait_for(timeout=20_000)
    wait_until(lambda: late in list_ids(page), 10, "the victim reported while the tablet was away")
    row_e = page.locator(f'.victim-row[data-victim-id="{seeded.e}"]')
    wait_until(lambda: "ESI 4" in row_e.inner_text(), 10, "the override made while the tablet was away")
    # It resumed from the last event it had applied rather than starting from "now".
    first, *_, last = traffic.sockets
    assert "after=" not in first and re.search(r"[?&]after=[1-9][0-9]*", last), traffic.sockets
    assert list_ids(page) == tablet_order(site.victims())
    shoot(page, "06-reconnected-1280x800")


def test_portrait_tablet(site: Any, seeded: Seeded, new_page: Any, shoot: Any) -> None:
    page = new_page(*PORTRAIT)
    open_app(page, site)
    map_box = page.locator("#map").bounding_box()
    list_box = page.locator(".victims").bounding_box()
    assert map_box and list_box and map_box["y"] < list_box["y"]  # map above, list below
    assert map_box["width"] == pytest.approx(800, abs=2)
    assert small_targets(page) == []
    shoot(page, "07-list-map-800x1280")
    page.click(f'.victim-row[data-victim-id="{seeded.b}"]')
    page.locator("#detail [data-testid=history-item]").first.wait_for()
    box = page.locator("#detail").bounding_box()
    assert box and box["width"] == pytest.approx(800, abs=2) and box["height"] == pytest.approx(1280, abs=2)
    assert small_targets(page) == []
    text = page.locator("#detail").inner_text()
    assert "null" not in text and "undefined" not in text and "NaN" not in text
    shoot(page, "08-detail-800x1280")
    page.click("text=✕ Close")
    page.locator(f'.victim[data-victim-id="{seeded.b}"]').tap()
    page.locator("#detail-title", has_text=f"#{seeded.b}").wait_for()


def test_a_refused_token_returns_to_the_login_screen(site: Any, seeded: Seeded, new_page: Any) -> None:
    page = new_page(*LANDSCAPE)
    page.goto(f"{site.web_url}/#token=revoked-token-0123456789abcdef")
    page.locator("#login-error", has_text="Signed out").wait_for()
    assert page.locator("#app").is_hidden()
    assert page.evaluate("localStorage.getItem('artemis-token')") is None


def test_merge_a_double_report_then_split_it_again(
    site: Any, seeded: Seeded, new_page: Any, shoot: Any
) -> None:
    # Two robots reported the same person 3 m apart: too far for the hub's automatic merge (2 m).
    twin = site.victim("r2", "carol-again", 27, 10, ago_s=200, complaint="hard to breathe")
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    page.click(f'.victim-row[data-victim-id="{seeded.c}"]')
    detail = page.locator("#detail")
    detail.locator("#merge-other").select_option(str(twin))
    detail.locator("#dup-reason").fill("same person, same clothes")
    detail.locator("text=Merge into this victim").click()
    detail.locator(".message", has_text=f"#{twin} merged").wait_for()
    wait_until(lambda: twin not in list_ids(page), STREAM_S, "the absorbed report to leave the list")
    assert site.victim_detail(twin)["merged_into_id"] == seeded.c
    split = detail.locator(".observation", has_text="carol-again").locator("text=Split off")
    scroll_to(split)
    shoot(page, "09-merged-1280x800")
    detail.locator("#dup-reason").fill("two different people after all")
    split.click()
    detail.locator(".message", has_text="split off").wait_for()
    wait_until(
        lambda: len(list_ids(page)) == len(site.victims()), STREAM_S, "the split-off person in the list"
    )
    assert len(site.victim_detail(seeded.c)["observations"]) == 1


def test_a_merge_is_undone_from_the_victim_it_was_merged_into(
    site: Any, seeded: Seeded, new_page: Any, shoot: Any
) -> None:
    twin = site.victim("r2", "carol-twin", 27, 10, ago_s=100, complaint="hard to breathe")
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    page.click(f'.victim-row[data-victim-id="{seeded.c}"]')
    detail = page.locator("#detail")
    detail.locator("#merge-other").select_option(str(twin))
    detail.locator("#dup-reason").fill("same person")
    detail.locator("text=Merge into this victim").click()
    undo = detail.locator(".observation", has_text=f"#{twin} merged in").locator("text=Undo merge")
    undo.wait_for()
    detail.locator("#dup-reason").fill("not the same person")
    undo.click()
    detail.locator(".message", has_text="Merge undone").wait_for()
    wait_until(lambda: twin in list_ids(page), STREAM_S, "the restored victim back in the list")
    assert site.victim_detail(twin)["merged_into_id"] is None
    merges = [m for m in site.victim_detail(seeded.c)["merges"] if m["absorbed_id"] == twin]
    assert merges and all(m["undone_at"] is not None for m in merges)
    kept_apart = detail.locator(".merge-undone", has_text="not the same person")  # the reason given
    assert f"#{twin} kept apart from #{seeded.c} by medic-1" in kept_apart.inner_text()


def test_an_interview_cut_short_is_flagged_in_the_list_and_the_detail(
    site: Any, seeded: Seeded, new_page: Any, shoot: Any
) -> None:
    # The robot was stopped after the complaint: what it heard stands, the rest was never asked.
    cut = site.victim("r1", "gina", 16, 6, complaint="my arm hurts", interview=InterviewStatus.CUT_SHORT)
    done = site.victim("r1", "hank", 6, 16, complaint="my knee hurts", interview=InterviewStatus.COMPLETED)
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    row = page.locator(f'.victim-row[data-victim-id="{cut}"]')
    row.locator(".row-what", has_text="my arm hurts · interview cut short").wait_for()
    assert "interview" not in page.locator(f'.victim-row[data-victim-id="{done}"] .row-what').inner_text()

    row.click()
    detail = page.locator("#detail")
    warning = detail.locator("[data-testid=interview-incomplete]")
    warning.wait_for()
    assert warning.inner_text().startswith("Interview cut short: a “—” below may never have been asked")
    assert detail.locator('dt:text-is("Interview") + dd').inner_text().startswith("Cut short")
    assert detail.locator('dt:text-is("Mental status") + dd').inner_text() == "—"
    scroll_to(warning)
    shoot(page, "10-interview-cut-short-1280x800")

    page.click(f'.victim-row[data-victim-id="{done}"]')
    detail.locator('dt:text-is("Interview") + dd', has_text="Completed").wait_for()
    assert detail.locator("[data-testid=interview-incomplete]").count() == 0
    assert detail.locator('dt:text-is("Mental status") + dd').inner_text() == "alert"


def test_a_victims_place_says_how_far_off_the_robot_may_be_and_the_map_draws_it(
    site: Any, seeded: Seeded, new_page: Any, shoot: Any
) -> None:
    guessed = site.victim("r1", "ivy", 14, 6, complaint="my back hurts", uncertainty_m=1.5)
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    row = page.locator(
        f'.victim-row[data-victim-id="{guessed}"]', has_text="x 14.0 m, y 6.0 m ±3.0 m"
    )  # twice the 1-sigma
    row.wait_for()
    assert (
        page.locator(f'.victim-row[data-victim-id="{seeded.a}"]', has_text="±").count() == 0
    )  # no guess given
    assert page.locator(".uncertainty").count() == 0  # drawn for the chosen victim only
    row.click()
    ring = page.locator(f'.uncertainty[data-victim-id="{guessed}"]')
    ring.wait_for(state="attached")
    assert (ring.get_attribute("r"), ring.get_attribute("cx"), ring.get_attribute("cy")) == ("3", "14", "6")
    page.click("text=Show on map")
    page.locator("#detail").wait_for(state="hidden")  # it covered the map, in landscape too
    ring.wait_for(state="visible")
    shoot(page, "15-location-uncertainty-1280x800")

    # The robots say how far off their own position, and so the path they walked, may be.
    chip = page.locator('.robot-chip[data-robot-id="r1"]')
    site.status("r1", 24, 8, 0.6, uncertainty_m=0.8)
    chip.locator(".robot-text", has_text="76% · ±1.6 m · seen").wait_for()
    site.status("r1", 24, 8, 0.6)  # a body that keeps no covariance states nothing
    wait_until(lambda: "±" not in chip.locator(".robot-text").inner_text(), STREAM_S, "no ± without a guess")


def test_a_place_where_no_one_is_found_is_marked_so_after_a_second_tap(
    site: Any, seeded: Seeded, new_page: Any, shoot: Any
) -> None:
    phantom = site.victim("r1", "poster", 22, 20, ago_s=30)  # a detection with nobody there
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    total = page.locator(".count.total .count-n")
    row = page.locator(f'.victim-row[data-victim-id="{phantom}"]')
    row.wait_for()
    casualties = int(total.inner_text())
    row.click()
    detail = page.locator("#detail")
    button = detail.locator('[data-state="not_found"]')
    detail.locator("#state-note").fill("a poster of a person, no one here")
    button.click()
    button.locator("text=Tap again: no one here").wait_for()
    assert site.victim_detail(phantom)["state"] != "not_found"  # one tap sends nothing
    button.click()
    detail.locator('[data-state="not_found"]', has_text="✓ No one found").wait_for()
    assert site.victim_detail(phantom)["state"] == "not_found"
    marked = detail.locator("[data-testid=history-state]").first
    assert "Marked No one found" in marked.inner_text() and "by medic-1" in marked.inner_text()
    assert marked.locator(".history-reason").inner_text() == "Note: a poster of a person, no one here"
    assert detail.locator("#state-note").input_value() == ""  # the note went with the mark
    row.locator(".row-title", has_text="No one found").wait_for()
    wait_until(
        lambda: int(total.inner_text()) == casualties - 1, STREAM_S, "the board to stop counting the place"
    )
    page.locator('[data-filter="not_found"]').click()
    assert list_ids(page) == [phantom]
    chips = page.eval_on_selector_all(
        ".chip", "cs => cs.map(c => [c.getBoundingClientRect().top, c.scrollWidth - c.clientWidth])"
    )
    assert len({top for top, _ in chips}) == 2, "the filter chips take two rows beside the map"
    assert all(overflow <= 0 for _, overflow in chips), f"a chip's label is cut off: {chips}"
    shoot(page, "11-no-one-found-1280x800")

    # The medic finds the person after all, a few metres on: the mark is undone, one tap.
    detail.locator("[data-testid=reopen]").click()
    detail.locator(".message", has_text="Back to waiting").wait_for()
    assert site.victim_detail(phantom)["state"] == "unassessed"
    wait_until(lambda: int(total.inner_text()) == casualties, STREAM_S, "the board to count the person again")
    assert detail.locator("[data-testid=reopen]").count() == 0
    history = detail.locator("[data-testid=history-state]")
    assert history.count() == 2  # newest first: the undo, then the mark, both kept
    assert "Undone: No one found → Unassessed" in history.first.inner_text()
    scroll_to(history.last)
    shoot(page, "12-status-history-1280x800")


def _robot_on_the_strip(new_page: Any, site: Any) -> tuple[Any, Any]:
    """The app open in landscape with robot r1 searching; (the page, r1's chip on the fleet strip)."""
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    site.status("r1", 24, 8, 0.6)
    return page, page.locator('.robot-chip[data-robot-id="r1"]')


def test_the_command_post_holds_a_robot_and_sees_it_obey_then_releases_it(
    site: Any, seeded: Seeded, new_page: Any, shoot: Any
) -> None:
    page, chip = _robot_on_the_strip(new_page, site)
    button = page.locator("[data-testid=hold-r1]")
    button.wait_for()
    assert button.inner_text() == "Hold"
    button.click()
    chip.locator(".robot-order", has_text="hold sent by medic-1, waiting for the robot").wait_for()
    assert site.robot("r1")["hold"] is True
    site.status("r1", 24, 8, 0.6, mode=RobotMode.HELD)  # the robot's own word that it stands
    chip.locator(".robot-order", has_text="HELD by medic-1").wait_for()
    assert "held" in (chip.get_attribute("class") or "")
    assert "HELD" in page.locator('.robot[data-robot-id="r1"] .robot-label').text_content()
    shoot(page, "13-robot-held-1280x800")
    button.click()
    page.locator("[data-testid=hold-r1]", has_text="Hold").wait_for()
    assert site.robot("r1")["hold"] is False and chip.locator(".robot-order").inner_text() == ""

    # A hazard: the whole fleet at one tap, and back.
    assert page.locator("[data-testid=release-all]").is_hidden()
    page.click("[data-testid=hold-all]")
    page.locator("[data-testid=release-all]").wait_for()
    assert site.robot("r1")["hold"] is True and site.robot("r2")["hold"] is True
    # Nothing left to hold: once the tablet has heard of both (the first robot's news may come
    # alone, and already show "Release all").
    page.locator("[data-testid=hold-all]").wait_for(state="hidden")
    page.click("[data-testid=release-all]")
    page.locator("[data-testid=hold-all]").wait_for()
    assert site.robot("r1")["hold"] is False and site.robot("r2")["hold"] is False


def test_the_command_post_calls_a_robot_back_sees_it_return_and_calls_the_fleet_back_on_a_second_tap(
    site: Any, seeded: Seeded, new_page: Any, shoot: Any
) -> None:
    page, chip = _robot_on_the_strip(new_page, site)
    back = page.locator("[data-testid=return-r1]")
    back.wait_for()
    assert back.inner_text() == "Return"
    back.click()
    chip.locator(".robot-order", has_text="return sent by medic-1, waiting for the robot").wait_for()
    assert site.robot("r1")["return_to_start"] is True
    site.status("r1", 24, 8, 0.6, mode=RobotMode.INTERVIEWING)  # it obeys once the interview is over
    chip.locator(".robot-order", has_text="waiting for the robot to finish the interview").wait_for()
    site.status("r1", 20, 8, 3.1, mode=RobotMode.RETURNING)
    chip.locator(".robot-order", has_text="RETURNING by medic-1").wait_for()
    assert "RETURNING" in page.locator('.robot[data-robot-id="r1"] .robot-label').text_content()
    site.status("r1", 1, 1, 3.1, mode=RobotMode.RETURNED)  # its start, in the site's corner
    chip.locator(".robot-order", has_text="BACK AT START by medic-1").wait_for()
    page.click("text=Fit")
    label = page.locator('.robot[data-robot-id="r1"] .robot-label', has_text="AT START")
    label.wait_for()
    assert not _overlap(page, '.robot[data-robot-id="r1"] .robot-label', ".scale-bar")
    shoot(page, "14-robot-returned-1280x800")
    page.locator("[data-testid=return-r1]", has_text="Search again").click()
    page.locator("[data-testid=return-r1]", has_text="Return").wait_for()
    assert site.robot("r1")["return_to_start"] is False

    # The end of the search: the whole fleet, but only on a second tap, within 5 s of the first.
    page.click("[data-testid=return-all]")
    page.locator("[data-testid=return-all]", has_text="Tap again: all robots back").wait_for()
    page.locator("[data-testid=return-all]", has_text="Return all").wait_for(timeout=8000)  # lapsed
    page.click("[data-testid=return-all]")
    page.locator("[data-testid=return-all]", has_text="Tap again: all robots back").wait_for()
    assert site.robot("r1")["return_to_start"] is False and site.robot("r2")["return_to_start"] is False
    page.click("[data-testid=return-all]")
    page.locator("[data-testid=return-all]").wait_for(state="hidden")  # nobody left to call back
    assert site.robot("r1")["return_to_start"] is True and site.robot("r2")["return_to_start"] is True


def _overlap(page: Any, first: str, second: str) -> bool:
    # Both boxes in one go: the robot markers are redrawn every second, so a label found by one
    # call may be gone by the next.
    return bool(
        page.evaluate(
            """([first, second]) => {
                const a = document.querySelector(first).getBoundingClientRect();
                const b = document.querySelector(second).getBoundingClientRect();
                return !(a.right <= b.left || b.right <= a.left || a.bottom <= b.top || b.bottom <= a.top);
            }""",
            [first, second],
        )
    )


def test_a_report_that_may_be_someone_already_listed_is_flagged_and_settled_from_the_detail(
    site: Any, seeded: Seeded, new_page: Any, shoot: Any
) -> None:
    # r1 came back to ulla 1.5 m from its first report (the hub never merges one robot's two
    # encounters); r2 put her 2.8 m off, within twice the two robots' stated uncertainty.
    ulla = site.victim("r1", "ulla", 20, 14, ago_s=90, uncertainty_m=1.0)
    again = site.victim("r1", "ulla-again", 21.5, 14, ago_s=60, uncertainty_m=1.0)
    vera = site.victim("r2", "vera", 20, 16.8, ago_s=30, uncertainty_m=1.2)
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    flag = page.locator(f'.victim-row[data-victim-id="{ulla}"] [data-testid=row-dup]')
    assert flag.inner_text() == f"May be reported twice: #{again}, #{vera}"
    count = site.http.get("/api/v1/incidents/inc/casualties", headers=bearer(RESPONDER)).json()
    assert count["people"] - count["people_at_fewest"] >= 2  # ulla's three reports may be one person
    fewest = page.locator("[data-testid=count-fewest]")
    assert fewest.inner_text() == f"Total · maybe {count['people_at_fewest']}"
    page.click(f'.victim-row[data-victim-id="{ulla}"]')
    detail = page.locator("#detail")
    warning = detail.locator("[data-testid=dup-warning]")
    assert f"#{again} (1.5 m away), #{vera} (2.8 m away)" in warning.inner_text()
    shoot(page, "15-possibly-reported-twice-1280x800")
    assert page.locator("[data-testid=maybe-same]").count() == 2  # the map joins ulla to both
    detail.locator("text=Show on map").click()
    page.locator(".uncertainty").wait_for(state="visible")  # the map, ulla chosen (a line has no area)
    shoot(page, "16-maybe-the-same-on-the-map-1280x800")
    page.click(f'.victim-row[data-victim-id="{ulla}"]')
    hint = detail.locator("[data-testid=possible-duplicate]", has_text=f"#{again} ")
    assert (
        "Not triaged · 1.5 m away" in hint.inner_text()
        and "the same robot came back (r1)" in hint.inner_text()
    )
    scroll_to(hint)
    shoot(page, "17-possible-duplicates-1280x800")

    detail.locator("#dup-reason").fill("two people, side by side")
    hint.locator("text=Two people").click()
    detail.locator(".message", has_text="kept apart as two people").wait_for()
    assert [d["victim_id"] for d in site.victim_detail(ulla)["possible_duplicates"]] == [vera]
    assert site.victim_detail(again)["possible_duplicates"] == []
    assert f"#{again} kept apart from #{ulla} by medic-1" in detail.locator(".merge-undone").inner_text()

    detail.locator("#dup-reason").fill("same person, same jacket")
    detail.locator("[data-testid=possible-duplicate]", has_text=f"#{vera} ").locator(
        "text=Same person"
    ).click()
    detail.locator(".message", has_text=f"#{vera} merged into #{ulla}").wait_for()
    wait_until(lambda: vera not in list_ids(page), STREAM_S, "the merged report to leave the list")
    assert site.victim_detail(vera)["merged_into_id"] == ulla
    detail.locator("[data-testid=dup-warning]").wait_for(state="detached")
    # The list asks the hub again within 3 s of a change, then the news must reach the tablet.
    flag.wait_for(state="detached", timeout=(3 + STREAM_S) * 1000)
    assert page.locator("[data-testid=maybe-same]").count() == 0
    detail.locator("text=Show on map").click()
    shoot(page, "18-settled-on-the-map-1280x800")
    assert page.locator(f'.victim-row[data-victim-id="{again}"] [data-testid=row-dup]').count() == 0


# ---- faults a site's Wi-Fi and a busy incident bring -----------------------------------------


def _ask(site: Any, path: str, body: dict[str, Any]) -> None:
    """What a responder on another tablet does, straight at the hub."""
    response = site.http.post(f"/api/v1{path}", json=body, headers=bearer(RESPONDER))
    assert response.status_code == 200, response.text


def _settle(page: Any) -> None:
    """Let the page run what is already queued for it (a websocket message sent to it just now)."""
    page.evaluate("() => new Promise((done) => setTimeout(done, 100))")


def test_a_link_that_goes_silent_stops_saying_live(site: Any, seeded: Seeded, new_page: Any) -> None:
    # A dead Wi-Fi link: the open websocket stays "open" and says nothing, a request is never
    # answered nor refused, and a new socket opens onto nobody.
    page = new_page(*LANDSCAPE)
    dead = False
    unanswered: list[Any] = []
    mocked: list[Any] = []

    def rest(route: Any) -> None:
        if dead:
            unanswered.append(route)
        else:
            route.continue_()

    def stream(ws: Any) -> None:
        if dead:
            mocked.append(ws)  # no hello, ever
        else:
            ws.connect_to_server()

    page.route("**/api/v1/**", rest)
    page.route_web_socket(re.compile(r"/api/v1/stream"), stream)
    open_app(page, site)
    dead = True
    # The liveness probe runs every 15 s; its question gets 5 s. Bounded here, not timed.
    page.locator("#stale", has_text="Not live").wait_for(timeout=40_000)
    assert unanswered, "the probe's question never reached the (dead) link"
    connection = page.locator("#connection")
    assert connection.inner_text() != LIVE and connection.get_attribute("data-state") == "connecting"
    assert "Last update received" in page.locator("#stale").inner_text()

    # The link comes back: the socket that went nowhere is dropped, the next one is heard.
    dead = False
    mocked[-1].close()
    page.locator("#connection", has_text=LIVE).wait_for(timeout=20_000)
    page.locator("#stale").wait_for(state="hidden")


def test_events_held_back_by_a_failed_load_are_not_replayed_on_newer_data(
    site: Any, seeded: Seeded, new_page: Any
) -> None:
    gone = site.victim("r1", "kim", 1, 10, complaint="my ankle hurts")
    keeper = site.victim("r2", "lee", 10, 19, complaint="my ankle hurts")
    page = new_page(*LANDSCAPE)
    held: list[Any] = []
    relays: list[dict[str, bool]] = []
    forwarded: list[dict[str, Any]] = []

    def robots(route: Any) -> None:
        if held:
            route.continue_()
        else:
            held.append(route)  # the first load waits on it, buffering what the stream says

    def stream(ws: Any) -> None:
        relay = {"on": True}
        relays.append(relay)

        def hub_says(message: str | bytes) -> None:
            if relay["on"]:
                ws.send(message)
                forwarded.append(json.loads(message))

        ws.connect_to_server().on_message(hub_says)

    def heard(victim_id: int) -> bool:
        page.evaluate("true")  # lets Playwright run the relay above
        return any(e["kind"] == "victim" and e["payload"]["id"] == victim_id for e in forwarded)

    page.route("**/api/v1/robots", robots)
    page.route_web_socket(re.compile(r"/api/v1/stream"), stream)
    page.goto(f"{site.web_url}/#token={RESPONDER}")
    wait_until(lambda: page.evaluate("true") and held, 10, "the first load to ask for the robots")
    site.override(gone, 2, "immediate", "news the first load buffers")
    wait_until(lambda: heard(gone), 10, "the stream to tell the loading tablet of the override")
    _settle(page)
    # The link goes quiet; meanwhile a responder elsewhere merges the two reports.
    relays[-1]["on"] = False
    _ask(site, f"/victims/{keeper}/merge", {"other_victim_id": gone, "reason": "same person, same boots"})
    held[0].fulfill(status=500, json={"detail": "the link failed mid-load"})

    # The app loads everything afresh on a new connection: the merge is in it, the old news is not.
    page.locator(f'.victim-row[data-victim-id="{keeper}"]').wait_for()
    page.locator("#connection", has_text=LIVE).wait_for()
    assert len(relays) >= 2
    assert gone not in list_ids(page), "a victim merged away came back from a buffered event"
    assert page.locator(f'#map .victim[data-victim-id="{gone}"]').count() == 0


def test_a_photo_that_arrives_late_does_not_show_on_the_next_victims_detail(
    site: Any, seeded: Seeded, new_page: Any
) -> None:
    pictured = site.victim("r1", "mona", 29, 18, complaint="my hip hurts", snapshot=True)
    plain = site.victim("r2", "nils", 11, 0, complaint="my wrist hurts")
    page = new_page(*LANDSCAPE)
    photos: list[Any] = []
    page.route("**/snapshot.jpg", photos.append)  # a slow link: the photo is on its way
    open_app(page, site)
    page.click(f'.victim-row[data-victim-id="{pictured}"]')
    detail = page.locator("#detail")
    wait_until(lambda: page.evaluate("true") and photos, 10, "the photo to be asked for")
    page.click(f'.victim-row[data-victim-id="{plain}"]')  # the responder moves on
    detail.locator(".snapshot.none", has_text="No photo").wait_for()
    with page.expect_request_finished(lambda r: "snapshot.jpg" in r.url):
        photos[0].continue_()
    _settle(page)
    detail.locator("text=Change acuity…").click()  # any redraw of this detail
    detail.locator("text=Cancel change").wait_for()
    assert page.locator("#detail-title").inner_text() == f"Victim #{plain}"
    assert detail.locator("img.snapshot").count() == 0, "the other victim's photo is shown"
    assert detail.locator(".snapshot.none").inner_text() == "No photo"


def test_when_the_open_victim_is_merged_away_the_detail_says_so_and_the_selection_follows(
    site: Any, seeded: Seeded, new_page: Any
) -> None:
    absorbed = site.victim("r1", "otto", 29, 14, complaint="my neck hurts")
    survivor = site.victim("r2", "pia", 15, 19, complaint="my neck hurts")
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    page.click(f'.victim-row[data-victim-id="{absorbed}"]')
    page.locator("#detail-title", has_text=f"Victim #{absorbed}").wait_for()
    page.locator("#detail .detail-body").wait_for()
    # Another tablet's responder decides the two reports are one person.
    _ask(
        site, f"/victims/{survivor}/merge", {"other_victim_id": absorbed, "reason": "same person, same coat"}
    )
    page.locator("#detail-title", has_text=f"Victim #{survivor}").wait_for()
    page.locator("#detail .message", has_text=f"Victim #{absorbed} was merged into #{survivor}.").wait_for()
    page.locator("#detail .detail-body").wait_for()
    assert page.locator("#detail .message").is_visible()
    selected = page.locator(".victim-row.selected").evaluate_all(
        "rs => rs.map(r => Number(r.dataset.victimId))"
    )
    assert selected == [survivor]
    assert page.locator(f'#map .victim.selected[data-victim-id="{survivor}"]').count() == 1


def test_victims_a_responder_has_reached_go_after_those_still_waiting(
    site: Any, seeded: Seeded, new_page: Any
) -> None:
    treated = site.victim("r1", "rosa", 0, 14, complaint="I am bleeding")
    site.override(treated, 1, "immediate", "heavy bleeding")
    _ask(site, f"/victims/{treated}/state", {"state": "treated", "note": "tourniquet on"})
    waiting = site.victim("r2", "sam", 17, 10)  # untriaged: last of those waiting
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    wait_list(page, site, lambda ids: treated in ids and waiting in ids, "both victims in the list")
    ids = list_ids(page)
    assert ids.index(waiting) < ids.index(treated), "an ESI 1 already treated stands above one nobody reached"
    assert ids == tablet_order(site.victims())
    # Within each group the most urgent first, as before: seeded b (ESI 1, waiting) heads the list.
    assert ids[0] == seeded.b


def test_a_tap_on_a_row_survives_a_redraw_of_the_list_and_so_does_keyboard_focus(
    site: Any, seeded: Seeded, new_page: Any
) -> None:
    target = site.victim("r1", "tom", 0, 6, complaint="my shoulder hurts")
    site.override(target, 2, "immediate", "shoulder dislocated, pale")
    other = site.victim("r2", "uma", 5, 9)  # untriaged, below target, and stays below it
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    row = page.locator(f'.victim-row[data-victim-id="{target}"]')
    row.scroll_into_view_if_needed()
    box = row.bounding_box()
    assert box is not None
    page.mouse.move(box["x"] + 40, box["y"] + box["height"] / 2)
    page.mouse.down()
    site.override(other, 5, "minor", "walking, talking")  # a robot's or a responder's news
    page.locator(f'.victim-row[data-victim-id="{other}"]', has_text="ESI 5").wait_for()  # redrawn
    page.mouse.up()
    page.locator("#detail-title", has_text=f"Victim #{target}").wait_for()
    page.click("#detail .close")

    row.focus()
    site.override(other, 4, "minor", "walking, limping")
    page.locator(f'.victim-row[data-victim-id="{other}"]', has_text="ESI 4").wait_for()
    assert page.evaluate("document.activeElement.dataset.victimId") == str(target)
    page.keyboard.press("Enter")
    page.locator("#detail-title", has_text=f"Victim #{target}").wait_for()
