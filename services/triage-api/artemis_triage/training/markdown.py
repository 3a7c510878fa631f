"""Render the evaluation report (a dict from ``report.build``) as Markdown."""

from typing import Any

from artemis_triage.training.evaluation import LABELS, NURSE_KTAS, SHIPPED
from artemis_triage.training.experiments import KT, KT_LEAKY, NH, NH_LEAKY
from artemis_triage.training.feasibility import ALPHAS, CRITICALS

TITLE = {
    NH: "NHAMCS 2020 (test year; trained on 2016-2019)",
    KT: "KTAS, out-of-fold (5 folds x 2 repeats; mean of repeats)",
}
ROW_KEYS = (
    "accuracy",
    "macro_f1",
    "weighted_f1",
    "quadratic_kappa",
    "adjacent_error_share",
    "under_triage",
    "over_triage",
    "recall_levels_1_2",
    "recall_level_1",
)


def pct(value: float) -> str:
    return f"{100 * value:.1f}%"


def num(value: float) -> str:
    return f"{value:.3f}"


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def _summary_row(label: str, s: dict[str, Any]) -> list[str]:
    cells = [
        label,
        pct(s["accuracy"]),
        num(s["macro_f1"]),
        num(s["weighted_f1"]),
        num(s["quadratic_kappa"]),
        pct(s["adjacent_error_share"]),
        pct(s["under_triage"]),
        pct(s["over_triage"]),
        pct(s["recall_levels_1_2"]),
        pct(s["recall_level_1"]),
    ]
    return [*cells, num(s["ece"]) if "ece" in s else "-"]


SUMMARY_HEADER = [
    "model",
    "exact",
    "macro-F1",
    "weighted F1",
    "quad. kappa",
    "adjacent errors",
    "under",
    "over",
    "recall L1-2",
    "recall L1",
    "ECE",
]


def overall(report: dict[str, Any], dataset: str) -> str:
    rows = []
    for model, result in report["results"][dataset].items():
        rows.append(_summary_row(LABELS.get(model, model), result["argmax"]))
        if "decision" in result:
            rows.append(_summary_row(f"**{LABELS[model]}, decision layer**", result["decision"]))
    if dataset == KT:
        rows.append(_summary_row("KTAS triage nurses (same rows)", report["nurses"]["all"]))
    return _table(SUMMARY_HEADER, rows)


def per_level(report: dict[str, Any], dataset: str) -> str:
    header = ["model", *[f"L{lvl} P / R / F1" for lvl in range(1, 6)]]
    rows = []
    for model, result in report["results"][dataset].items():
        cells = [
            f"{r['precision']:.2f} / {r['recall']:.2f} / {r['f1']:.2f}" for r in result["argmax"]["per_level"]
        ]
        rows.append([LABELS.get(model, model), *cells])
    return _table(header, rows)


def goals(report: dict[str, Any]) -> str:
    rows = [
        [
            g["goal"],
            g["target"],
            "-" if g["measured"] is None else f"{g['measured']:.3f}",
            "yes" if g["met"] else "**no**",
        ]
        for g in report["goals"]
    ]
    return _table(["goal", "target", "measured", "met"], rows)


def _signed(value: float) -> str:
    return f"{value:+.3f}"


def _gap_sentence(dataset: str, gap: dict[str, Any]) -> str:
    shares = "; ".join(
        f"L{int(lvl['level'])} {_signed(lvl['f1_difference'])}"
        f" ({_signed(lvl['share_of_macro_f1_difference'])})"
        for lvl in gap["levels"]
    )
    worst = min(gap["levels"], key=lambda lvl: lvl["share_of_macro_f1_difference"])
    rest = gap["macro_f1_difference"] - worst["share_of_macro_f1_difference"]
    return (
        f"* {dataset}, shipped minus {LABELS[gap['rival']]}: macro-F1 {_signed(gap['macro_f1_difference'])}."
        f" Per level, F1 difference (share of the macro-F1 difference): {shares}. The largest share is"
        f" level {int(worst['level'])}'s: the shipped model's argmax finds {pct(worst['recall'])} of"
        f" level-{int(worst['level'])} rows, the baseline {pct(worst['rival_recall'])}; the other four"
        f" levels together: {_signed(rest)}."
    )


def macro_f1_gap(report: dict[str, Any]) -> str:
    """Under the goals: which levels the macro-F1 differences to the best baseline come from."""
    lines = [
        "Where the macro-F1 differences to the best baseline lie (argmax; macro-F1 is the mean of the"
        " five per-level F1s, so each level's F1 difference over 5 is its share):",
        "",
    ]
    lines += [_gap_sentence(dataset, gap) for dataset, gap in report["macro_f1_gap"].items()]
    return "\n".join(lines)


