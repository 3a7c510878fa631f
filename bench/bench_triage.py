"""triage-api speed: single requests at concurrency 1, 8 and 32, a fixed 500 requests/s, and batches,
against a real uvicorn process on 127.0.0.1; and, in the same run, a naive baseline.

* The service: ``artemis-triage`` (one worker, access log off) pinned to CPU 0; the load generator
  (aiohttp on asyncio, keep-alive connections) pinned to CPU 1, so the two do not fight for a core.
  aiohttp, not httpx: httpx's client needs about 1 ms of CPU a request here, aiohttp about 0.16 ms;
  ``floor_get_healthz_c1`` is what generator + HTTP cost with no work behind them.
* Closed loop: ``concurrency`` clients each send their next request as soon as the last answer
  arrived. Open loop: requests are sent on a fixed 500/s schedule whatever the answers do; the
  generator's own lateness is reported so a slow generator cannot hide as a fast server.
* Latency is what the client sees, from send to the last byte of the answer. Bodies are encoded
  once, before the clock starts: the client's own JSON encoding (about 1 ms for a 1,000-item batch)
  is not the server's time, and with one connection it would sit in series with it.
* Batches of 1,000 rows, 100 per phase, each body different, every phase run three times (rounds
  interleaved, median and range reported; so is the open loop): real KTAS rows (the contract-valid
  ones of ``ktas/data_utf8.csv``: 1,267 rows, 417 distinct complaint texts), cycled in file order.
  The service maps each distinct complaint text once and caches it, so which texts are new to it
  decides the figure: ``ktas_texts_all_new`` (every row's text new: each real text with a trailing
  run of punctuation, which the mapper drops, so it maps and costs as the real one; its words are
  KTAS words, which the mapper remembers per word, as it would a site's vocabulary — the mapper's
  figure ``us_per_text_words_never_seen`` is the cost without that),
  ``ktas_texts_new_per_roster`` (texts repeat as in KTAS, new once per pass over the file),
  ``ktas_texts_cached`` (all seen before). ``4_patients_repeated`` is the old synthetic figure.
* Baseline: the same weights, run per request the naive way: a FastAPI ``def`` endpoint (thread
  hop), pandas for the row, ``features.encode_rows``, the ONNX graph re-executed node by node in
  eager PyTorch, and response validation through ``response_model``.
* In process: rows/s of the serving core (the batch route's fast JSON decoding to columns, encode,
  onnxruntime, decision, rules, response serialisation) without HTTP; the same batch through the
  contract's own validation (``TriageBatchRequest``, the route's fallback for bodies the fast path
  leaves to it); and per-request inference time of onnxruntime vs the PyTorch baseline.
* Machine stalls: before anything else, the longest gap a busy loop sees on each core. On a shared
  virtual machine the host can take the whole machine away for tens of milliseconds; latency
  percentiles near that figure are the host's, not the service's.
* Quality side figures on KTAS (``../shared/data/ktas``): how often the safety rules changed the
  model's level, and how often worsening one vital made the trained model's answer less urgent
  (the service guarantees monotonicity only where the rules fire; see
  ``tests/triage-api/assessment/test_monotone.py``).

Uses the shipped model in ``services/triage-api/models``; without one every figure would be of a
model nobody ships, so the benchmark reports that and stops. Bounded: about 3 minutes in all.
"""

import asyncio
import csv
import gc
import importlib.util
import json
import os
import socket
import statistics
import subprocess
import sys
import time
import urllib.request
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from functools import partial
from pathlib import Path
from typing import Any

import aiohttp
import numpy as np
import numpy.typing as npt

from artemis_shared import complaints
from artemis_shared.triage import TriageBatchRequest, TriageRequest
from artemis_triage.assessment import wire
from artemis_triage.assessment.service import assess_batch, assess_columns, assess_one
from artemis_triage.cli import GC_YOUNG_THRESHOLD
from artemis_triage.config import DEFAULT_MODEL_DIR
from artemis_triage.model.encoding import complaint_category, encode_batch, encode_one
from artemis_triage.model.inference import OnnxModel
from artemis_triage.model.registry import load_model

