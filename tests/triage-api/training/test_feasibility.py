"""The oracle bound of the decision layer (training/feasibility.py) on arrays small enough to check."""

import numpy as np
import pytest

from artemis_triage.training import decision, feasibility
from artemis_triage.training.feasibility import ALPHAS, Caps


def _two_level(y: list[int], p2: list[float]) -> tuple[np.ndarray, np.ndarray]:
    """Rows whose probability sits on levels 2 and 4 only: P(level <= 2) = p2, P(level 4) = 1 - p2."""
    proba = np.zeros((len(y), 5))
    proba[:, 1], proba[:, 3] = p2, 1 - np.array(p2)
    return proba, np.array(y)


# Ranked by P(level <= 2): U U U N N U N N N N (U = level 2, N = level 4), ten rows.
HAND_PROBA, HAND_Y = _two_level(
    [2, 2, 2, 4, 4, 2, 4, 4, 4, 4], [0.9, 0.8, 0.7, 0.6, 0.5, 0.3, 0.2, 0.1, 0.1, 0.1]
)
HAND_CAPS = Caps(max_under=0.1, max_over=0.1, min_recall=1.0)  # 1 under, 1 over, all 4 urgent rows


@pytest.mark.parametrize("family", ["shipped", "urgent_first"])
def test_hand_example(family: str) -> None:
    """Flag the top three: the fourth urgent row is the one allowed under-triage, nothing is over-triaged
    (recall 3/4, 9/10 exact). Keeping all four urgent rows flags the two N rows above the last one: 2/10
    over-triage, more than the cap, so no rule meets all three caps."""
    found = feasibility.bound(HAND_PROBA, HAND_Y, HAND_CAPS)
    top, cheap = found[family]["max_recall"], found[family]["min_over"]
    assert top is not None and cheap is not None
    assert (top["recall_levels_1_2"], top["accuracy"]) == pytest.approx((0.75, 0.9))
    assert (top["under_triage"], top["over_triage"]) == pytest.approx((0.1, 0.0))
    assert (cheap["over_triage"], cheap["under_triage"], cheap["accuracy"]) == pytest.approx((0.2, 0.0, 0.8))
    assert found[family]["goal"] is None
    assert found["over_floor_at_min_recall"] == pytest.approx(0.2)


def test_urgent_first_decouples_what_the_shipped_rule_ties() -> None:
    """Row a (level 3) is level 3 only for alpha < 0.1; row d (level 3, P(level <= 2) = 0.45) stays
    out of levels 1-2 only for alpha >= 0.45. One alpha cannot do both; the urgent-first rule flags at
    t = 0.5 and takes a3 < 0.1 for the rest, so it gets every row right."""
    proba = np.array(
        [
            [0.0, 0.05, 0.05, 0.9, 0.0],  # a: level 3
            [0.0, 0.45, 0.55, 0.0, 0.0],  # d: level 3
            [0.0, 0.5, 0.5, 0.0, 0.0],  # b: level 2
        ]
    )
    y = np.array([3, 3, 2])
    found = feasibility.bound(proba, y, Caps(max_under=0.0, max_over=0.0, min_recall=1.0))
    assert found["shipped"]["goal"] is None
    goal = found["urgent_first"]["goal"]
    assert goal is not None and goal["accuracy"] == pytest.approx(1.0)
    assert goal["t"] == pytest.approx(0.5) and goal["a3"] < 0.1


def test_min_over_may_exceed_the_over_cap() -> None:
    """Two rows with the same probabilities, one level 3, one level 4: no under-triage means calling
    both 3, one over-triage in three rows, though the over-triage cap (0) then rules out max_recall."""
    proba = np.array([[0.0, 0.9, 0.1, 0.0, 0.0], [0.0, 0.0, 0.4, 0.6, 0.0], [0.0, 0.0, 0.4, 0.6, 0.0]])
    found = feasibility.bound(proba, np.array([2, 3, 4]), Caps(max_under=0.0, max_over=0.0, min_recall=1.0))
    for family in ("shipped", "urgent_first"):
        cheap = found[family]["min_over"]
        assert cheap is not None and cheap["over_triage"] == pytest.approx(1 / 3)
        assert found[family]["max_recall"] is None


def test_tied_scores_are_never_split() -> None:
    """An urgent and a non-urgent row share P(level <= 2): no threshold keeps one without the other."""
    proba, y = _two_level([2, 4, 4], [0.8, 0.8, 0.1])
    assert feasibility.over_floor(proba, y, min_recall=1.0) == pytest.approx(1 / 3)
    found = feasibility.bound(proba, y, Caps(max_under=1.0, max_over=0.0, min_recall=1.0))
    assert found["urgent_first"]["min_over"]["over_triage"] == pytest.approx(1 / 3)
    assert found["urgent_first"]["max_recall"]["recall_levels_1_2"] == pytest.approx(0.0)