def _rule_row(model: str, rule: str, r: dict[str, Any]) -> list[str]:
    return [
        LABELS.get(model, model),
        rule,
        pct(r["accuracy"]),
        f"{r['macro_f1']:.3f}",
        f"{r['quadratic_kappa']:.3f}",
        pct(r["per_level"][4]["recall"]),
        pct(r["under_triage"]),
        pct(r["over_triage"]),
    ]


def _prior_shift_sentence(report: dict[str, Any], dataset: str) -> str:
    rival = report["macro_f1_gap"][dataset]["rival"]
    theirs = report["results"][dataset][rival]["argmax"]
    ours = report["prior_shift"][dataset][SHIPPED]
    best_f1, best_kappa = ours["best_macro_f1"], ours["best_quadratic_kappa"]
    validated = report["prior_shift"].get("validated", {}).get(dataset)
    chosen = (
        ""
        if validated is None
        else f" With t chosen on validation rows: macro-F1 {validated['macro_f1']:.3f}, kappa"
        f" {validated['quadratic_kappa']:.3f}."
    )
    return (
        f"{TITLE[dataset]}: under equal priors the shipped probabilities reach macro-F1"
        f" {ours['equal_priors']['macro_f1']:.3f}; at the best t for macro-F1 on these very rows"
        f" (t = {best_f1['t']:.2f}) {best_f1['macro_f1']:.3f}, and at the best t for kappa"
        f" (t = {best_kappa['t']:.2f}) kappa {best_kappa['quadratic_kappa']:.3f}.{chosen}"
        f" {LABELS[rival]}, the best baseline on macro-F1: {theirs['macro_f1']:.3f} (kappa"
        f" {theirs['quadratic_kappa']:.3f})."
    )


def _t_range(validated: dict[str, Any]) -> str:
    if "t_min" not in validated:
        return f"t = {validated['t']:.2f}"
    return f"t per fold {validated['t_min']:.2f}-{validated['t_max']:.2f}, median {validated['t']:.2f}"


def prior_shift(report: dict[str, Any]) -> str:
    """The unresampled models' argmax beside their prior-shifted decisions and the best SMOTE baseline."""
    header = ["model", "rule", "exact", "macro-F1", "quad. kappa", "recall L5", "under", "over"]
    parts = []
    for dataset in (NH, KT):
        rival = report["macro_f1_gap"][dataset]["rival"]
        rows = [_rule_row(rival, "argmax (SMOTE: equal priors)", report["results"][dataset][rival]["argmax"])]
        for model, r in report["prior_shift"][dataset].items():
            best = r["best_macro_f1"]
            rows += [
                _rule_row(model, "argmax", report["results"][dataset][model]["argmax"]),
                _rule_row(model, "equal priors (t = 1)", r["equal_priors"]),
                _rule_row(model, f"best t for macro-F1, oracle (t = {best['t']:.2f})", best),
            ]
            validated = report["prior_shift"].get("validated", {}).get(dataset)
            if model == SHIPPED and validated is not None:
                rows.append(
                    _rule_row(model, f"**t chosen on validation rows ({_t_range(validated)})**", validated)
                )
        parts += [
            f"{TITLE[dataset]}:",
            "",
            _table(header, rows),
            "",
            _prior_shift_sentence(report, dataset),
            "",
        ]
    return "\n".join(parts)


SERVED_INTRO = """\
## What triage-api answers: the decision layer, then the ESI floors

triage-api does not serve the decision layer alone: `rules.apply_columns` caps its level wherever an
ESI safety floor fires (issue #4; hard floors, among them an adult heart rate over 100 or breathing
rate over 20 -> at most level 2, SpO2 under 90 or AVPU P/U -> level 1). Every other table here scores
the model; this one scores the acuity a responder sees, computed by triage-api's own rule code on the
same rows and decision-layer levels (`training/served.py`; nothing is fitted or chosen here). NHAMCS
records no AVPU, so only vital-sign floors fire there.
"""


def _data_set(dataset: str) -> str:
    """The title without its parenthesis: "NHAMCS 2020", "KTAS, out-of-fold"."""
    return TITLE[dataset].split(" (")[0]


def _served_row(dataset: str, answer: str, s: dict[str, Any]) -> list[str]:
    cells = [s[k] for k in ("accuracy", "under_triage", "over_triage", "recall_levels_1_2", "recall_level_1")]
    return [
        _data_set(dataset),
        answer,
        *map(pct, cells),
        num(s["macro_f1"]),
        num(s["quadratic_kappa"]),
    ]


def _served_sentence(dataset: str, r: dict[str, Any]) -> str:
    floors, before, after = r["floors"], r["decision"], r["served"]
    top = ", ".join(f"`{name}` {count}" for name, count in list(floors["rule_counts"].items())[:3])
    return (
        f"{_data_set(dataset)}: the floors cap {pct(floors['capped_at_2_or_1'])} of the rows at"
        f" level 2 or 1 whatever the model says ({pct(floors['capped_at_1'])} at level 1; most often {top})"
        f" and change {pct(r['raised_by_floors'])} of the answers: over-triage"
        f" {pct(before['over_triage'])} -> {pct(after['over_triage'])}, under-triage"
        f" {pct(before['under_triage'])} -> {pct(after['under_triage'])}, levels-1-2 recall"
        f" {pct(before['recall_levels_1_2'])} -> {pct(after['recall_levels_1_2'])}."
    )


