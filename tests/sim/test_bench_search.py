"""The kinematic search bench's own figures, on runs made up for the purpose."""

import importlib.util
from pathlib import Path
from types import ModuleType
from typing import Any

from artemis_sim.scene import generate_scene


def _bench() -> ModuleType:
    path = Path(__file__).resolve().parents[2] / "bench" / "bench_search.py"
    spec = importlib.util.spec_from_file_location("bench_search", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _run(found: dict[str, float]) -> dict[str, Any]:
    coverage = {"120": 0.1, "300": 0.2, "600": 0.3}
    return {"found": found, "coverage_at": coverage, "goal_times": [], "search_ticks": 0, "turning_ticks": 0}


def test_a_strategy_that_finds_no_one_is_summarised_not_a_crash() -> None:
    bench = _bench()
    sites = [generate_scene(100 + seed, 2, rubble=0) for seed in range(2)]
    figures = bench.summary([_run({}), _run({})], sites)
    assert figures["median_time_to_first_found_s"] is None
    assert (figures["scenes_with_a_find"], figures["missed_share"]) == (0, 1.0)
    ids = [v.victim_id for v in sites[0].victims]
    figures = bench.summary([_run({ids[0]: 40.0}), _run({})], sites)
    assert (figures["median_time_to_first_found_s"], figures["scenes_with_a_find"]) == (40.0, 1)


def test_a_median_time_to_find_all_that_rests_on_an_unfinished_scene_is_a_lower_bound() -> None:
    bench = _bench()
    sites = [generate_scene(100 + seed, 2, rubble=0) for seed in range(2)]
    everyone = {v.victim_id: 250.0 + 250.0 * i for i, v in enumerate(sites[0].victims)}
    figures = bench.summary([_run(everyone), _run({})], sites)
    # 500 s, and one scene not done within 900 s: the median is above 700 s; ">900" overstated it.
    assert figures["median_time_to_find_all_s"] == "> 700"
    assert bench.censored_median([100.0, 300.0]) == 200.0
    assert bench.censored_median([float("inf")] * 2) == "> 900"
