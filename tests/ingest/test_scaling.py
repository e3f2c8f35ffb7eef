"""Scalers: fitted on the training split, mapping it onto the paper's [0.2, 0.8]."""

import json

import numpy as np
import pandas as pd
import pytest

from xmodal.core.channels import CHANNEL_NAMES
from xmodal.ingest.scaling import fit_scalers, normalise


def test_scalers_map_training_range_to_paper_interval(tmp_path):
    table = pd.DataFrame(np.random.default_rng(0).normal(size=(50, 30)), columns=CHANNEL_NAMES)
    table.to_parquet(tmp_path / "a.parquet")
    scalers = fit_scalers([tmp_path / "a.parquet"], tmp_path / "s.json", 0.2, 0.8)
    scaled = normalise(table.to_numpy(), scalers)
    assert scaled.min(axis=0) == pytest.approx(np.full(30, 0.2)) and scaled.max(axis=0) == pytest.approx(
        np.full(30, 0.8)
    )
    assert json.loads((tmp_path / "s.json").read_text())["low"] == 0.2