def served(report: dict[str, Any]) -> str:
    header = [
        "data set",
        "answer",
        "exact",
        "under",
        "over",
        "recall L1-2",
        "recall L1",
        "macro-F1",
        "quad. kappa",
    ]
    rows, sentences = [], []
    for dataset in (NH, KT):
        r = report["served"][dataset]
        rows += [
            _served_row(dataset, "decision layer (the model)", r["decision"]),
            _served_row(dataset, "**served: decision layer + ESI floors**", r["served"]),
        ]
        sentences.append(_served_sentence(dataset, r))
    rows.append(_served_row(KT, "KTAS triage nurses (same rows)", report["nurses"]["all"]))
    return "\n".join([SERVED_INTRO, _table(header, rows), "", *(f"* {s}" for s in sentences)])


def leakage(report: dict[str, Any]) -> str:
    rows = []
    for key, r in report["leakage"].items():
        dataset, model = key.split("/")
        name = {NH_LEAKY: "NHAMCS", KT_LEAKY: "KTAS"}[dataset]
        rows.append(
            [
                f"{name}: {LABELS[model]}",
                pct(r["leaky_all_test_rows"]["accuracy"]),
                num(r["leaky_all_test_rows"]["macro_f1"]),
                pct(r["leaky_real_test_rows"]["accuracy"]),
                pct(r["honest"]["accuracy"]),
                num(r["honest"]["macro_f1"]),
            ]
        )
    return _table(
        [
            "data set / model",
            "leaky: exact (test incl. synthetic)",
            "leaky: macro-F1",
            "leaky: exact on real test rows",
            "honest: exact",
            "honest: macro-F1",
        ],
        rows,
    )


def sites(report: dict[str, Any]) -> str:
    rows = []
    for site in (1, 2):
        nurse = report["nurses"][f"site_{site}"]
        rows.append(
            [
                f"site {site}",
                "KTAS nurses",
                pct(nurse["accuracy"]),
                pct(nurse["under_triage"]),
                pct(nurse["over_triage"]),
                pct(nurse["recall_levels_1_2"]),
            ]
        )
        for model, by_site in report["per_site"].items():
            for kind, s in by_site[f"site_{site}"].items():
                rows.append(
                    [
                        f"site {site}",
                        f"{LABELS[model]} ({kind})",
                        pct(s["accuracy"]),
                        pct(s["under_triage"]),
                        pct(s["over_triage"]),
                        pct(s["recall_levels_1_2"]),
                    ]
                )
    return _table(["site", "model", "exact", "under", "over", "recall L1-2"], rows)


def mapper(report: dict[str, Any]) -> str:
    m = report["complaint_mapper"]
    codes, k = m["rfv_code_labels"], m["ktas"]
    lines = [
        f"* NHAMCS code list, text rules vs code table: {pct(codes['agreement'])} of {codes['codes']} codes "
        f"agree ({pct(codes['agreement_weighted_by_nhamcs_2016_2019_rfv1'])} weighted by how often each code "
        "is RFV1 in 2016-2019). The rules were written looking at these labels, so this is an in-sample "
        "consistency check; many code labels are truncated in the list.",
        f"* KTAS complaints: {pct(k['specific_category'])} of {k['rows']} rows map to a specific "
        f"category, {pct(k['unknown_lost_text'])} are lost text (`??`) -> unknown, "
        f"{pct(k['other_unrecognised'])} unrecognised.",
        f"* KTAS against a hand-coded RFV reference ({k['reference_strings']} most frequent strings, "
        f"{k['reference_rows']} rows): {pct(k['reference_agreement'])} agree. Coded by the rule author: a "
        "consistency check, not an independent gold standard.",
    ]
    if k["disagreements"]:
        lines.append("* Disagreements: " + "; ".join(f"`{d}`" for d in k["disagreements"]))
    return "\n".join(lines)


def _quality(s: dict[str, Any]) -> str:
    return (
        f"exact {pct(s['accuracy'])}, macro-F1 {num(s['macro_f1'])}, quadratic kappa "
        f"{num(s['quadratic_kappa'])}, ECE {num(s['ece'])}"
    )


def _operating(s: dict[str, Any]) -> str:
    return (
        f"exact {pct(s['accuracy'])}, under-triage {pct(s['under_triage'])}, over-triage "
        f"{pct(s['over_triage'])}, levels-1-2 recall {pct(s['recall_levels_1_2'])}"
    )


