"""onnxruntime time per call of a model folder's graph, one thread (triage-api's session options).

    python speed.py services/triage-api/models    # with the package roots on PYTHONPATH

Rows: the first 1,000 KTAS rows, encoded by ``features.encode_rows`` with the folder's spec.
"""

import json
import sys
import time
from pathlib import Path

from artemis_triage import features
from artemis_triage.model.inference import open_session
from artemis_triage.training import ktas

folder = Path(sys.argv[1])
meta = json.loads((folder / "model.json").read_text())
session = open_session(folder / "model.onnx")
rows = ktas.load()[list(ktas.REQUEST_COLUMNS)].to_dict("records")[:1000]
x = features.encode_rows(rows, meta["preprocessing"])
for n, reps in ((1, 2000), (1000, 50)):
    batch = x[:n]
    session.run(None, {"features": batch})
    start = time.perf_counter()
    for _ in range(reps):
        session.run(None, {"features": batch})
    per_call = (time.perf_counter() - start) / reps
    print(f"{folder}: batch {n}: {per_call * 1e6:.0f} us per call, {n / per_call:,.0f} rows/s")
