"""The tablet over a long shift and a poor link: hours of robot tracks, a slow photo, a first tap left
standing, and keyboard focus on the map while it keeps moving.

A module of its own (its own hub): a robot with tens of thousands of track points would change the
map every later test in test_tablet_app.py draws.
"""

import itertools
import json
import math
import random
import re
from datetime import datetime, timedelta
from typing import Any

import pytest
from helpers.hub import RESPONDER
from helpers.processes import wait_until
from helpers.tablet import LANDSCAPE, LIVE, open_app

from artemis_shared.messages import Pose2D, PoseSample, RobotMode, TrackSample
from artemis_shared.timeutil import utc_now

pytestmark = [pytest.mark.browser, pytest.mark.e2e, pytest.mark.timeout(90)]

STEP_M = 0.2  # store.js TRACK_STEP_M: a point closer than this to the last one kept is not kept
HZ = 15  # how often a robot reports its pose
SAME = 2e-5  # the drawn path holds float32 coordinates


@pytest.fixture(scope="module")
def placed(site: Any) -> dict[str, int]:
    response = site.http.put(
        "/api/v1/incidents/inc/site", json=site.SITE, headers={"Authorization": f"Bearer {site.ADMIN}"}
    )
    assert response.status_code == 200, response.text
    site.status("r1", 24, 8, 0.6)
    return {
        "pictured": site.victim("r1", "vera", 4, 3, complaint="my back hurts", snapshot=True),
        "armed": site.victim("r1", "walt", 12, 15, complaint="I feel cold"),
        "focused": site.victim("r1", "xena", 25, 8, complaint="my arm hurts"),
        "other": site.victim("r1", "yann", 20, 4),
    }


# ---- a long track ------------------------------------------------------------------------------