def _headline(report: dict[str, Any]) -> str:
    nh, kt = report["results"][NH][SHIPPED], report["results"][KT][SHIPPED]
    shipped, onnx, meta = report["run"]["shipped"], report["onnx_check"], report["model_metadata"]
    served = report["served"]
    return "\n".join(
        [
            f"* **Shipped model**: `{meta['name']}` {meta['version']} — five of the paper's 4x50 ReLU "
            "MLPs (seeds 0-4, logits averaged) on one joint NHAMCS + KTAS feature schema computable from a "
            "`TriageRequest`, distilled from an MLP + gradient-boosting teacher that is not shipped; "
            "square-root class weights (no SMOTE), temperature-and-bias calibration and a "
            "decision layer, all fitted or chosen on validation rows.",
            f"* NHAMCS 2020 (the shipped weights; the year was never used before): {_quality(nh['argmax'])}. "
            f"Decision layer (alpha {shipped['alpha']}, critical guard {shipped['critical']}): "
            f"{_operating(nh['decision'])}; as served, after triage-api's ESI floors: "
            f"{_operating(served[NH]['served'])}.",
            f"* KTAS out-of-fold (same recipe): {_quality(kt['argmax'])}. Decision layer: "
            f"{_operating(kt['decision'])}; as served: "
            f"{_operating(served[KT]['served'])}. "
            f"Nurses on the same rows: {_operating(report['nurses']['all'])}.",
            f"* `model.onnx` re-run with onnxruntime on NHAMCS 2020 through `features.py` and `model.json` "
            f"reproduces the stored probabilities to {onnx['max_abs_probability_difference']:.1e} "
            f"(decisions identical: {onnx['decisions_identical']}).",
        ]
    )


def _survey(report: dict[str, Any]) -> str:
    s = report["survey_weighted_nhamcs_2020"]
    return (
        f"Weighted by NHAMCS patient-visit weights (`PATWT`, national estimate), the shipped model on 2020: "
        f"exact {pct(s['argmax_accuracy'])} (argmax); at the operating point exact "
        f"{pct(s['decision_accuracy'])}, under {pct(s['decision_under_triage'])}, over "
        f"{pct(s['decision_over_triage'])}. All other NHAMCS figures are unweighted record counts."
    )


def _timings(report: dict[str, Any]) -> str:
    cpu = report["run"].get("cpu_seconds", {})
    rows = [
        [name, f"{seconds:.0f} s", f"{cpu.get(name, float('nan')):.0f} s"]
        for name, seconds in report["run"]["seconds"].items()
    ]
    note = (
        "Wall time on a 2-core machine shared with other work; CPU time is user + system time over "
        "both cores (random forest and boosting use two threads). Since 2026-12-20 the shipped "
        "fit runs in the two worker processes with the KTAS folds of the shipped recipe, after the "
        "other steps; the workers' row is their CPU time, the other rows the main process's."
    )
    return note + "\n\n" + _table(["step of make train", "wall time", "CPU time"], rows)


def _ambulance(report: dict[str, Any]) -> str:
    nh = report["results"][NH]
    steps = [
        ("with ambulance arrival and the RFV1 group", "ref_gradient_boosting"),
        ("without ambulance arrival", "ref_gradient_boosting_no_ambulance"),
        (
            "without it, on the 49 complaint categories the robot's text maps to",
            "ref_gradient_boosting_robot_inputs",
        ),
    ]
    parts = [
        f"{what} macro-F1 {num(r['macro_f1'])} / kappa {num(r['quadratic_kappa'])}"
        for what, r in ((what, nh[m]["argmax"]) for what, m in steps if m in nh)
    ]
    ours = nh[SHIPPED]["argmax"]
    return (
        "Ablation (reference gradient boosting, NHAMCS 2020, argmax), from the issue's inputs to the"
        f" robot's: {'; '.join(parts)}; the shipped model on the robot's inputs:"
        f" {num(ours['macro_f1'])} / {num(ours['quadratic_kappa'])}."
    )


def _over_at(curve: list[dict[str, float]], max_under: float) -> tuple[float, float] | None:
    """The lowest over-triage (and its exact rate) among curve points with under-triage <= max_under."""
    ok = [(c["over_triage"], c["accuracy"]) for c in curve if c["under_triage"] <= max_under]
    return min(ok) if ok else None


def at_nurse_under(report: dict[str, Any]) -> str:
    """Descriptive, on the test rows: what each model's curve pays to under-triage no more than the nurses."""
    rows = []
    for model in dict.fromkeys([*report["results"][NH], *report["results"][KT]]):
        cells = [LABELS.get(model, model)]
        for dataset in (NH, KT):
            result = report["results"][dataset].get(model)
            point = _over_at(result["curve"], NURSE_KTAS["under_triage"]) if result else None
            cells += [pct(point[0]), pct(point[1])] if point else ["-", "-"]
        rows.append(cells)
    return _table(["model", "NHAMCS over", "NHAMCS exact", "KTAS over", "KTAS exact"], rows)


