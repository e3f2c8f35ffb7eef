"""The ExtraTrees reference: summary features of each window, one regressor for position and
orientation and one classifier for shape, on the same windows, validation split and seeds as phase 2.

It has no epochs, so it writes no history, and no model file: a fitted scikit-learn model can only
be stored as a pickle, which runs code when it is loaded. Its predictions and metrics are kept.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
from sklearn.ensemble import ExtraTreesClassifier, ExtraTreesRegressor

from xmodal.core import targets as tg
from xmodal.datasets.informativeness import summary_features
from xmodal.datasets.splits import validation_sequences
from xmodal.learn.haptic import flag_collapse, prediction_table, training_sets
from xmodal.learn.metrics import recognition_metrics
from xmodal.raw.metadata import DatasetMetadata

log = logging.getLogger("xmodal.trees")


def train_trees(windows: dict, meta: DatasetMetadata, params: dict, seeds: list[int], outs: list[dict]) -> list[dict]:
    """One ExtraTrees reference per seed (random_state = seed, its own validation split held out).

    params: n_estimators, val_sequences_per_object, train_sequences (None: all), channels."""
    sets, _ = training_sets(windows, params["channels"], params.get("train_sequences"), meta)
    features = {split: summary_features(d["X"]) for split, d in sets.items()}
    train = sets["train"]
    values = np.sort(meta.shape_values)
    results, predictions = [], {split: [] for split in sets}
    for seed in seeds:
        fit = ~validation_sequences(train["recording"], train["object"], params["val_sequences_per_object"], seed)
        trees = {"n_estimators": params["n_estimators"], "random_state": seed, "n_jobs": 1}
        # regressed in the models' [0.2, 0.8] scale, so that millimetres do not outweigh orientation
        scaled = tg.to_model(train["y"], meta.box_inner_mm)[fit, : tg.SHAPE]
        regressor = ExtraTreesRegressor(**trees).fit(features["train"][fit], scaled)
        classes = tg.shape_class(train["y"][fit, tg.SHAPE], meta.shape_values)
        classifier = ExtraTreesClassifier(**trees).fit(features["train"][fit], classes)
        for split in sets:
            shape = values[classifier.predict(features[split])]
            regressed = np.column_stack([regressor.predict(features[split]), shape])
            predictions[split].append(tg.from_model(regressed, meta.box_inner_mm))
        results.append(
            {
                "strategy": "trees",
                "seed": seed,
                "best_epoch": None,
                "epochs_run": None,
                "train_sequences_per_object": params.get("train_sequences"),
                "train_windows": int(fit.sum()),
                "val_windows": int((~fit).sum()),
                **{
                    split: recognition_metrics(d["y"], predictions[split][-1], d["object"], meta)
                    for split, d in sets.items()
                },
                "collapsed": flag_collapse(
                    "trees", seed, train, predictions["train"][-1], np.flatnonzero(fit), np.flatnonzero(~fit), meta
                ),
            }
        )
        log.info("trees (seed %d): test %s", seed, results[-1]["test"])
    for k, (metrics, out) in enumerate(zip(results, outs)):
        Path(out["metrics"]).parent.mkdir(parents=True, exist_ok=True)
        prediction_table(sets, predictions, k).to_parquet(out["predictions"], index=False)
        Path(out["metrics"]).write_text(json.dumps(metrics, indent=2))
    return results
