"""The tablet app against the real incident server: a hub and the web relay on 127.0.0.1, seeded over
POST /ingest, and Debian's Chromium driven by Playwright.

Only triage-api is stood in for (a few lines below answering its contract), because the triage
model is issue #3: without it no victim would ever carry a model assessment to show.
"""

import json
import shutil
import threading
from collections.abc import Iterator
from datetime import timedelta
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import httpx
import pytest
from helpers.hub import ADMIN, RESPONDER, ROBOT, TOKENS, bearer
from helpers.processes import Processes, free_port, get_json, wait_until

from artemis_shared.messages import (
    AbsentReason,
    ChiefComplaint,
    InterviewStatus,
    Measurement,
    MentalStatus,
    PersonDetection,
    Pose2D,
    PoseSample,
    RobotMessage,
    RobotMode,
    RobotStatus,
    SitePoint,
    Snapshot,
    TrackSample,
    Transcript,
    VictimReport,
    VitalsReading,
)
from artemis_shared.timeutil import utc_now

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts" / "web-ui"
SNAPSHOT = (Path(__file__).parent / "victim-snapshot.jpg").read_bytes()
INCIDENT = "inc"
SITE = {
    "width_m": 30,
    "height_m": 20,
    "obstacles": [
        {"x_min_m": 6, "y_min_m": 5, "x_max_m": 10, "y_max_m": 9},
        {"x_min_m": 15, "y_min_m": 0, "x_max_m": 18, "y_max_m": 11},
        {"x_min_m": 21, "y_min_m": 14, "x_max_m": 27, "y_max_m": 18},
    ],
}
MODEL_PROBABILITIES = {1: 0.04, 2: 0.21, 3: 0.61, 4: 0.11, 5: 0.03}
MODEL_RULE = "danger-zone vitals: heart rate over 100"


class TriageStandIn(BaseHTTPRequestHandler):
    """triage-api's contract: an acuity for anyone with a heart rate, 503 'model not loaded' otherwise."""

    def do_POST(self) -> None:
        request = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
        if "heart_rate_bpm" not in request:
            self._reply(503, {"detail": "model not loaded"})
            return
        self._reply(
            200,
            {
                "acuity": 3,
                "probabilities": MODEL_PROBABILITIES,
                "mci_category": "delayed",
                "rules_fired": [MODEL_RULE],
                "model": {"name": "stand-in", "version": "0", "sha256": "0" * 64},
            },
        )

    def _reply(self, status: int, body: dict[str, Any]) -> None:
        data = json.dumps(body).encode()
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)

    def log_message(self, format: str, *args: Any) -> None:
        pass