def _cheapest_safe(results: dict[str, Any]) -> tuple[str, tuple[float, float]]:
    """The model whose curve keeps under-triage at the nurses' rate with the least over-triage."""
    points = {m: _over_at(r["curve"], NURSE_KTAS["under_triage"]) for m, r in results.items()}
    best = min((m for m, p in points.items() if p), key=lambda m: points[m] or (1.0, 0.0))
    return best, points[best] or (1.0, 0.0)


FAMILY = {"shipped": "shipped rule (alpha x critical)", "urgent_first": "urgent-first (t, a1, a3)"}


def _bound_cells(bound: dict[str, Any], family: str) -> list[str]:
    top, cheap, goal = (bound[family][k] for k in ("max_recall", "min_over", "goal"))
    return [
        pct(top["recall_levels_1_2"]) if top else "none",
        f"{pct(top['under_triage'])} / {pct(top['over_triage'])} / {pct(top['accuracy'])}" if top else "-",
        pct(cheap["over_triage"]) if cheap else "none",
        pct(cheap["accuracy"]) if cheap else "-",
        pct(goal["accuracy"]) if goal else "**no**",
    ]


def feasibility_table(report: dict[str, Any]) -> str:
    f = report["feasibility"]
    rows = []
    for model, bound in f["models"].items():
        for family in ("shipped", "urgent_first"):
            name = LABELS.get(model, model)
            rows.append(
                [name, FAMILY[family], *_bound_cells(bound, family), pct(bound["over_floor_at_min_recall"])]
            )
    n = f["nurses"]
    within = n["meets"]["under"] and n["meets"]["over"]
    rows.append(
        [
            "KTAS triage nurses (their one point)",
            "-",
            pct(n["recall_levels_1_2"]) if within else "none",
            f"{pct(n['under_triage'])} / {pct(n['over_triage'])} / {pct(n['accuracy'])}",
            pct(n["over_triage"]) if n["meets"]["under"] and n["meets"]["recall"] else "none",
            "-",
            pct(n["accuracy"]) if all(n["meets"].values()) else "**no**",
            "-",
        ]
    )
    caps = f["caps"]
    header = [
        "model",
        "rule family",
        f"max L1-2 recall (under <= {pct(caps['max_under'])}, over <= {pct(caps['max_over'])})",
        "there: under / over / exact",
        f"min over-triage (under <= {pct(caps['max_under'])}, L1-2 recall >= {pct(caps['min_recall'])})",
        "there: exact",
        "all three met: best exact",
        f"over-triage floor at {pct(caps['min_recall'])} recall (either family)",
    ]
    return _table(header, rows)


def _feasibility_verdict(report: dict[str, Any]) -> str:
    f, caps = report["feasibility"], report["feasibility"]["caps"]
    mine = f["models"][SHIPPED]
    top, cheap = mine["urgent_first"]["max_recall"], mine["urgent_first"]["min_over"]
    op = report["results"][KT][SHIPPED]["decision"]
    reached = [LABELS.get(m, m) for m, b in f["models"].items() if b["urgent_first"]["goal"]]
    lines = [
        f"For the shipped model the bound is at most {pct(top['recall_levels_1_2']) if top else 'nothing'} "
        "levels-1-2 recall within both caps (the shipped operating point, thresholds chosen on validation "
        f"rows: {pct(op['recall_levels_1_2'])} at {pct(op['over_triage'])} over-triage); keeping "
        f"{pct(caps['min_recall'])} of levels 1-2 at level <= 2 with under-triage capped costs at least "
        f"{pct(cheap['over_triage']) if cheap else 'more than any rule reaches'} over-triage, and at least "
        f"{pct(mine['over_floor_at_min_recall'])} from the non-urgent patients flagged alone, whatever the "
        "under-triage."
    ]
    if not mine["urgent_first"]["goal"]:
        lines.append(
            "**So no decision layer of either family on these probabilities can meet the operating-point "
            "goal, even with its thresholds picked on the very rows it is scored on: reaching it needs a "
            "better model (probabilities that separate levels 1-2 from the rest better), not other "
            "thresholds.**"
        )
    else:
        lines.append(
            "The bound reaches the goal, so these probabilities do not rule it out; thresholds chosen on "
            "other rows can still fall short of the bound."
        )
    lines.append(
        "Models whose bound meets all three caps: " + (", ".join(reached) if reached else "none") + "."
    )
    return " ".join(lines)


