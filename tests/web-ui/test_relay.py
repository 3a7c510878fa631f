"""The web server itself: same-origin relay of the hub's stream, and an app that names no other origin."""

import asyncio
import json
import re
import threading
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

import httpx
import pytest
from helpers.hub import RESPONDER
from helpers.processes import free_port, get_json, wait_until
from websockets.asyncio.client import connect
from websockets.exceptions import ConnectionClosed

from artemis_web.config import STATIC_DIR

pytestmark = [pytest.mark.e2e, pytest.mark.timeout(60)]


def _first_messages(url: str, count: int) -> tuple[list[dict[str, Any]], int | None, str]:
    async def run() -> tuple[list[dict[str, Any]], int | None, str]:
        received: list[dict[str, Any]] = []
        async with connect(url, proxy=None, open_timeout=5) as ws:
            try:
                while len(received) < count:
                    received.append(json.loads(await asyncio.wait_for(ws.recv(), 5)))
            except ConnectionClosed:
                pass
            return received, ws.close_code, ws.close_reason or ""

    return asyncio.run(run())


def test_the_stream_is_relayed_and_the_token_does_not_reach_the_hub_log(site: Any) -> None:
    ws_url = site.web_url.replace("http://", "ws://") + "/api/v1/stream"
    (hello,), _code, _reason = _first_messages(f"{ws_url}?token={RESPONDER}", 1)
    assert hello["kind"] == "hello" and isinstance(hello["last_seq"], int)
    _none, code, reason = _first_messages(f"{ws_url}?token=wrong-token-0123456789abcdef", 1)
    assert code == 1008, reason  # the tablet shows its login screen on this code
    hub_log = (site.processes.log_dir / "hub.log").read_text()
    assert "/api/v1/stream" in hub_log and RESPONDER not in hub_log


def test_a_missing_hub_is_reported_as_try_again_later(site: Any) -> None:
    port = free_port()
    site.processes.start(
        "web-no-hub", "artemis-web", ["--port", str(port), "--hub-url", f"http://127.0.0.1:{free_port()}"], {}
    )
    wait_until(lambda: get_json(f"http://127.0.0.1:{port}/healthz"), 30, "the second web app")
    _none, code, _reason = _first_messages(f"ws://127.0.0.1:{port}/api/v1/stream?token={RESPONDER}", 1)
    assert code == 1013
    answer = httpx.get(f"http://127.0.0.1:{port}/api/v1/victims", trust_env=False)
    assert answer.status_code == 502 and "hub unreachable" in answer.json()["detail"]


def test_the_app_is_served_with_a_self_only_content_policy(site: Any) -> None:
    page = httpx.get(site.web_url + "/", trust_env=False)
    policy = page.headers["content-security-policy"]
    assert "default-src 'self'" in policy and "connect-src 'self'" in policy
    assert '<script type="module" src="app.js">' in page.text


def test_no_asset_names_another_origin() -> None:
    """Belt and braces with the browser tests' traffic check: no URL to anywhere in the app's files."""
    allowed = {"http://www.w3.org/2000/svg"}  # an XML namespace name, never fetched
    found = {}
    for path in Path(STATIC_DIR).rglob("*"):
        if path.suffix in {".html", ".js", ".css"}:
            urls = set(re.findall(r"(?:https?:)?//[\w.-]+\.[a-z]{2,}[^\s\"')]*", path.read_text())) - allowed
            if urls:
                found[path.name] = urls
    assert found == {}
    assert (Path(STATIC_DIR) / "index.html").exists()


HUB_DATE = "Sat, 01 Jan 2000 00:00:00 GMT"  # a hub clock far off this server's


class HubWithItsOwnClock(BaseHTTPRequestHandler):
    def do_GET(self) -> None:
        body = b'{"items": [], "total": 0, "limit": 500, "offset": 0}'
        self.send_response(200)  # dated by date_time_string below
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def date_time_string(self, timestamp: float | None = None) -> str:
        return HUB_DATE

    def log_message(self, format: str, *args: Any) -> None:
        pass


@pytest.fixture
def hub_with_its_own_clock() -> Iterator[str]:
    server = ThreadingHTTPServer(("127.0.0.1", 0), HubWithItsOwnClock)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()


def test_the_hubs_answers_carry_the_hubs_clock(site: Any, hub_with_its_own_clock: str) -> None:
    """The relay dated every answer by its own clock: the tablet, which reckons "found 3 min ago" on the
    hub's clock from the Date header, reckoned on this server's, which may be minutes off the hub's."""
    port = free_port()
    site.processes.start(
        "web-own-clock", "artemis-web", ["--port", str(port), "--hub-url", hub_with_its_own_clock], {}
    )
    wait_until(lambda: get_json(f"http://127.0.0.1:{port}/healthz"), 30, "the web app before that hub")
    answer = httpx.get(f"http://127.0.0.1:{port}/api/v1/victims", trust_env=False)
    assert answer.status_code == 200 and answer.headers.get_list("date") == [HUB_DATE]
    own = httpx.get(f"http://127.0.0.1:{port}/", trust_env=False).headers.get_list("date")
    assert len(own) == 1 and own != [HUB_DATE]  # the app's own files: dated here, once