class Site:
    """The hub and the web relay, restartable on the same database and port."""

    SITE = SITE
    ADMIN = ADMIN
    MODEL_RULE = MODEL_RULE

    def __init__(self, processes: Processes, db: Path, triage_url: str) -> None:
        self.processes = processes
        self.db = db
        self.triage_url = triage_url
        self.hub_port, self.web_port = free_port(), free_port()
        self.hub_url = f"http://127.0.0.1:{self.hub_port}"
        self.web_url = f"http://127.0.0.1:{self.web_port}"
        self.http = httpx.Client(base_url=self.hub_url, timeout=10, trust_env=False)
        self.seq: dict[str, int] = {}

    def start_hub(self) -> None:
        self.processes.start(
            "hub",
            "artemis-hub",
            ["--port", str(self.hub_port)],
            {
                "DATABASE_URL": f"sqlite:///{self.db}",
                "ARTEMIS_TOKENS": TOKENS,
                "ARTEMIS_INCIDENT_ID": INCIDENT,
                "ARTEMIS_INCIDENT_NAME": "Browser-test collapse",
                # A new Zenoh port each start: the old one may linger in TIME_WAIT; no robot uses it.
                "ARTEMIS_ZENOH__LISTEN": f'["tcp/127.0.0.1:{free_port()}"]',
                "ARTEMIS_TRIAGE_URL": self.triage_url,
                "ARTEMIS_TRIAGE_RETRY_S": "0.5",
            },
        )
        wait_until(lambda: get_json(f"{self.hub_url}/healthz"), 30, "the hub to start")

    def stop_hub(self) -> None:
        hub = self.processes.children.pop("hub")
        hub.terminate()
        hub.wait(timeout=15)

    def start_web(self) -> None:
        self.processes.start(
            "web", "artemis-web", ["--port", str(self.web_port), "--hub-url", self.hub_url], {}
        )
        wait_until(lambda: get_json(f"{self.web_url}/healthz"), 30, "the web app to start")

    # ---- seeding through the hub's real API -------------------------------------------------

    def next_seq(self, robot_id: str) -> int:
        self.seq[robot_id] = self.seq.get(robot_id, 0) + 1
        return self.seq[robot_id]

    def ingest(self, *messages: RobotMessage) -> None:
        token = ROBOT if messages[0].robot_id == "r1" else ADMIN
        body = "[" + ",".join(m.model_dump_json() for m in messages) + "]"
        response = self.http.post(
            "/api/v1/ingest", content=body, headers=bearer(token) | {"Content-Type": "application/json"}
        )
        assert response.status_code == 200, response.text

    def status(
        self,
        robot_id: str,
        x: float,
        y: float,
        yaw: float,
        ago_s: float = 0,
        mode: RobotMode = RobotMode.SEARCHING,
        uncertainty_m: float | None = None,
    ) -> None:
        self.ingest(
            RobotStatus(
                incident_id=INCIDENT,
                robot_id=robot_id,
                seq=self.next_seq(robot_id),
                created_at=utc_now() - timedelta(seconds=ago_s),
                pose=Pose2D(x_m=x, y_m=y, yaw_rad=yaw),
                battery_pct=76,
                mode=mode,
                pose_uncertainty_m=uncertainty_m,
            )
        )

    def robot(self, robot_id: str) -> dict[str, Any]:
        response = self.http.get(f"/api/v1/robots/{robot_id}", headers=bearer(RESPONDER))
        response.raise_for_status()
        robot: dict[str, Any] = response.json()
        return robot

    def track(self, robot_id: str, points: list[tuple[float, float]], ago_s: float = 0) -> None:
        start = utc_now() - timedelta(seconds=ago_s + len(points))
        self.ingest(
            TrackSample(
                incident_id=INCIDENT,
                robot_id=robot_id,
                seq=self.next_seq(robot_id),
                created_at=utc_now() - timedelta(seconds=ago_s),
                samples=[
                    PoseSample(t=start + timedelta(seconds=i), pose=Pose2D(x_m=x, y_m=y, yaw_rad=0))
                    for i, (x, y) in enumerate(points)
                ],
            )
        )

    def victim(
        self,
        robot_id: str,
        name: str,
        x: float,
        y: float,
        *,
        ago_s: float = 0,
        complaint: str | None = None,
        heart_rate: float | None = None,
        snapshot: bool = False,
        interview: InterviewStatus | None = None,
        uncertainty_m: float | None = None,
        age_years: float | None = None,
    ) -> int:
        """A robot's report of one person (detection, vitals, interview); returns the hub's victim id."""
        at = utc_now() - timedelta(seconds=ago_s)
        base: dict[str, Any] = {
            "incident_id": INCIDENT,
            "robot_id": robot_id,
            "encounter_id": f"{robot_id}-{name}",
            "created_at": at,
        }
        detection = PersonDetection(
            **base,
            seq=self.next_seq(robot_id),
            detector="blazepose",
            bearing_rad=0.1,
            range_m=1.5,
            robot_pose=Pose2D(x_m=x - 1.5, y_m=y, yaw_rad=0),
            position=SitePoint(x_m=x, y_m=y),
            confidence=0.93,
            snapshot=Snapshot(jpeg=SNAPSHOT) if snapshot else None,
        )
        parts: list[RobotMessage] = [detection]
        vitals = []
        if heart_rate is not None:
            vitals.append(
                VitalsReading(
                    **base,
                    seq=self.next_seq(robot_id),
                    sensor="radar-hr",
                    heart_rate_bpm=Measurement(value=heart_rate, quality=0.9),
                    resp_rate_per_min=Measurement(value=28),
                    spo2_pct=Measurement(absent_reason=AbsentReason.ERROR),
                )
            )
        transcripts = (
            [
                Transcript(
                    **base,
                    seq=self.next_seq(robot_id),
                    question_id="complaint",
                    question="Where does it hurt?",
                    recognised_text=complaint,
                    stt_engine="faster-whisper base",
                    stt_confidence=0.82,
                    responded=True,
                )
            ]
            if complaint
            else []
        )
        report = VictimReport(
            **base,
            seq=self.next_seq(robot_id),
            location=SitePoint(x_m=x, y_m=y),
            location_uncertainty_m=uncertainty_m,
            complaint=ChiefComplaint(text=complaint) if complaint else None,
            vitals=vitals,
            transcripts=transcripts,
            interview=interview,
            age_years=age_years,
            # A cut interview gives no verdict on responsiveness (as the robot reports it).
            mental_status=MentalStatus.ALERT
            if complaint and interview is not InterviewStatus.CUT_SHORT
            else None,
        )
        parts += [*vitals, *transcripts, report]
        self.ingest(*parts)

        def victim_id() -> int | None:
            for v in self.victims():
                if v["x_m"] == x and v["y_m"] == y:
                    return int(v["id"])
            return None

        return int(wait_until(victim_id, 10, f"victim {name} at the hub"))

    def victims(self) -> list[dict[str, Any]]:
        response = self.http.get("/api/v1/victims", params={"limit": 500}, headers=bearer(RESPONDER))
        response.raise_for_status()
        items: list[dict[str, Any]] = response.json()["items"]
        return items

    def victim_detail(self, victim_id: int) -> dict[str, Any]:
        response = self.http.get(f"/api/v1/victims/{victim_id}", headers=bearer(RESPONDER))
        response.raise_for_status()
        detail: dict[str, Any] = response.json()
        return detail

    def override(self, victim_id: int, acuity: int, category: str, reason: str) -> None:
        response = self.http.post(
            f"/api/v1/victims/{victim_id}/override",
            json={"acuity": acuity, "mci_category": category, "reason": reason},
            headers=bearer(RESPONDER),
        )
        assert response.status_code == 200, response.text


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Site]:
    tmp = tmp_path_factory.mktemp("web-ui")
    triage = ThreadingHTTPServer(("127.0.0.1", 0), TriageStandIn)
    threading.Thread(target=triage.serve_forever, daemon=True).start()
    processes = Processes(tmp)
    site = Site(processes, tmp / "hub.db", f"http://127.0.0.1:{triage.server_address[1]}")
    try:
        site.start_hub()
        site.start_web()
        yield site
    except BaseException:
        print(processes.logs())
        raise
    finally:
        processes.stop_all()
        triage.shutdown()
        site.http.close()


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    from playwright.sync_api import sync_playwright

    if not CHROMIUM.exists():
        pytest.fail("Debian's chromium is missing: `make setup` installs it (scripts/apt-packages.txt)")

    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(
            executable_path=str(CHROMIUM), args=CHROMIUM_FLAGS, timeout=30_000
        )
        yield chromium
        chromium.close()