FEASIBILITY_METHOD = f"""\
`training/feasibility.py` chooses every threshold on the very KTAS out-of-fold rows it is then scored
on (both repeats pooled), so each figure is an **optimistic bound** on what one rule of that family
(one set of thresholds for every patient) can do with the model's probabilities, **not an operating
point**: any such rule chosen on other rows scores no better on these rows. Shipped rule:
`features.decide` on a finer grid (alpha {ALPHAS[0]} to {ALPHAS[-1]} in steps of {ALPHAS[1] - ALPHAS[0]:.3f},
critical guard off or {CRITICALS[-1]} to {CRITICALS[1]}). Urgent-first: level <= 2 when P(level <= 2) >= t
(every distinct value tried), then level 1 when P(level 1) > a1, and any other row the quantile
level at a3 but never more urgent than 3 (a1, a3 on the alpha grid); it contains the shipped rule. In
both, the patients put at level <= 2 are those above a threshold on P(level <= 2) — for calibrated
probabilities the best ranking for that choice, in expectation — so the last column (the non-urgent
patients above the threshold that first keeps the target share of levels 1-2 at level <= 2, as a
share of all rows) bounds the over-triage of either family at that recall. Not covered: rules
outside the two families (another ranking, a full cost matrix), and thresholds that differ from fold
to fold, as the shipped out-of-fold figures' do (chosen on each fold's validation rows)."""


def feasibility(report: dict[str, Any]) -> str:
    return "\n".join(
        [
            "## Can any decision layer meet the operating-point goal? (oracle bound, KTAS out-of-fold)",
            "",
            FEASIBILITY_METHOD,
            "",
            feasibility_table(report),
            "",
            _feasibility_verdict(report),
        ]
    )


def _why(report: dict[str, Any]) -> str:
    kt, nh = report["results"][KT], report["results"][NH]
    best = max(
        (m for m in kt if m != SHIPPED and not m.startswith("ref_")),
        key=lambda m: kt[m]["argmax"]["accuracy"],
    )
    ours, rival = kt[SHIPPED]["argmax"], kt[best]["argmax"]
    lines = [
        "One model for every request: it takes exactly the `TriageRequest` fields (AVPU and the free-text "
        "complaint, which only KTAS has; the breadth of ages and complaints, which only NHAMCS has), and its "
        f"probabilities are calibrated (ECE {num(ours['ece'])} on KTAS, {num(nh[SHIPPED]['argmax']['ece'])} "
        "on NHAMCS 2020), which the decision layer and the responders' display rely on.",
        "Its nets are distilled from an MLP + gradient-boosting blend because the distilled nets beat "
        "the MLP recipe alone on the validation rows (NHAMCS 2019 and the KTAS inner validation parts) "
        "under a criterion written before the comparison (`experiments-distill/`), at the serving cost "
        "of the plain MLP ensemble; no test row was used to choose it.",
    ]
    if rival["accuracy"] > ours["accuracy"]:
        lines.append(
            f"It is not the best model everywhere. On KTAS, {LABELS[best]}, trained on KTAS alone, is more "
            f"accurate ({pct(rival['accuracy'])} exact vs {pct(ours['accuracy'])}; macro-F1 "
            f"{num(rival['macro_f1'])} vs {num(ours['macro_f1'])}) but "
            f"{'badly ' if rival['ece'] >= 0.05 else ''}calibrated (ECE {num(rival['ece'])}) and covers no "
            "children and no coded complaints."
        )
    else:
        lines.append(
            f"On KTAS it is more accurate than every baseline (best: {LABELS[best]}, "
            f"{pct(rival['accuracy'])} exact vs {pct(ours['accuracy'])})."
        )
    for dataset, name in ((NH, "NHAMCS 2020"), (KT, "KTAS")):
        rival_m, (over, _) = _cheapest_safe(report["results"][dataset])
        mine = _over_at(report["results"][dataset][SHIPPED]["curve"], NURSE_KTAS["under_triage"])
        if rival_m == SHIPPED:
            lines.append(
                f"At the nurses' under-triage rate, on {name} the shipped model's curve is the cheapest "
                f"({pct(over)} over-triage)."
            )
            continue
        lines.append(
            f"At the nurses' under-triage rate, on {name} the cheapest curve is "
            f"{LABELS.get(rival_m, rival_m)} ({pct(over)} over-triage); the shipped model's is "
            f"{pct(mine[0]) if mine else '-'}."
        )
    return " ".join(lines)