BIN = Path(sys.executable).parent
SERVER_CPU, CLIENT_CPU = 0, 1
PATIENTS: list[dict[str, Any]] = [
    {
        "age_years": 67,
        "sex": "male",
        "heart_rate_bpm": 128,
        "resp_rate_per_min": 26,
        "spo2_pct": 93,
        "systolic_bp_mmhg": 102,
        "diastolic_bp_mmhg": 60,
        "temperature_c": 38.4,
        "pain_0_10": 8,
        "mental_status": "alert",
        "chief_complaint": "chest pain and short of breath",
        "injury": False,
    },
    {"age_years": 34, "heart_rate_bpm": 88, "chief_complaint": "twisted my ankle", "ambulatory": True},
    {"age_years": 6, "resp_rate_per_min": 32, "heart_rate_bpm": 130, "mental_status": "verbal"},
    {"spo2_pct": 97, "heart_rate_bpm": 72, "resp_rate_per_min": 14},
]
BODIES = [json.dumps(patient).encode() for patient in PATIENTS]
JSON_HEADERS = {"content-type": "application/json"}


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def _wait_ready(url: str, timeout_s: float = 30.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(url, timeout=1) as response:
                if response.status == 200:
                    return
        except OSError:
            time.sleep(0.2)
    raise RuntimeError(f"{url} not ready after {timeout_s} s")


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time a process has used so far (``/proc/<pid>/stat``)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@contextmanager
def _server(args: list[str], ready_path: str) -> Iterator[tuple[str, int]]:
    port = _free_port()
    child = subprocess.Popen(
        [*args, "--port", str(port)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        preexec_fn=lambda: os.sched_setaffinity(0, {SERVER_CPU}),
    )
    base = f"http://127.0.0.1:{port}"
    try:
        _wait_ready(base + ready_path)
        yield base, child.pid
    finally:
        child.terminate()
        try:
            child.wait(timeout=10)
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait()


@contextmanager
def _pinned(cpu: int) -> Iterator[None]:
    before = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {cpu})
    try:
        yield
    finally:
        os.sched_setaffinity(0, before)


# --- the load generator ----------------------------------------------------------------------


def _summary(latencies_s: Sequence[float], elapsed_s: float, errors: int) -> dict[str, float]:
    ms = np.asarray(latencies_s) * 1000
    return {
        "requests": len(ms),
        "errors": errors,
        "throughput_rps": round(len(ms) / elapsed_s, 1),
        "p50_ms": round(float(np.percentile(ms, 50)), 3),
        "p99_ms": round(float(np.percentile(ms, 99)), 3),
        "max_ms": round(float(ms.max()), 3),
    }


def _session(base: str, connections: int) -> aiohttp.ClientSession:
    connector = aiohttp.TCPConnector(limit=connections, force_close=False)
    return aiohttp.ClientSession(base, connector=connector, timeout=aiohttp.ClientTimeout(total=30))


async def _post(session: aiohttp.ClientSession, path: str, body: bytes, latencies: list[float]) -> bool:
    started = time.perf_counter()
    async with session.post(path, data=body, headers=JSON_HEADERS) as response:
        await response.read()
        latencies.append(time.perf_counter() - started)
        return response.status == 200


async def _warm_up(session: aiohttp.ClientSession) -> None:
    for body in BODIES:  # connections open, code paths hot
        await _post(session, "/v1/triage", body, [])


async def _closed_loop(base: str, concurrency: int, total: int) -> dict[str, float]:
    latencies: list[float] = []
    errors = 0
    async with _session(base, concurrency) as session:
        await _warm_up(session)

        async def worker(offset: int) -> None:
            nonlocal errors
            for i in range(offset, total, concurrency):
                if not await _post(session, "/v1/triage", BODIES[i % len(BODIES)], latencies):
                    errors += 1

        started = time.perf_counter()
        await asyncio.gather(*(worker(k) for k in range(concurrency)))
        return _summary(latencies, time.perf_counter() - started, errors)


async def _floor(base: str, total: int) -> dict[str, float]:
    latencies: list[float] = []
    async with _session(base, 1) as session:
        started = time.perf_counter()
        for _ in range(total + 1):
            sent = time.perf_counter()
            async with session.get("/healthz") as response:
                await response.read()
            latencies.append(time.perf_counter() - sent)
        return _summary(latencies[1:], time.perf_counter() - started, 0)


async def _open_loop(base: str, rate_rps: float, duration_s: float) -> dict[str, float]:
    latencies: list[float] = []
    lateness: list[float] = []
    results: list[bool] = []
    async with _session(base, 64) as session:
        await _warm_up(session)

        async def one(i: int, due: float) -> None:
            lateness.append(time.perf_counter() - due)
            results.append(await _post(session, "/v1/triage", BODIES[i % len(BODIES)], latencies))

        tasks = []
        started = time.perf_counter()
        for i in range(int(rate_rps * duration_s)):
            due = started + i / rate_rps
            await asyncio.sleep(max(0.0, due - time.perf_counter()))
            tasks.append(asyncio.create_task(one(i, due)))
        await asyncio.gather(*tasks)
        figures = _summary(latencies, time.perf_counter() - started, results.count(False))
    figures["offered_rps"] = rate_rps
    figures["generator_late_p99_ms"] = round(float(np.percentile(lateness, 99)) * 1000, 3)
    return figures


async def _batches(base: str, bodies: Sequence[bytes], rows: int, concurrency: int = 1) -> dict[str, float]:
    """Closed loop over ``concurrency`` connections, each sending the next of ``bodies[1:]`` as soon
    as its last answer arrived (``bodies[0]`` opens the connections). With one connection the
    server idles while the client reads an answer and sends the next batch; with two, the next
    batch is already waiting."""
    latencies: list[float] = []
    queue = iter(bodies[1:])  # shared: each body is sent once, by whichever connection is free
    async with _session(base, concurrency) as session:
        await _post(session, "/v1/triage/batch", bodies[0], [])

        async def worker() -> list[bool]:
            return [await _post(session, "/v1/triage/batch", body, latencies) for body in queue]

        started = time.perf_counter()
        answers = await asyncio.gather(*(worker() for _ in range(concurrency)))
        ok = [answered for per_worker in answers for answered in per_worker]
        elapsed = time.perf_counter() - started
    return {
        "rows_per_request": rows,
        "concurrency": concurrency,
        "requests": len(ok),
        "errors": ok.count(False),
        "rows_per_s": round(rows * len(ok) / elapsed),
        "p50_ms": round(float(np.median(latencies)) * 1000, 2),
    }


# --- batch bodies: real KTAS rows, their complaint texts new to the service or not -------------------

BATCH_ROWS, BATCHES = 1000, 100
ROUNDS = 3  # each batch phase and the open loop, interleaved: see ``_over_rounds``
# Appended after a space, a run of these (no letter, digit or apostrophe) is dropped by the
# mapper's normalisation: the text maps exactly as the real one and costs the mapper the same, but
# is a string the service's per-text cache has not seen.
UNSEEN_MARKS = "!#$%&*+-"


class Tags:
    """Tags never used before in this benchmark run, so no phase's texts are cached by an earlier one."""

    def __init__(self) -> None:
        self.next = 1

    def take(self) -> int:
        self.next += 1
        return self.next - 1


def unseen(text: str | None, tag: int) -> str | None:
    """``text`` as a string the service has not seen, mapping to the same category."""
    if text is None:
        return None
    marks = []
    while tag:
        tag, digit = divmod(tag, len(UNSEEN_MARKS))
        marks.append(UNSEEN_MARKS[digit])
    return f"{text} {''.join(marks)}"


def ktas_rows(
    rows: Sequence[dict[str, Any]], count: int, tags: Tags, new_text: str
) -> list[list[dict[str, Any]]]:
    """``count`` batches of real KTAS rows in file order, cycled. ``new_text``: "every" row's text
    is new to the service; once "per_pass" over the file (texts repeat as often as they do in
    KTAS, cached after their first sight); "never" (every text seen before, after the first pass)."""
    batches: list[list[dict[str, Any]]] = []
    pass_tag = 0
    for k in range(count * BATCH_ROWS):
        if k % len(rows) == 0:
            pass_tag = tags.take()
        row = rows[k % len(rows)]
        tag = tags.take() if new_text == "every" else pass_tag if new_text == "per_pass" else 0
        if k % BATCH_ROWS == 0:
            batches.append([])
        text = row.get("chief_complaint")
        batches[-1].append({**row, "chief_complaint": unseen(text, tag)} if tag and text else row)
    return batches


def _batch_phase(
    base: str, pid: int, batches: Sequence[Sequence[dict[str, Any]]], what: str, concurrency: int
) -> dict[str, Any]:
    """One HTTP batch phase over ``batches`` (encoded before the clock starts), labelled ``what``."""
    texts = [row.get("chief_complaint") for batch in batches[1:] for row in batch]
    bodies = [json.dumps({"items": list(batch)}).encode() for batch in batches]
    figures = _measured(pid, partial(_run, _batches, base, bodies, BATCH_ROWS, concurrency))
    return {"rows": what, "rows_sent": len(texts), "distinct_texts_sent": len(set(texts)), **figures}


KTAS_PHASES = {  # figure name: (which texts are new to the service, what the figure means)
    "batch_1000_ktas_texts_all_new": (
        "every",
        "real KTAS rows, every row's complaint text new to the service: the mapper runs on every row",
    ),
    "batch_1000_ktas_texts_new_per_roster": (
        "per_pass",
        "real KTAS rows in file order, texts repeating as often as in KTAS and each new to the service"
        " once per pass over the file: a roster the service has not seen (mapper on ~1 row in 3)",
    ),
    "batch_1000_ktas_texts_cached": (
        "never",
        "real KTAS rows, every complaint text already in the service's cache after the first pass",
    ),
}


def _batch_round(base: str, pid: int, rows: Sequence[dict[str, Any]], tags: Tags) -> dict[str, Any]:
    """Every batch phase once, one connection then two."""
    figures = {}
    four = [[PATIENTS[i % len(PATIENTS)] for i in range(BATCH_ROWS)]] * (BATCHES + 1)
    repeated = "four synthetic patients repeated (the old figure): the mapper's cache answers every row"
    for concurrency, suffix in ((1, ""), (2, "_c2")):
        figures[f"batch_1000_4_patients_repeated{suffix}"] = _batch_phase(
            base, pid, four, repeated, concurrency
        )
        for name, (new_text, label) in KTAS_PHASES.items():
            batches = ktas_rows(rows, BATCHES + 1, tags, new_text)
            figures[name + suffix] = _batch_phase(base, pid, batches, label, concurrency)
    return figures


def _batch_figures(base: str, pid: int, rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    texts = {row["chief_complaint"] for row in rows if "chief_complaint" in row}
    if any(complaints.normalise(unseen(t, 12345) or "") != complaints.normalise(t) for t in texts):
        raise RuntimeError("an unseen text would map differently from the real one")
    tags = Tags()  # shared by all rounds: no round's "new" texts were seen in an earlier one
    rounds = [_batch_round(base, pid, rows, tags) for _ in range(ROUNDS)]
    return {name: _over_rounds([r[name] for r in rounds], ("rows_per_s",)) for name in rounds[0]}


def _over_rounds(rounds: Sequence[dict[str, Any]], keys: Sequence[str]) -> dict[str, Any]:
    """A phase repeated ``ROUNDS`` times, rounds interleaved with the other phases: the median, the
    lowest and the highest of each figure in ``keys`` and of the server's CPU per request, and every
    round as measured. One round is not a figure on this machine: the same work was measured at
    6 and at 11 ms of server CPU a batch in two runs minutes apart, nothing else running."""
    summary: dict[str, Any] = {k: v for k, v in rounds[0].items() if not isinstance(v, int | float)}
    for key in (*keys, "server_cpu_ms_per_request"):
        values = [r[key] for r in rounds]
        summary[key] = statistics.median(values)
        summary[f"{key}_range"] = [min(values), max(values)]
    summary["rounds"] = list(rounds)
    return summary


def _measured(pid: int, work: Callable[[], dict[str, float]]) -> dict[str, float]:
    """One load phase plus the server's own CPU time per request: on a machine shared with other
    work, wall-clock latency depends on the neighbours; CPU per request much less so."""
    before = _cpu_seconds(pid)
    figures = work()
    figures["server_cpu_ms_per_request"] = round((_cpu_seconds(pid) - before) / figures["requests"] * 1000, 3)
    return figures


def _http_figures(base: str, pid: int, closed: Sequence[tuple[int, int]], open_s: float) -> dict[str, Any]:
    figures: dict[str, Any] = {}
    for concurrency, total in closed:
        figures[f"c{concurrency}"] = _measured(pid, partial(_run, _closed_loop, base, concurrency, total))
    open_loop = [_measured(pid, partial(_run, _open_loop, base, 500.0, open_s)) for _ in range(ROUNDS)]
    figures["open_loop_500rps"] = _over_rounds(open_loop, ("p50_ms", "p99_ms", "generator_late_p99_ms"))
    return figures


def _run(coroutine: Callable[..., Any], *args: Any) -> dict[str, float]:
    result: dict[str, float] = asyncio.run(coroutine(*args))
    return result


# --- the naive baseline: same weights, eager PyTorch, per request --------------------------------


def _torch_ops() -> dict[str, Callable[..., Any]]:
    import torch

    def gemm(a: Any, b: Any, c: Any = None, **attributes: Any) -> Any:  # ONNX names: transA, transB
        a = a.T if attributes.get("transA") else a
        b = b.T if attributes.get("transB") else b
        alpha, beta = attributes.get("alpha", 1.0), attributes.get("beta", 1.0)
        return alpha * (a @ b) + (beta * c if c is not None else 0)

    return {
        "Gemm": gemm,
        "MatMul": torch.matmul,
        "Add": torch.add,
        "Sub": torch.sub,
        "Mul": torch.mul,
        "Div": torch.div,
        "Relu": torch.relu,
        "Identity": lambda x: x,
        "Softmax": lambda x, axis=-1: torch.softmax(x, dim=axis),
        "Transpose": lambda x, perm=None: x.permute(*perm) if perm else x.T,
        # The shipped ensemble stacks its members' logits and averages them (opset 18 forms).
        "Unsqueeze": lambda x, axes: x.unsqueeze(int(axes.reshape(-1)[0])),
        "Concat": lambda *xs, axis: torch.cat(xs, dim=axis),
        "ReduceMean": lambda x, axes=None, keepdims=1: torch.mean(
            x, dim=tuple(int(a) for a in axes.reshape(-1)), keepdim=bool(keepdims)
        ),
    }


class TorchReplay:
    """The ONNX graph's nodes executed one by one with eager PyTorch ops: the same weights, naively."""

    def __init__(self, model_file: Path) -> None:
        import onnx
        import torch
        from onnx import numpy_helper

        torch.set_num_threads(1)
        graph = onnx.load(str(model_file)).graph
        self.torch = torch
        self.values = {i.name: torch.from_numpy(numpy_helper.to_array(i).copy()) for i in graph.initializer}
        self.nodes = [(n.op_type, list(n.input), list(n.output), self._attributes(n)) for n in graph.node]
        self.input, self.output = graph.input[0].name, graph.output[0].name
        self.ops = _torch_ops()

    @staticmethod
    def _attributes(node: Any) -> dict[str, Any]:
        import onnx

        return {a.name: onnx.helper.get_attribute_value(a) for a in node.attribute}

    @staticmethod
    def _constant(value: Any) -> npt.NDArray[Any]:
        """A Constant node's tensor (a TensorProto in exported graphs) as a numpy array."""
        from onnx import TensorProto, numpy_helper

        return numpy_helper.to_array(value).copy() if isinstance(value, TensorProto) else np.asarray(value)

    def __call__(self, matrix: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
        with self.torch.no_grad():
            values = {**self.values, self.input: self.torch.from_numpy(matrix)}
            for op, inputs, outputs, attributes in self.nodes:
                if op == "Constant":
                    values[outputs[0]] = self.torch.from_numpy(self._constant(attributes["value"]))
                    continue
                values[outputs[0]] = self.ops[op](*(values[i] for i in inputs if i), **attributes)
            result: npt.NDArray[np.float32] = values[self.output].numpy()
            return result


NAIVE_SERVER = """
import sys
from pathlib import Path
import numpy as np, pandas as pd, uvicorn
from fastapi import FastAPI
from artemis_shared.triage import TriageRequest, TriageResponse
from artemis_triage import features
from artemis_triage.model.metadata import read_metadata
from artemis_triage.rules import apply
sys.path.insert(0, sys.argv[1])
from bench_triage import TorchReplay

model_dir, port = Path(sys.argv[2]), int(sys.argv[4])
meta = read_metadata(model_dir / "model.json")
net = TorchReplay(model_dir / "model.onnx")
app = FastAPI()

@app.get("/ready")
def ready() -> dict:
    return {"ok": True}

@app.post("/v1/triage", response_model=TriageResponse)
def triage(request: TriageRequest) -> TriageResponse:
    row = pd.DataFrame([request.model_dump()]).astype(object).where(lambda f: f.notna(), None)
    x = features.encode_rows(row.to_dict("records"), meta.preprocessing)
    p = net(x)[0].astype(np.float64)
    p = p / p.sum()
    level = int(features.decide(p, meta.decision.model_dump())[0])
    ruled = apply(request, level)
    return TriageResponse(acuity=ruled.acuity, probabilities=dict(zip(range(1, 6), p.tolist())),
                          mci_category=ruled.mci_category, rules_fired=ruled.rules_fired,
                          model={"name": meta.name, "version": meta.version, "sha256": meta.sha256})

uvicorn.run(app, host="127.0.0.1", port=port, log_level="warning", access_log=False)
"""


def _baseline_figures(model_dir: Path) -> dict[str, Any]:
    args = [sys.executable, "-c", NAIVE_SERVER, str(Path(__file__).parent), str(model_dir)]
    with _server(args, "/ready") as (base, pid), _pinned(CLIENT_CPU):
        return _http_figures(base, pid, ((1, 1000), (8, 2000)), 5.0)


# --- in process -----------------------------------------------------------------------------


def _per_call_us(function: Callable[[], Any], repeats: int) -> float:
    """The median call: on a shared machine a mean takes in every stall a neighbour causes (the same
    batch's mean varied by 30% between runs of this benchmark)."""
    function()
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return round(statistics.median(times) * 1e6, 1)


def _rows_per_s(function: Callable[[], Any], rows: int, repeats: int = 20) -> int:
    return round(rows / (_per_call_us(function, repeats) / 1e6))


@contextmanager
def _server_gc() -> Iterator[None]:
    """The collector set up as ``artemis-triage`` sets it (start-up heap frozen, young threshold):
    otherwise collections over this process's own heap (torch, aiohttp, the phases so far) land on
    the in-process figures (a 1,000-row batch measured 81k rows/s instead of 129k)."""
    threshold = gc.get_threshold()
    gc.collect()
    gc.freeze()
    gc.set_threshold(GC_YOUNG_THRESHOLD)
    try:
        yield
    finally:
        gc.set_threshold(*threshold)
        gc.unfreeze()


def _in_process_figures(model: OnnxModel, model_dir: Path, rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    requests = [TriageRequest(**PATIENTS[i % len(PATIENTS)]) for i in range(1000)]
    body = json.dumps({"items": [PATIENTS[i % len(PATIENTS)] for i in range(1000)]}).encode()
    spec = model.metadata.preprocessing
    matrix = encode_one(requests[0], spec)
    replay = TorchReplay(model_dir / "model.onnx")
    big = np.repeat(matrix, 1000, axis=0)

    def endpoint_work(raw: bytes = body) -> bytes:  # what POST /v1/triage/batch does, minus HTTP, metrics
        batch = wire.decode_batch(raw)
        if batch is None:
            raise RuntimeError("the benchmark's batch did not take the fast path")
        return wire.encode(assess_columns(batch, model))

    def contract_work(raw: bytes = body) -> bytes:  # the route's fallback: pydantic validation
        return wire.encode(assess_batch(TriageBatchRequest.model_validate_json(raw).items, model))

    # The batch above repeats four patients, so the complaint mapper (~50 us a text, cached per
    # distinct text) runs three times in all; a roster of free texts new to the service pays it
    # for every row.
    distinct = [{**PATIENTS[0], "chief_complaint": f"chest pain, case {i}"} for i in range(1000)]
    distinct_body = json.dumps({"items": distinct}).encode()

    def distinct_complaints() -> bytes:
        complaint_category.cache_clear()
        return endpoint_work(distinct_body)

    # Real KTAS rows: every text new (cache emptied, texts made unique), texts repeating as in
    # KTAS (cache emptied: each distinct text mapped once), every text cached.
    tags = Tags()
    ktas_bodies = {
        new_text: json.dumps({"items": ktas_rows(rows, 1, tags, new_text)[0]}).encode()
        for new_text in ("every", "per_pass", "never")
    }

    def ktas_work(new_text: str, cached: bool) -> Callable[[], bytes]:
        def work() -> bytes:
            if not cached:
                complaint_category.cache_clear()
            return endpoint_work(ktas_bodies[new_text])

        return work

    return {
        "single_assess_us": _per_call_us(lambda: wire.encode(assess_one(requests[0], model)), 2000),
        "onnxruntime_one_row_us": _per_call_us(lambda: model.probabilities(matrix), 5000),
        "torch_replay_one_row_us": _per_call_us(lambda: replay(matrix), 2000),
        "onnxruntime_only_rows_per_s": _rows_per_s(lambda: model.probabilities(big), 1000, 200),
        "batch_model_path_rows_per_s": _rows_per_s(
            lambda: model.levels(model.probabilities(encode_batch(requests, spec))), 1000
        ),
        "batch_assess_rows_per_s": _rows_per_s(lambda: assess_batch(requests, model), 1000),
        "batch_with_json_and_validation_rows_per_s": _rows_per_s(endpoint_work, 1000),
        "batch_through_the_contracts_validation_rows_per_s": _rows_per_s(contract_work, 1000),
        "batch_1000_new_complaint_texts_rows_per_s": _rows_per_s(distinct_complaints, 1000, 5),
        "batch_1000_ktas_texts_all_new_rows_per_s": _rows_per_s(ktas_work("every", False), 1000, 10),
        "batch_1000_ktas_texts_new_per_roster_rows_per_s": _rows_per_s(
            ktas_work("per_pass", False), 1000, 10
        ),
        "batch_1000_ktas_texts_cached_rows_per_s": _rows_per_s(ktas_work("never", True), 1000),
        "batch_1000_ktas_texts_cached_through_the_contract_rows_per_s": _rows_per_s(
            partial(contract_work, ktas_bodies["never"]), 1000
        ),
    }


# --- the complaint mapper alone ------------------------------------------------------------------

REFERENCE_MAPPER = Path(__file__).resolve().parents[1] / "tests" / "helpers" / "complaints_reference.py"


def _us_per_text(mapper: Callable[[str], str], texts: Sequence[str]) -> float:
    """Best of five passes over ``texts``, each text mapped once: the cost of a text not seen."""
    best = float("inf")
    for _ in range(5):
        started = time.perf_counter()
        for text in texts:
            mapper(text)
        best = min(best, time.perf_counter() - started)
    return round(best / len(texts) * 1e6, 2)


def _reference_mapper() -> Callable[[str], str] | None:
    """The per-category search ``primary`` replaced, kept in the tests as the reference it must equal."""
    spec = importlib.util.spec_from_file_location("complaints_reference", REFERENCE_MAPPER)
    if spec is None or spec.loader is None:
        return None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    mapper: Callable[[str], str] = module.primary
    return mapper


def _mapper_figures(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """us per distinct text of ``complaints.primary`` (no cache) and of the reference it replaced,
    over the distinct KTAS complaints and the NHAMCS RFV code labels."""
    from artemis_triage.training.paths import data_dir

    with (data_dir() / "nhamcs_ed" / "nhamcs_rfv_codes_2016-2019.csv").open(newline="") as handle:
        labels = sorted({row["label"] for row in csv.DictReader(handle)})
    corpora = {"ktas_complaints": sorted({r["chief_complaint"] for r in rows if "chief_complaint" in r})}
    corpora["nhamcs_rfv_labels"] = labels
    reference = _reference_mapper()
    figures: dict[str, Any] = {}
    for name, texts in corpora.items():
        figures[name] = {
            "distinct_texts": len(texts),
            "us_per_text": _us_per_text(complaints.primary, texts),
            "us_per_text_words_never_seen": _us_per_text(_mapped_with_words_unseen, texts),
        }
        if reference is not None:
            figures[name]["reference_us_per_text"] = _us_per_text(reference, texts)
    return figures


def _mapped_with_words_unseen(text: str) -> str:
    """``primary`` with its per-word memo emptied first: a text none of whose words was seen before
    (the memo is what makes a new text of known words cheap; this is its cost without it)."""
    complaints._word_memo.clear()
    return complaints.primary(text)


# --- quality side figures on KTAS -----------------------------------------------------------------

# Worse = further from a normal reading, on the same side (a slow heart slowing, a fast one racing).
REFERENCE = {"heart_rate_bpm": 80.0, "resp_rate_per_min": 16.0, "spo2_pct": 100.0, "systolic_bp_mmhg": 120.0}
STEPS = (0.05, 0.1, 0.2, 0.4)  # relative changes, in the worsening direction


def _ktas_bodies() -> tuple[list[dict[str, Any]], list[int]]:
    """KTAS rows the contract accepts, as request bodies, and their expert level (``KTAS_expert``)."""
    from artemis_triage.training import ktas

    frame = ktas.load()
    kept = ktas.contract_rows(frame)
    bodies = [b for b, ok in zip(ktas.request_bodies(frame), kept, strict=True) if ok]
    labels = [int(label) for label, ok in zip(frame["label"], kept, strict=True) if ok]
    return bodies, labels


def _ktas_requests() -> tuple[list[TriageRequest], list[int]]:
    bodies, labels = _ktas_bodies()
    return [TriageRequest(**body) for body in bodies], labels


def _agreement(predicted: Sequence[int], expert: Sequence[int]) -> dict[str, float]:
    p, y = np.asarray(predicted), np.asarray(expert)
    return {
        "accuracy": round(float(np.mean(p == y)), 4),
        "under_triage": round(float(np.mean(p > y)), 4),
        "over_triage": round(float(np.mean(p < y)), 4),
        "recall_levels_1_2": round(float(np.mean(p[y <= 2] <= 2)), 4),
    }


def _worse(request: TriageRequest, vital: str, step: float) -> TriageRequest | None:
    value = getattr(request, vital)
    if value is None:
        return None
    direction = 1.0 if value > REFERENCE[vital] else -1.0  # SpO2 and SBP only ever fall
    try:
        return TriageRequest(**{**request.model_dump(), vital: value * (1 + direction * step)})
    except ValueError:
        return None  # past a possible value, or diastolic now above systolic


def _model_levels(model: OnnxModel, requests: Sequence[TriageRequest]) -> npt.NDArray[np.int64]:
    return model.levels(model.probabilities(encode_batch(requests, model.metadata.preprocessing)))


def _quality_figures(model: OnnxModel) -> dict[str, Any]:
    requests, expert = _ktas_requests()
    answers = assess_batch(requests, model)["results"]
    own = _model_levels(model, requests).tolist()
    served = [a["acuity"] for a in answers]
    pairs = violations_model = violations_service = 0
    for request, answer, level in zip(requests, served, own, strict=True):
        worse = [
            w for vital in REFERENCE for step in STEPS if (w := _worse(request, vital, step)) is not None
        ]
        if worse:
            pairs += len(worse)
            violations_service += sum(a["acuity"] > answer for a in assess_batch(worse, model)["results"])
            violations_model += int((_model_levels(model, worse) > level).sum())
    return {
        "ktas_rows": len(requests),
        "note": "the shipped model was trained on 80% of these rows: in-sample, shows the rules' effect",
        "vs_expert_model_alone": _agreement(own, expert),
        "vs_expert_with_rules": _agreement(served, expert),
        "rules_changed_level_share": round(float(np.mean(np.asarray(served) != np.asarray(own))), 4),
        "monotonicity_pairs": pairs,
        "less_urgent_after_worsening_model_alone_share": round(violations_model / pairs, 4),
        "less_urgent_after_worsening_service_share": round(violations_service / pairs, 4),
    }


def _machine_stalls(seconds: float = 3.0) -> dict[str, float]:
    """How long this machine takes a running process off its core, with nothing of ours running: the
    longest gap a busy loop on each core sees. A virtual machine whose host deschedules it shows
    stalls here that no server can avoid; a p99 latency near them measures the host, not the service."""
    gaps = {}
    for cpu in (SERVER_CPU, CLIENT_CPU):
        with _pinned(cpu):
            started = last = time.perf_counter()
            worst = 0.0
            while last - started < seconds:
                now = time.perf_counter()
                worst, last = max(worst, now - last), now
        gaps[f"cpu{cpu}_longest_gap_ms"] = round(worst * 1e3, 2)
    return gaps


def run() -> dict[str, Any]:
    model_dir = Path(os.environ.get("ARTEMIS_TRIAGE_MODEL_DIR", DEFAULT_MODEL_DIR))
    state = load_model(model_dir)
    if state.model is None:
        return {"skipped": state.reason}
    # Other work on the machine slows every figure below; the load average says how much there was.
    figures: dict[str, Any] = {
        "model": state.reason,
        "cpus": os.cpu_count(),
        "load_avg_1m_before": os.getloadavg()[0],
        "machine_stalls_before": _machine_stalls(),
    }
    server = [str(BIN / "artemis-triage"), "--model-dir", str(model_dir), "--no-access-log"]
    ktas_rows_accepted, _ = _ktas_bodies()
    with _server(server, "/readyz") as (base, pid), _pinned(CLIENT_CPU):
        # The floor of this generator + HTTP stack: an endpoint that does no work at all.
        figures["floor_get_healthz_c1"] = asyncio.run(_floor(base, 2000))
        figures["service"] = _http_figures(base, pid, ((1, 2000), (8, 4000), (32, 4000)), 10.0)
        figures["service"].update(_batch_figures(base, pid, ktas_rows_accepted))
    figures["naive_baseline"] = _baseline_figures(model_dir)
    with _server_gc():
        figures["in_process"] = _in_process_figures(state.model, model_dir, ktas_rows_accepted)
    figures["complaint_mapper"] = _mapper_figures(ktas_rows_accepted)
    figures["quality_ktas"] = _quality_figures(state.model)
    figures["machine_stalls_after"] = _machine_stalls()
    figures["load_avg_1m_after"] = os.getloadavg()[0]
    return figures


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