def sweep(n: int, start: tuple[float, float, float] = (2.0, 2.0, 0.02)) -> list[tuple[float, float]]:
    """n poses of a robot sweeping the site in lanes 0.5 m apart at 0.3 m/s, and standing still now
    and then (an interview) while its pose jitters by a few centimetres, never onto a lane."""
    rng = random.Random(n)
    x, y, dx = start
    points = []
    for i in range(n):
        if (i // 1500) % 4 == 3:
            jitter = [rng.choice((-1, 1)) * rng.uniform(0.005, 0.03) for _ in range(2)]
            points.append((round(x + jitter[0], 4), round(y + jitter[1], 4)))
            continue
        if 2 <= x + dx <= 28:
            x += dx
        else:
            dx, y = -dx, y + 0.5
        points.append((round(x, 4), round(y, 4)))
    return points


def feed(site: Any, robot_id: str, points: list[tuple[float, float]], t0: datetime) -> None:
    """One ingest call (so one stream event): the points as the robot sent them, HZ a second."""
    messages = [
        TrackSample(
            incident_id="inc",
            robot_id=robot_id,
            seq=site.next_seq(robot_id),
            created_at=t0 + timedelta(seconds=(i + len(chunk)) / HZ),
            samples=[
                PoseSample(t=t0 + timedelta(seconds=(i + k) / HZ), pose=Pose2D(x_m=x, y_m=y, yaw_rad=0))
                for k, (x, y) in enumerate(chunk)
            ],
        )
        for i in range(0, len(points), 2000)
        for chunk in [points[i : i + 2000]]
    ]
    site.ingest(*messages)


def drawn(page: Any, robot_id: str) -> list[tuple[float, float]]:
    result = page.eval_on_selector(
        f'.track[data-robot="{robot_id}"]', "line => Array.from(line.points, (p) => [p.x, p.y])"
    )
    return [(x, y) for x, y in result]


def wait_for_end(page: Any, robot_id: str, point: tuple[float, float]) -> None:
    wait_until(lambda: same(drawn(page, robot_id)[-1], point), 10, f"the path to end at {point}")


def same(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return abs(a[0] - b[0]) < SAME and abs(a[1] - b[1]) < SAME


def check_path(path: list[tuple[float, float]], fed: list[tuple[float, float]]) -> None:
    """The drawn path is the robot's: from its first point to its latest, through points it sent, in
    their order, passing within STEP_M of every one; and about one point per STEP_M driven."""
    driven = sum(math.dist(a, b) for a, b in itertools.pairwise(fed))
    assert len(path) <= driven / STEP_M + 2, f"{len(path)} points drawn for {driven:.0f} m driven"
    assert same(path[0], fed[0]) and same(path[-1], fed[-1]), (path[0], path[-1], fed[0], fed[-1])
    j = 0
    for p in fed:
        if j + 1 < len(path) and same(path[j + 1], p):
            j += 1
        assert math.dist(p, path[j]) <= STEP_M + SAME, (
            f"the path passes {math.dist(p, path[j]):.2f} m from {p}"
        )
    assert j == len(path) - 1, f"drawn point {path[j + 1]} is not one the robot sent, or out of order"


def test_track_points_the_tablet_already_has_are_not_drawn_again(
    site: Any, placed: dict[str, int], new_page: Any
) -> None:
    # The tablet's own track code, in the browser: a stream event buffered while the REST read
    # loaded the same points put them on again, a line from the robot back to where it had been.
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    added = page.evaluate(
        """async () => {
          const { addToTrack } = await import("./js/store.js");
          const at = (s, x) => ({ t: `2026-12-22T12:00:0${s}Z`, x_m: x, y_m: 0, yaw_rad: 0 });
          const points = addToTrack([], [at(0, 0), at(1, 1), at(2, 2)]);
          addToTrack(points, [at(1, 1), at(2, 2), at(3, 3)]);
          addToTrack(points, [at(3, 4), at(3, 5)]); // a clock stepped back: new poses, the same time
          return points.map((p) => p.x_m);
        }"""
    )
    assert added == [0, 1, 2, 3, 4, 5]


def test_an_hour_long_track_is_drawn_thinned_and_extended_not_redrawn(
    site: Any, placed: dict[str, int], new_page: Any
) -> None:
    site.status("r3", 2, 2, 0)
    t0 = utc_now() - timedelta(hours=1)
    history = sweep(24_000)  # more than one page of the hub's track (20 000 points)
    feed(site, "r3", history[:12_000], t0)
    feed(site, "r3", history[12_000:], t0 + timedelta(seconds=12_000 / HZ))
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    page.locator('.track[data-robot="r3"]').wait_for(state="attached")
    check_path(drawn(page, "r3"), history)
    page.eval_on_selector('.track[data-robot="r3"]', "line => (line.seen = true)")

    # Live: the next few minutes in one event, then standing still for 5 s, an event a second.
    x, y = history[-1]
    more = sweep(6_000, (x, y, 0.02))
    feed(site, "r3", more, t0 + timedelta(seconds=24_000 / HZ))
    fed = history + more
    wait_for_end(page, "r3", fed[-1])
    check_path(drawn(page, "r3"), fed)
    before = len(drawn(page, "r3"))
    for second in range(5):
        still = [(round(more[-1][0] + 0.01 * k, 4), more[-1][1] + 0.01) for k in range(HZ)]
        feed(site, "r3", still, t0 + timedelta(seconds=(30_000 + second * HZ) / HZ))
        fed += still
        wait_for_end(page, "r3", still[-1])
    path = drawn(page, "r3")
    check_path(path, fed)
    assert len(path) <= before + 1, "a robot standing still made its path longer"
    assert page.eval_on_selector('.track[data-robot="r3"]', "line => line.seen === true"), (
        "the whole track was drawn again for a few new points"
    )


# ---- a poor link, a first tap, keyboard focus --------------------------------------------------


def test_the_detail_shows_at_once_and_a_slow_photo_follows_into_it(
    site: Any, placed: dict[str, int], new_page: Any
) -> None:
    pictured = placed["pictured"]
    page = new_page(*LANDSCAPE)
    photos: list[Any] = []
    page.route("**/snapshot.jpg", photos.append)  # a slow link: the photo is on its way
    open_app(page, site)
    page.click(f'.victim-row[data-victim-id="{pictured}"]')
    detail = page.locator("#detail")
    detail.locator(".detail-body", has_text="my back hurts").wait_for()
    detail.locator(".snapshot.none", has_text="Loading photo…").wait_for()
    wait_until(lambda: page.evaluate("true") and photos, 10, "the photo to be asked for")
    detail.locator("#state-note").fill("found under the stairs")  # the responder is at work meanwhile
    photos[0].continue_()
    detail.locator("img.snapshot").wait_for()
    assert page.locator("#detail-title").inner_text() == f"Victim #{pictured}"
    assert detail.locator("#state-note").input_value() == "found under the stairs"


def test_a_photo_that_failed_to_load_says_so_and_is_asked_for_again(site: Any, new_page: Any) -> None:
    lost = site.victim("r1", "zora", 8, 10, complaint="my head hurts", snapshot=True)
    # The hub's first triage pass over a new report (within its 0.5 s retry period) is news of the
    # victim: landing after the lost photo, it would ask again before "Photo not loaded" is seen.
    wait_until(lambda: site.victim_detail(lost)["triage_error"], 10, "the hub's triage pass over zora")
    page = new_page(*LANDSCAPE)
    asked: list[str] = []

    def first_lost(route: Any) -> None:
        asked.append(route.request.url)
        route.abort() if len(asked) == 1 else route.continue_()  # the link drops the first one

    page.route("**/snapshot.jpg", first_lost)
    open_app(page, site)
    page.click(f'.victim-row[data-victim-id="{lost}"]')
    detail = page.locator("#detail")
    detail.locator(".snapshot.none", has_text="Photo not loaded").wait_for()  # not "Loading…" for good
    response = site.http.post(
        f"/api/v1/victims/{lost}/state",
        json={"state": "reached"},
        headers={"Authorization": f"Bearer {RESPONDER}"},
    )
    assert response.status_code == 200, response.text
    detail.locator("img.snapshot").wait_for()  # the next update asked again
    assert len(asked) == 2


def test_a_confirmation_names_the_level_the_responder_saw(site: Any, new_page: Any) -> None:
    """So the hub can refuse it if a new triage came in just before the tap."""
    seen = site.victim("r1", "abel", 14, 12, complaint="my chest hurts")
    headers = {"Authorization": f"Bearer {RESPONDER}"}
    override = {"acuity": 2, "mci_category": "immediate", "reason": "grey and sweating"}
    assert (
        site.http.post(f"/api/v1/victims/{seen}/override", json=override, headers=headers).status_code == 200
    )
    page = new_page(*LANDSCAPE)
    sent: list[Any] = []
    page.route("**/confirm", lambda route: (sent.append(route.request.post_data_json), route.continue_()))
    open_app(page, site)
    page.click(f'.victim-row[data-victim-id="{seen}"]')
    page.locator("#detail button", has_text="Confirm ESI 2").click()
    page.locator("#detail .message", has_text="Confirmed ESI 2.").wait_for()
    assert sent == [{"reason": None, "acuity": 2}]
    assert site.victim_detail(seen)["assessments"][-1]["source"] == "responder-confirm"


def test_a_first_tap_on_deceased_or_no_one_found_lapses_after_a_few_seconds(
    site: Any, placed: dict[str, int], new_page: Any
) -> None:
    armed = placed["armed"]
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    page.click(f'.victim-row[data-victim-id="{armed}"]')
    detail = page.locator("#detail")
    for state, label, confirm in [
        ("deceased", "Deceased", "Tap again: deceased"),
        ("not_found", "No one found", "Tap again: no one here"),
    ]:
        button = detail.locator(f'[data-state="{state}"]')
        button.click()
        button.locator(f"text={confirm}").wait_for()
        # Left standing, it would turn any later tap on that spot into the mark: it lapses, as
        # "Return all" does.
        detail.locator(f'[data-state="{state}"]', has_text=re.compile(f"^{label}$")).wait_for(timeout=8000)
        button.click()  # so a tap after the lapse arms it again and sends nothing
        button.locator(f"text={confirm}").wait_for()
        assert site.victim_detail(armed)["state"] not in ("deceased", "not_found")


def test_keyboard_focus_on_a_victims_marker_survives_the_maps_redraws(
    site: Any, placed: dict[str, int], new_page: Any
) -> None:
    focused, other = placed["focused"], placed["other"]
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    site.status("r1", 24, 8, 0.6)  # its age on the map now counts in seconds
    label = page.locator('.robot[data-robot-id="r1"] .robot-label')
    # Not "0 s": the tablet takes the hub's time from a Date header (whole seconds, refreshed once a
    # second), so the first age it shows for a status just sent may be 1 s, or 2 on a slow host.
    label.locator("text=/ [0-9] s$/").wait_for()
    marker = page.locator(f'#map .victim[data-victim-id="{focused}"]')
    marker.focus()
    redraws = page.evaluate_handle(
        """() => {
            const seen = { count: 0 };
            new MutationObserver(() => seen.count++).observe(
                document.querySelector("#map .robot-markers"), { childList: true });
            return seen;
        }"""
    )
    page.wait_for_function("seen => seen.count >= 2", arg=redraws)  # the map redrew its robots, twice
    label.locator("text=/ [2-9] s$/").wait_for()
    site.override(other, 5, "minor", "walking, talking")  # another victim's news
    page.locator(f'#map .victim.tag-green[data-victim-id="{other}"]').wait_for()
    site.override(focused, 2, "immediate", "arm crushed, pale")  # and this one's: a new marker
    page.locator(f'#map .victim.tag-red[data-victim-id="{focused}"]').wait_for()
    assert page.evaluate("document.activeElement.dataset.victimId") == str(focused)
    page.keyboard.press("Enter")
    page.locator("#detail-title", has_text=f"Victim #{focused}").wait_for()


# ---- a hub that never greets, a hub whose database was replaced --------------------------------


def test_a_socket_the_hub_never_greets_on_is_given_up_and_tried_again(
    site: Any, placed: dict[str, int], new_page: Any
) -> None:
    # A link that accepts the connection and then carries nothing: the browser would keep that
    # socket "connecting" for minutes, with the liveness probe (which runs only while live) idle.
    page = new_page(*LANDSCAPE)
    silent: list[Any] = []

    def stream(ws: Any) -> None:
        if silent:
            ws.connect_to_server()
        else:
            silent.append(ws)  # no hello, ever, and nobody here closes it

    page.route_web_socket(re.compile(r"/api/v1/stream"), stream)
    page.goto(f"{site.web_url}/#token={RESPONDER}")
    page.locator('#connection[data-state="offline"]').wait_for(timeout=20_000)  # given up on
    page.locator("#connection", has_text=LIVE).wait_for(timeout=20_000)
    page.locator(".victim-row").first.wait_for()
    assert len(silent) == 1


def test_a_hub_whose_database_was_replaced_by_a_longer_one_is_loaded_afresh(
    site: Any, placed: dict[str, int], new_page: Any
) -> None:
    # The tablet's last seq is within the new log, so only the log's name tells the two apart;
    # resuming would apply the new log's later events onto the old database's victims.
    page = new_page(*LANDSCAPE)
    sockets: list[Any] = []
    victim_loads: list[str] = []
    incident_reads: list[str] = []

    def stream(ws: Any) -> None:
        replaced = len(sockets) >= 2  # the third connection reaches the replaced database

        def hub_says(message: str | bytes) -> None:
            event = json.loads(message)
            if replaced and event["kind"] == "hello":
                event["log_id"] = "1@another-database"
            ws.send(json.dumps(event))

        ws.connect_to_server().on_message(hub_says)
        sockets.append(ws)

    def counted(into: list[str]) -> Any:
        return lambda route: (into.append(route.request.url), route.continue_())

    page.route(re.compile(r"/api/v1/victims\?"), counted(victim_loads))
    page.route(re.compile(r"/api/v1/incidents$"), counted(incident_reads))
    page.route_web_socket(re.compile(r"/api/v1/stream"), stream)
    open_app(page, site)
    loads, reads = len(victim_loads), len(incident_reads)

    sockets[-1].close()  # the same hub again: a resume re-reads only the incident
    wait_until(lambda: page.evaluate("true") and len(incident_reads) > reads, 20, "the resume's re-read")
    page.locator("#connection", has_text=LIVE).wait_for()
    assert len(sockets) == 2 and len(victim_loads) == loads

    sockets[-1].close()
    wait_until(lambda: page.evaluate("true") and len(victim_loads) > loads, 20, "a fresh load")
    page.locator("#connection", has_text=LIVE).wait_for()
    assert len(sockets) == 3


def test_an_orders_late_answer_does_not_undo_the_robots_newer_status(
    site: Any, placed: dict[str, int], new_page: Any
) -> None:
    site.status("r7", 6, 6, 0.0)
    page = new_page(*LANDSCAPE)
    answers: list[tuple[Any, Any]] = []

    def slow_answer(route: Any) -> None:
        answers.append((route, route.fetch()))  # the hub has taken the order; its answer is late

    page.route("**/api/v1/robots/r7/hold", slow_answer)
    open_app(page, site)
    chip = page.locator('.robot-chip[data-robot-id="r7"]')
    page.click("[data-testid=hold-r7]")
    wait_until(lambda: page.evaluate("true") and answers, 10, "the hold to reach the hub")
    site.status("r7", 6.5, 6, 0.0, mode=RobotMode.HELD)  # the robot obeys, and says so
    chip.locator(".robot-order", has_text="HELD by").wait_for()

    route, answer = answers[0]
    with page.expect_request_finished(lambda request: request.url.endswith("/robots/r7/hold")):
        route.fulfill(response=answer)
    page.evaluate("() => new Promise((done) => setTimeout(done, 200))")  # the answer is taken in
    assert "HELD by" in chip.locator(".robot-order").inner_text(), "the older answer replaced the status"
    assert chip.locator(".robot-text").inner_text().startswith("held ·")  # its mode, not the older one
