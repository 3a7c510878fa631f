"""A responder's actions on the victim detail as a poor link and gloved fingers make them: a second tap
while the first is on its way, another victim opened before the hub answers, and the facts shown.

A module of its own (its own hub): its marks would change the order the other modules' tests check.
"""

from typing import Any

import pytest
from helpers.processes import wait_until
from helpers.tablet import LANDSCAPE, STREAM_S, open_app, open_victim

pytestmark = [pytest.mark.browser, pytest.mark.e2e, pytest.mark.timeout(90)]


def marks(site: Any, victim_id: int, state: str) -> int:
    return sum(c["to_state"] == state for c in site.victim_detail(victim_id)["state_changes"])


def test_a_second_tap_while_the_first_is_on_its_way_is_not_sent_again(site: Any, new_page: Any) -> None:
    """Two taps in one go (a glove): both reached the hub, which logged the mark twice (and refuses a
    repeated merge or undo, which then said "Not saved" over an action that was saved)."""
    victim = site.victim("r1", "gina", 6, 4, complaint="my knee hurts")
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    detail = open_victim(page, victim)
    sent = page.evaluate(
        """() => {
            const real = window.fetch;
            let posts = 0;
            window.fetch = (url, init) => ((init?.method === "POST" && posts++), real(url, init));
            const button = document.querySelector('#detail [data-state="reached"]');
            button.click();
            button.click();
            window.fetch = real;
            return posts;
        }"""
    )
    assert sent == 1
    detail.locator('[data-state="reached"]', has_text="✓ Reached").wait_for()
    detail.locator(".message", has_text="Marked reached.").wait_for()
    assert marks(site, victim, "reached") == 1


def test_an_answer_that_comes_after_another_victim_was_opened_names_its_own_victim(
    site: Any, new_page: Any
) -> None:
    """ "Marked reached." over the next victim's detail said it of the wrong person."""
    first = site.victim("r1", "hugo", 9, 12, complaint="my head hurts")
    second = site.victim("r1", "iris", 22, 3, complaint="my hand hurts")
    page = new_page(*LANDSCAPE)
    held: list[Any] = []
    page.route(f"**/api/v1/victims/{first}/state", lambda route: held.append(route))
    open_app(page, site)
    open_victim(page, first).locator('[data-state="reached"]').click()
    wait_until(lambda: page.evaluate("1") and held, STREAM_S, "the mark to be on its way")
    detail = open_victim(page, second)
    detail.locator("#state-note").fill("moved to the blue tent")
    held[0].continue_()
    detail.locator(".message", has_text=f"Victim #{first}: Marked reached.").wait_for()
    wait_until(lambda: site.victim_detail(first)["state"] == "reached", STREAM_S, "the mark at the hub")
    assert detail.locator("#detail-title").inner_text() == f"Victim #{second}"
    assert site.victim_detail(second)["state"] != "reached"
    assert detail.locator("#state-note").input_value() == "moved to the blue tent"  # still its own


@pytest.mark.parametrize(
    ("age", "shown"),
    [(0.6, "7 months"), (7.6, "7 years"), (None, "—"), (0, "under 1 year"), (1, "1 year"), (40, "40 years")],
)
def test_an_age_is_shown_in_months_under_two_and_in_completed_years_after(
    site: Any, new_page: Any, age: float | None, shown: str
) -> None:
    """0.6 years showed as "1 years" (an infant taken for a toddler), 7.6 as "8 years"."""
    x = 2 + 4 * [0.6, 7.6, None, 0, 1, 40].index(age)  # apart: reports within 2 m would merge
    victim = site.victim("r1", f"age-{age}", x, 18, complaint="I am cold", age_years=age)
    page = new_page(*LANDSCAPE)
    open_app(page, site)
    detail = open_victim(page, victim)
    facts = detail.locator("dl.facts")
    age_shown = facts.locator("dt", has_text="Age").locator("xpath=following-sibling::dd[1]")
    assert age_shown.inner_text() == shown
