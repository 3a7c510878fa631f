"""What the tablet's browser tests share: its sizes, its live pill, and opening the app and a victim."""

from typing import Any

from helpers.hub import RESPONDER

LANDSCAPE = (1280, 800)
LIVE = "● LIVE"
STREAM_S = 10  # a change reaches the tablet over the stream well within this


def open_app(page: Any, site: Any) -> None:
    """The app signed in with the responder's token, live, and its list loaded."""
    page.goto(f"{site.web_url}/#token={RESPONDER}")
    page.locator("#connection", has_text=LIVE).wait_for()
    page.locator(".victim-row").first.wait_for()


def open_victim(page: Any, victim_id: int) -> Any:
    """The victim's detail opened from the list, once it shows their data (not "Loading…")."""
    page.click(f'.victim-row[data-victim-id="{victim_id}"]')
    detail = page.locator("#detail")
    detail.locator("#detail-title", has_text=f"Victim #{victim_id}").wait_for()
    detail.locator("[data-testid=detail-tag]").wait_for()
    return detail
