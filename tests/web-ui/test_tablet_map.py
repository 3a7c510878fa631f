"""The site map, the fleet strip and the alerts as a medic under stress reads them: which marker is on
top where they overlap, and whether what an alert says is where the victim is now.

A module of its own (its own hub): its marks and overrides would change the other modules' orders.
"""

from typing import Any

import pytest
from helpers.hub import RESPONDER, bearer
from helpers.processes import wait_until
from helpers.tablet import LANDSCAPE, STREAM_S, open_app

from artemis_shared.messages import RobotMode

pytestmark = [pytest.mark.browser, pytest.mark.e2e, pytest.mark.timeout(90)]

PORTRAIT = (800, 1280)

# What is under the centre of a victim's marker: the id of the marker a tap there would select.
ON_TOP = """(id) => {
  const marker = document.querySelector(`#map .victim[data-victim-id="${id}"]`);
  const box = marker.querySelector(".body").getBoundingClientRect();
  const hit = document.elementFromPoint(box.x + box.width / 2, box.y + box.height / 2);
  return Number(hit.closest("[data-victim-id]")?.dataset.victimId ?? -1);
}"""


def mark(site: Any, victim_id: int, state: str) -> None:
    response = site.http.post(
        f"/api/v1/victims/{victim_id}/state", json={"state": state}, headers=bearer(RESPONDER)
    )
    assert response.status_code == 200, response.text


@pytest.mark.parametrize("state", ["treated", "deceased"])
def test_a_level_one_nobody_has_reached_is_drawn_over_one_already_handled(
    site: Any, new_page: Any, state: str
) -> None:
    """Most urgent was drawn last by acuity alone: an ESI 1 already treated (or dead) lay over an ESI 2
    still waiting a few tens of centimetres away, which a tap on it then could not reach."""
    x = {"treated": 3.0, "deceased": 12.0}[state]
    handled = site.victim("r1", f"handled-{state}", x, 3)
    waiting = site.victim("r1", f"waiting-{state}", x + 0.3, 3)
    site.override(handled, 1, "immediate", "not breathing after airway opened")
    site.override(waiting, 2, "delayed", "bleeding, controlled")
    mark(site, handled, state)
    page = new_page(*PORTRAIT)
    open_app(page, site)
    page.locator(f'#map .victim[data-victim-id="{waiting}"].tag-yellow').wait_for()
    page.locator(f'#map .victim[data-victim-id="{handled}"]').wait_for()
    wait_until(lambda: page.evaluate(ON_TOP, waiting) == waiting, STREAM_S, "the waiting ESI 2 on top")


def alert_for(page: Any, victim_id: int) -> Any:
    return page.locator("[data-testid=alert]", has_text=f"victim #{victim_id} ")


def test_an_alert_says_where_the_victim_is_now(site: Any, new_page: Any) -> None:
    """The alert kept the place it was raised with: a merge moved the victim half a metre (the mean of
    both reports), the list and map said so, and the banner a medic walks by still gave the old place."""
    found = site.victim("r1", "moved", 20, 2)
    again = site.victim("r1", "moved-again", 21, 2)
    page = new_page(*PORTRAIT)
    open_app(page, site)
    site.override(found, 1, "immediate", "no radial pulse")
    alert_for(page, found).locator("text=x 20.0 m").wait_for()
    merged = site.http.post(
        f"/api/v1/victims/{found}/merge",
        json={"other_victim_id": again, "reason": "one person, seen twice"},
        headers=bearer(RESPONDER),
    )
    assert merged.status_code == 200, merged.text
    alert_for(page, found).locator("text=x 20.5 m").wait_for()


def test_an_alert_is_withdrawn_once_a_responder_has_reached_the_victim(site: Any, new_page: Any) -> None:
    """A responder reached the level 1 (on another tablet): "NEW LEVEL 1" stayed here until someone
    acknowledged it, sending a second medic to a person already cared for."""
    found = site.victim("r1", "reached", 24, 2)
    page = new_page(*PORTRAIT)
    open_app(page, site)
    site.override(found, 1, "immediate", "no radial pulse")
    alert_for(page, found).wait_for()
    mark(site, found, "reached")
    alert_for(page, found).wait_for(state="detached")


# Where a robot's label overlaps the map's own furniture (or runs off the map): the names of those.
LABEL_COVERED = """(robotId) => {
  const box = (sel) => document.querySelector(`#map ${sel}`).getBoundingClientRect();
  const label = box(`.robot[data-robot-id="${robotId}"] .robot-label`);
  const map = document.querySelector("#map").getBoundingClientRect();
  const meets = (r) =>
    label.left < r.right && r.left < label.right && label.top < r.bottom && r.top < label.bottom;
  const covered = [".scale-bar", ".map-legend", ".map-toolbar"].filter((sel) => meets(box(sel)));
  if (label.top < map.top || label.bottom > map.bottom) covered.push("off the map");
  return covered;
}"""


@pytest.mark.parametrize("size", [PORTRAIT, LANDSCAPE])
def test_a_robot_standing_by_in_a_bottom_corner_has_its_label_in_view(
    site: Any, new_page: Any, size: tuple[int, int]
) -> None:
    """The fit left room for a robot's arrow at the bottom, not for its label 40 px below it: a robot
    back at its start in the site's corner had "r3 · AT START" half under the scale bar ("3 · AT …")."""
    response = site.http.put("/api/v1/incidents/inc/site", json=site.SITE, headers=bearer(site.ADMIN))
    assert response.status_code == 200, response.text
    site.victim("r1", "far-corner", 29, 19)
    site.status("r3", 0, 0, 0.0, mode=RobotMode.RETURNED)
    site.status("r4", 30, 0, 3.1, mode=RobotMode.RETURNED)
    page = new_page(*size)
    open_app(page, site)
    for robot in ("r3", "r4"):
        page.locator(f'#map .robot[data-robot-id="{robot}"]').wait_for()
        assert page.evaluate(LABEL_COVERED, robot) == [], robot
