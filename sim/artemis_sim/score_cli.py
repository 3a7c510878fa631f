"""`artemis-sim score`: read a run's victims from the hub and score them against the scene."""

import argparse
import json
import urllib.request
from datetime import datetime
from pathlib import Path
from typing import Any

from artemis_sim.scene import Scene
from artemis_sim.scorer import RunScore, markdown, reports_from_hub, score_run


def _get(hub_url: str, path: str, token: str) -> Any:
    request = urllib.request.Request(f"{hub_url}{path}", headers={"Authorization": f"Bearer {token}"})
    with urllib.request.urlopen(request, timeout=10) as response:
        return json.load(response)


def fetch_details(hub_url: str, token: str) -> list[dict[str, Any]]:
    details, offset = [], 0
    while True:
        page = _get(hub_url, f"/api/v1/victims?limit=500&offset={offset}", token)
        details += [_get(hub_url, f"/api/v1/victims/{v['id']}", token) for v in page["items"]]
        offset += len(page["items"])
        if offset >= page["total"] or not page["items"]:
            return details


def score_from_hub(scene: Scene, hub_url: str, token: str, started_at: datetime) -> RunScore:
    reports, unplaced = reports_from_hub(fetch_details(hub_url, token))
    return score_run(scene, reports, started_at, unplaced=unplaced)


def write(run: RunScore, out: Path, title: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "score.json").write_text(run.model_dump_json(indent=2))
    (out / "score.md").write_text(markdown(run, title))


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="artemis-sim score", description=__doc__)
    parser.add_argument("--scene", type=Path, required=True)
    parser.add_argument("--hub-url", default="http://127.0.0.1:8000")
    parser.add_argument("--token", required=True, help="a reader token (responder, ems-read or admin)")
    parser.add_argument(
        "--started-at", type=datetime.fromisoformat, required=True, help="run start, ISO 8601 UTC"
    )
    parser.add_argument("--out", type=Path, default=Path("var/score"))
    args = parser.parse_args(argv)
    run = score_from_hub(Scene.load(args.scene), args.hub_url, args.token, args.started_at)
    write(run, args.out, f"ARTEMIS run on {args.scene.name}")
    print(markdown(run, f"ARTEMIS run on {args.scene.name}"))
    return 0
