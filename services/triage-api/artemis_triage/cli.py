"""`artemis-triage`: run triage-api."""

import argparse
import gc
import logging
from pathlib import Path

import uvicorn

from artemis_triage.config import TriageSettings
from artemis_triage.main import create_app

GC_YOUNG_THRESHOLD = 20_000  # net container allocations before a young collection (default 700)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="artemis-triage",
        description="ARTEMIS triage-api: acuity from vitals, age and complaint. Settings: ARTEMIS_TRIAGE_*.",
    )
    parser.add_argument("--host", help="bind address (ARTEMIS_TRIAGE_HOST, default 127.0.0.1)")
    parser.add_argument("--port", type=int, help="HTTP port (ARTEMIS_TRIAGE_PORT, default 8001)")
    parser.add_argument("--model-dir", type=Path, help="model folder (ARTEMIS_TRIAGE_MODEL_DIR)")
    parser.add_argument(
        "--no-access-log",
        dest="access_log",
        action="store_false",
        default=None,
        help="no log line per request (ARTEMIS_TRIAGE_ACCESS_LOG=false); at hundreds of requests a second "
        "the log costs more CPU than the triage itself",
    )
    args = parser.parse_args(argv)
    settings = TriageSettings(**{k: v for k, v in vars(args).items() if v is not None})
    logging.basicConfig(level=logging.INFO, format="%(asctime)s triage %(levelname)s %(name)s: %(message)s")
    app = create_app(settings)
    # The model, onnxruntime and the app are loaded once and live for the process: moving them out of
    # the collector's reach keeps full collections (tens of ms) from landing on a request.
    gc.collect()
    gc.freeze()
    # A 1,000-item batch allocates thousands of containers that live for the whole request; at the
    # default threshold (700) about ten young collections per batch scanned them (~5% of its time).
    # Reference counting frees everything else at once, so a larger threshold only delays the
    # collection of reference cycles, of which the service makes few.
    gc.set_threshold(GC_YOUNG_THRESHOLD)
    uvicorn.run(
        app,
        host=settings.host,
        port=settings.port,
        log_level="info",
        access_log=settings.access_log,
    )