STATIC_METHOD = """\
## Protocol

* **Data** (read in place, sha256 in `model.json`): NHAMCS ED public-use files 2016-2020 (CDC/NCHS;
  label `IMMEDR` 1-5, rows with no triage or unknown level dropped) and the KTAS records of Moon et
  al. 2019 (label `KTAS_expert`). Sentinels as in each `PROVENANCE.md`: -9/-8 blank/unknown, 998 in
  `PULSE`/`BPDIAS` (Doppler/palpation), zero vitals, values outside `artemis_shared.limits` -> missing;
  `TEMPF` tenths of °F -> °C; KTAS `??`, `#BOŞ!`, empty -> missing, and a blank NRS with `Pain = 0` is 0.
* **Features** (`artemis_triage/features.py`, the same code in training and serving): age, the six vitals,
  pain 0-10 and shock index, clipped, median-imputed and z-scored with training-split statistics; a
  missing flag per input; ESI danger-zone flags; sex; AVPU one-hot plus missing flag (NHAMCS has none);
  injury plus missing flag; the complaint category (49 categories: NHAMCS via the RFV1 code,
  KTAS and the robot via the free-text mapper in `artemis_shared/complaints.py`). Never used: KTAS
  `KTAS_RN`, diagnosis, disposition, error group, length of stay, triage duration, mistriage, site,
  crowding; NHAMCS anything but the triage-time columns listed in `nhamcs.RAW_COLUMNS`.
* **Arrival by ambulance is not a feature.** It is not in `TriageRequest`, and every victim a robot
  finds at an incident would carry the same value ("effectively an ambulance case"), so it cannot rank
  victims; a constant 1 would only shift every prediction toward the ambulance-arrival case mix, a
  prior shift that the calibration and decision layers already control explicitly. What it is worth on
  NHAMCS is measured below (reference rows with and without it).
* **Splits**: NHAMCS by survey year — train 2016-2018, validation 2019, test 2020 (the baselines,
  which select nothing, train on 2016-2019). KTAS: stratified 5-fold x 2-repeat out-of-fold predictions;
  models that need a validation set take a stratified 20% of the training fold. No test row is used for
  fitting, scaling, resampling, early stopping, calibration or threshold choice.
* **Models**: the paper's MLP exactly (4x50 ReLU, softmax, Adamax lr 0.01, weight decay 1e-6,
  cross-entropy, 5000 steps of 128 rows, best validation accuracy kept) and the paper's Table 1 baselines
  (random forest 100 trees/bootstrap/Gini, Gaussian NB, RBF SVM C=1 on at most 6000 training rows
  with Platt-scaled probabilities) plus logistic regression and gradient boosting, all with SMOTE
  inside the training part only.
* **Shipped model** (`training/joint.py`, card in `services/triage-api/models/MODEL_CARD.md`): one model
  for both data sets on the joint schema. Training rows: NHAMCS 2016-2018 + KTAS training part, KTAS
  drawn as 20% of every batch; square-root inverse-frequency class weights; five 4x50 MLPs (Adamax lr
  0.002, weight decay 1e-6, batches of 256, at most 3000 steps, stop after 600 without improvement,
  best validation log-loss kept), logits averaged. They are distilled: each net's loss is the
  cross-entropy to a teacher's probabilities on the training rows (since 1.2.0 the whole loss; 1.1.0
  took half from the hard labels), the teacher being the mean
  log-probabilities of the same five-MLP recipe on the hard labels and a gradient boosting on the
  same rows and weights (HistGradientBoostingClassifier, learning rate 0.05, 15 leaves, 50 rows a
  leaf, L2 1.0, the round of the best validation log-loss kept, patience 100, at most 1000); the
  teacher is not shipped. Temperature + per-level bias fitted on the
  validation rows (NHAMCS 2019 and the KTAS validation part weighted equally); decision thresholds on
  the KTAS validation part. KTAS figures: this recipe refitted in every outer fold (its validation part
  a stratified 20% of the training fold); NHAMCS 2020 figures: the shipped weights themselves.
* **Leaky protocol (the paper's)**: z-score and SMOTE on all rows of a data set, then a random
  70/10/20 split of real + synthetic rows; run once for the paper MLP and the random forest.
* **Reference rows** ("Ref:") re-measure the issue's yardsticks: plain scikit-learn on vitals, age,
  sex, pain, ambulance, injury and the RFV1 3-digit group (NHAMCS) or a TF-IDF of the complaint
  (KTAS), no resampling.
* **Decision layer**: `features.decide` — the least urgent level k with P(level < k) <= alpha, and a
  guard that caps the level at 2 when P(level <= 2) >= critical. Chosen on the KTAS validation part:
  under-triage <= 10.3% (the nurses), over-triage <= 25% (relaxed in 1-point steps only if nothing
  qualifies), then the best levels-1-2 recall, then accuracy.
* **Metrics**: under-triage = predicted level less urgent than the reference; over-triage = more urgent;
  adjacent errors = share of errors one level off; ECE = top-label expected calibration error, 15 bins.
  KTAS figures are the mean of the two repeats (standard deviations in `report.json`).
"""

CAVEATS = """\
## Limits and caveats

* NHAMCS labels are each hospital's own triage decision, not an expert re-triage; level 1 is 1% of
  visits; 2020 is a COVID year with a different case mix. KTAS is 1267 adults from two Korean EDs;
  SpO2 is blank for every site-1 row (a recording practice) — see the per-site table.
* Neither data set is a mass-casualty incident. A robot's vitals are noisier than an ED's, and the
  model has not seen arrest-range vitals (clipped inputs): hard rules (START/JumpSTART) in triage-api
  must cover pulseless, apnoeic and unresponsive victims.
* The shipped recipe (joint training, KTAS share 20%, square-root class weights, learning rate 0.002,
  five-seed ensemble) was fixed after a handful of exploratory runs outside this pipeline, some of which
  printed NHAMCS 2020 and KTAS out-of-fold figures. Most differences were within run-to-run noise; the
  ensemble was kept because it beat a single network on both macro-F1 and kappa in a comparison on
  KTAS out-of-fold predictions — a choice made on the rows reported here, so those figures are mildly
  optimistic. Nothing was tuned after the protocol was fixed, except what validation-only
  comparisons decided (`experiments-model-v2/`: nothing changed; `experiments-gb-joint/`: the blend
  won but was not shipped for its serving cost; `experiments-distill/`: the distillation, under a
  criterion written before the runs, scored on NHAMCS 2019 and the KTAS inner validation parts
  only). The decision thresholds come from 254
  KTAS validation rows, so their test rates vary by a few points.
* The complaint mapper's agreement figures are consistency checks by the rule author (see above).
"""