class Traffic:
    """Every request and websocket a page opened, and every script error: none may leave 127.0.0.1."""

    def __init__(self) -> None:
        self.urls: list[str] = []
        self.errors: list[str] = []
        self.sockets: list[str] = []

    def outside(self) -> list[str]:
        allowed = []
        for url in self.urls + self.sockets:
            parts = urlsplit(url)
            if parts.scheme in ("data", "blob") and (parts.scheme == "data" or "127.0.0.1" in url):
                continue
            if parts.hostname != "127.0.0.1":
                allowed.append(url)
        return allowed


@pytest.fixture
def traffic() -> Traffic:
    return Traffic()


@pytest.fixture
def new_page(browser: Any, traffic: Traffic, request: pytest.FixtureRequest) -> Iterator[Any]:
    """new_page(width, height) -> a Playwright page in a fresh context, watched for outside traffic."""
    contexts: list[Any] = []

    def make(width: int = 1280, height: int = 800) -> Any:
        context = browser.new_context(viewport={"width": width, "height": height}, has_touch=True)
        context.set_default_timeout(10_000)
        context.on("request", lambda r: traffic.urls.append(r.url))
        contexts.append(context)
        page = context.new_page()
        page.on("websocket", lambda ws: traffic.sockets.append(ws.url))
        page.on("pageerror", lambda exc: traffic.errors.append(str(exc)))
        return page

    yield make
    for context in contexts:
        context.close()
    if not contexts:
        return
    assert traffic.urls, "the page made no request at all: the traffic check saw nothing"
    assert traffic.outside() == [], f"requests left 127.0.0.1: {traffic.outside()}"
    assert traffic.errors == [], f"uncaught script errors: {traffic.errors}"


@pytest.fixture(scope="session")
def shoot() -> Any:
    """shoot(page, name): a screenshot into test-artifacts/web-ui/, kept for people to look at."""
    shutil.rmtree(ARTIFACTS, ignore_errors=True)
    ARTIFACTS.mkdir(parents=True, exist_ok=True)

    def take(page: Any, name: str) -> Path:
        path = ARTIFACTS / f"{name}.png"
        page.screenshot(path=str(path))
        return path

    return take
