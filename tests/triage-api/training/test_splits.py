"""Splits are temporal / out-of-fold, and SMOTE only ever sees training rows."""

from typing import Any

import numpy as np
import pandas as pd
import pytest
import torch

from artemis_triage.training import baselines, data, experiments, mlp


def test_split_is_temporal(nhamcs_2019: pd.DataFrame, nhamcs_2020: pd.DataFrame) -> None:
    early = nhamcs_2019.head(300).assign(year=2017)
    frame = pd.concat([early, nhamcs_2019, nhamcs_2020], ignore_index=True)
    split = data.by_year(frame)
    assert set(split.train["year"]) == {2017}
    assert set(split.validation["year"]) == {2019}
    assert set(split.test["year"]) == {2020}
    assert len(split.test) == len(nhamcs_2020)


def test_ktas_folds_cover_every_row_once_per_repeat(ktas_frame: pd.DataFrame) -> None:
    y = data.labels(ktas_frame)
    seen = np.zeros((data.KTAS_REPEATS, len(y)), dtype=int)
    for fold in data.ktas_folds(y):
        assert not set(fold.train) & set(fold.test)
        seen[fold.repeat, fold.test] += 1
        assert (y[fold.test] == 1).sum() >= 5  # stratified: level 1 (26 rows) in every fold
    assert (seen == 1).all()


class Spy:
    """Records which frames each preprocessing fit saw and what SMOTE was handed."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.fits: list[tuple[pd.DataFrame, np.ndarray]] = []
        self.smoted: list[np.ndarray] = []
        real_fit, real_smote = data.fit_encode, data.smote

        def fit_encode(train: pd.DataFrame, *others: pd.DataFrame) -> Any:
            spec, arrays = real_fit(train, *others)
            self.fits.append((train, arrays[0]))
            return spec, arrays

        def smote(x: np.ndarray, y: np.ndarray, seed: int = 0) -> Any:
            self.smoted.append(x)
            return real_smote(x, y, seed)

        def fast_model(name: str, x: np.ndarray, y: np.ndarray, x_eval: np.ndarray) -> np.ndarray:
            return np.full((len(x_eval), 5), 0.2)

        def fast_mlp(x: np.ndarray, *args: Any, **kwargs: Any) -> mlp.Fitted:
            return mlp.Fitted(mlp.build(x.shape[1], mlp.PAPER), 0, 0.0)

        monkeypatch.setattr(data, "fit_encode", fit_encode)
        monkeypatch.setattr(data, "smote", smote)
        monkeypatch.setattr(baselines, "fit_predict_proba", fast_model)
        monkeypatch.setattr(mlp, "train", fast_mlp)

    def smote_sources(self) -> list[pd.DataFrame]:
        """For every SMOTE call, the frame whose encoding it received (by identity)."""
        return [next(frame for frame, x_fit in self.fits if x_fit is x) for x in self.smoted]


def test_smote_sees_only_the_training_fold(monkeypatch: pytest.MonkeyPatch, ktas_frame: pd.DataFrame) -> None:
    spy = Spy(monkeypatch)
    k = ktas_frame.assign(row_id=np.arange(len(ktas_frame)))
    fold = next(data.ktas_folds(data.labels(k)))
    experiments._ktas_fold(k, fold)
    sources = spy.smote_sources()
    assert len(sources) == 2  # the baselines' and the paper MLP's training rows
    test_ids = set(k["row_id"].iloc[fold.test])
    for source in sources:
        assert not test_ids & set(source["row_id"])
    assert len(sources[0]) == len(fold.train)
    assert len(sources[1]) == round(len(fold.train) * (1 - data.INNER_VALIDATION))


def test_smote_never_sees_validation_or_test_years(
    monkeypatch: pytest.MonkeyPatch, nhamcs_2019: pd.DataFrame, nhamcs_2020: pd.DataFrame
) -> None:
    spy = Spy(monkeypatch)
    small = data.YearSplit(
        nhamcs_2019.head(400).assign(year=2018), nhamcs_2019.iloc[400:700], nhamcs_2020.head(300)
    )
    experiments.nhamcs_honest(experiments.Store(), small)
    years = [set(source["year"]) for source in spy.smote_sources()]
    assert years == [{2018, 2019}, {2018}]  # baselines: train+validation; MLP: train only
    assert all(2020 not in y for y in years)


def test_inner_split_is_disjoint_and_stratified(ktas_frame: pd.DataFrame) -> None:
    train, val = data.inner_split(ktas_frame.assign(row_id=np.arange(len(ktas_frame))), seed=3)
    assert not set(train["row_id"]) & set(val["row_id"])
    assert (val["label"] == 1).sum() == 5  # 26 level-1 rows x 20%


def test_mlp_keeps_the_best_validation_checkpoint(ktas_frame: pd.DataFrame) -> None:
    torch.set_num_threads(1)
    train, val = data.inner_split(ktas_frame, seed=0)
    _, (x, xv) = data.fit_encode(train, val)
    config = mlp.MlpConfig(steps=300, eval_every=25, select_on="nll")
    fitted = mlp.train(x, data.labels(train), xv, data.labels(val), config)
    logits = torch.from_numpy(mlp.logits(fitted.net, xv))
    nll = torch.nn.functional.cross_entropy(logits, torch.from_numpy(data.labels(val) - 1)).item()
    assert -nll == pytest.approx(fitted.best_score, rel=1e-5)
    assert fitted.best_step % 25 == 0 and 0 < fitted.best_step <= 300