PRIOR_SHIFT_INTRO = """\
### Is the macro-F1 gap in the probabilities or in the rule? (prior shift, test rows)

SMOTE grows every level to the largest level's count, so a SMOTE baseline's argmax decides as if the
five levels were equally likely. The shipped model's calibrated argmax decides under the real level
frequencies: the most accurate rule, but it seldom names level 5. `training/balanced.py` takes the
argmax of P(level | x) / P(level)^t, P(level) being the level frequencies of the rows the model learnt
from (NHAMCS 2016-2019; the KTAS training fold): t = 0 is the argmax, t = 1 equal priors (nothing
chosen). The "best t" rows pick t (0 to 1 in steps of 0.05) on the very rows they are scored on:
an **optimistic bound** on what one prior shift can do with these probabilities, not a result. The
bold row is a result: t chosen by `joint.fit` for macro-F1 on the validation rows (NHAMCS 2019 for
the shipped weights; each KTAS outer fold's validation part), like the decision thresholds; it was
added after the oracle rows had been seen, though nothing in its rule comes from the test rows. None
of this is what triage-api serves (it serves the decision layer) or counts in the goals above."""


def _run_code(report: dict[str, Any]) -> dict[str, Any]:
    """The commit of the run that made the predictions (older stores lack it: model.json's build)."""
    code: dict[str, Any] = report["run"].get("code", report["model_metadata"]["training"])
    return code


def render(report: dict[str, Any]) -> str:
    parts = [
        "# Triage model evaluation (issue #3)",
        "",
        f"Generated by `make evaluate` (at commit `{report['code']['commit'][:12]}`, code dirty: "
        f"{report['code']['code_dirty']}) from the predictions of `make train` at commit "
        f"`{_run_code(report)['commit'][:12]}` (code dirty: {_run_code(report)['code_dirty']}; the"
        f" shipped `model.json` records its own build, commit"
        f" `{report['model_metadata']['training']['commit'][:12]}`). Every number below "
        "is computed by `artemis_triage.training`; nothing is typed in by hand except the nurses' figures "
        f"quoted from `ktas/PROVENANCE.md` for cross-checking ({pct(NURSE_KTAS['accuracy'])} exact, "
        f"{pct(NURSE_KTAS['under_triage'])} under), which the report recomputes from the data.",
        "",
        "## Headline",
        "",
        _headline(report),
        "",
        "## Goals",
        "",
        goals(report),
        "",
        macro_f1_gap(report),
        "",
        PRIOR_SHIFT_INTRO,
        "",
        prior_shift(report),
        served(report),
        "",
        "## Why this model ships",
        "",
        _why(report),
        "",
        STATIC_METHOD,
    ]
    for dataset in (NH, KT):
        parts += [
            f"## {TITLE[dataset]}",
            "",
            overall(report, dataset),
            "",
            "Per level (argmax):",
            "",
            per_level(report, dataset),
            "",
        ]
    parts += [
        _survey(report),
        "",
        _ambulance(report),
        "",
        "![confusion NHAMCS](confusion_nhamcs_2020.png)",
        "",
        "![confusion KTAS](confusion_ktas.png)",
        "",
        "## KTAS: model vs nurses, per site",
        "",
        sites(report),
        "",
        "## Honest vs leaky SMOTE",
        "",
        leakage(report),
        "",
        "## Under- vs over-triage trade-off (every model)",
        "",
        "Each curve sweeps the quantile threshold alpha from 0.02 to 0.50 on the model's probabilities "
        "(guard off); the star is the shipped operating point, the square the nurses.",
        "",
        "![trade-off](tradeoff.png)",
        "",
        "Read off each model's curve on the test rows (descriptive only; the shipped thresholds were chosen "
        "on validation rows): the lowest over-triage, and the exact rate there, with under-triage at or "
        f"below the KTAS nurses' {pct(NURSE_KTAS['under_triage'])}.",
        "",
        at_nurse_under(report),
        "",
        feasibility(report),
        "",
        "## Calibration",
        "",
        "![reliability](reliability.png)",
        "",
        "## Complaint mapper",
        "",
        mapper(report),
        "",
        CAVEATS,
        "## Run",
        "",
        _timings(report),
        "",
    ]
    return "\n".join(parts)