def _random(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    y = rng.integers(1, 6, n)
    logits = rng.normal(size=(n, 5)) + 1.5 * np.eye(5)[y - 1]
    proba = np.exp(logits)
    return proba / proba.sum(axis=1, keepdims=True), y


def _urgent_first_rates(proba: np.ndarray, y: np.ndarray, t: float, a1: float, a3: float) -> dict[str, float]:
    """The urgent-first rule written row by row, independently of the module's prefix sums."""
    pred = []
    for p in proba:
        if p[0] + p[1] >= t:
            pred.append(1 if p[0] > a1 else 2)
        else:
            pred.append(max(3, int(np.argmax(np.cumsum(p) > a3)) + 1))
    return decision.rates(y, np.array(pred))


CAPS = Caps(max_under=0.15, max_over=0.3, min_recall=0.8)


def test_reported_points_are_what_their_rules_score() -> None:
    proba, y = _random(300, seed=1)
    found = feasibility.bound(proba, y, CAPS)
    for name in feasibility.OBJECTIVES:
        shipped, urgent = found["shipped"][name], found["urgent_first"][name]
        assert shipped is not None and urgent is not None
        served = decision.rates(
            y, decision.decide(proba, decision.Decision(shipped["alpha"], shipped["critical"]))
        )
        direct = _urgent_first_rates(proba, y, urgent["t"], urgent["a1"], urgent["a3"])
        for key in ("accuracy", "under_triage", "over_triage", "recall_levels_1_2"):
            assert shipped[key] == pytest.approx(served[key]) and urgent[key] == pytest.approx(direct[key])


def _optima(rows: list[dict[str, float]], caps: Caps) -> tuple[float | None, float | None]:
    """(max L1-2 recall within both caps, min over-triage with the recall met), None if no rule qualifies."""
    eps = 1e-9
    under_ok = [r for r in rows if r["under_triage"] <= caps.max_under + eps]
    within = [r["recall_levels_1_2"] for r in under_ok if r["over_triage"] <= caps.max_over + eps]
    cheapest = [r["over_triage"] for r in under_ok if r["recall_levels_1_2"] >= caps.min_recall - eps]
    return max(within, default=None), min(cheapest, default=None)


@pytest.mark.parametrize(
    "caps",
    [Caps(max_under=0.15, max_over=0.3, min_recall=0.7), Caps(max_under=0.13, max_over=0.12, min_recall=0.9)],
)
def test_bound_matches_brute_force_and_contains_the_shipped_rule(
    monkeypatch: pytest.MonkeyPatch, caps: Caps
) -> None:
    """Every rule of both families on a coarse grid scored directly: the module's pruned search
    finds exactly the same optima, and the urgent-first family never does worse than the shipped one."""
    grid, guards = ALPHAS[::9], (1.01, *ALPHAS[::9])
    monkeypatch.setattr(feasibility, "ALPHAS", grid)
    monkeypatch.setattr(feasibility, "CRITICALS", guards)
    proba, y = _random(40, seed=2)
    thresholds = [1.01, *np.unique(proba[:, 0] + proba[:, 1])]
    urgent_rows = [_urgent_first_rates(proba, y, t, a1, a3) for t in thresholds for a1 in grid for a3 in grid]
    shipped_rows = [
        decision.rates(y, decision.decide(proba, decision.Decision(alpha, critical)))
        for alpha in grid
        for critical in guards
    ]
    found = feasibility.bound(proba, y, caps)
    for family, rows in (("urgent_first", urgent_rows), ("shipped", shipped_rows)):
        top, cheap = found[family]["max_recall"], found[family]["min_over"]
        reported = (top and top["recall_levels_1_2"], cheap and cheap["over_triage"])
        assert reported == pytest.approx(_optima(rows, caps))
    (urgent_recall, urgent_over), (shipped_recall, shipped_over) = (
        _optima(urgent_rows, caps),
        _optima(shipped_rows, caps),
    )
    assert shipped_recall is None or (urgent_recall is not None and urgent_recall >= shipped_recall)
    assert shipped_over is None or (urgent_over is not None and urgent_over <= shipped_over)


def test_repeats_pool_like_the_mean_of_repeats() -> None:
    proba, y = _random(120, seed=3)
    once = feasibility.bound(proba, y, CAPS)
    twice = feasibility.bound(np.stack([proba, proba]), y, CAPS)
    assert twice["rows"] == 2 * once["rows"]
    assert twice["urgent_first"] == once["urgent_first"] and twice["shipped"] == once["shipped"]


def test_single_point_reports_which_caps_a_fixed_triage_meets() -> None:
    y = np.array([1, 2, 3, 4, 5, 3, 2, 2, 4, 5])
    nurse = np.array([1, 2, 3, 4, 5, 3, 3, 2, 3, 5])  # one urgent row under-triaged, one over
    point = feasibility.single_point(y, nurse, Caps(max_under=0.1, max_over=0.1, min_recall=0.95))
    assert (point["under_triage"], point["over_triage"], point["recall_levels_1_2"]) == pytest.approx(
        (0.1, 0.1, 0.75)
    )
    assert point["meets"] == {"under": True, "over": True, "recall": False}
