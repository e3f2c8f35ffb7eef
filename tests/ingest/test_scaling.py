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


def test_constant_and_spike_dominated_channels_are_named_in_the_log(tmp_path, caplog):
    values = np.random.default_rng(1).normal(size=(500, 30))
    values[:, CHANNEL_NAMES.index("mic_1")] = 0.3  # a sensor that never moved
    values[7, CHANNEL_NAMES.index("ft_fz")] = 1e4  # one huge spike
    pd.DataFrame(values, columns=CHANNEL_NAMES).to_parquet(tmp_path / "a.parquet")
    with caplog.at_level("WARNING", logger="xmodal.ingest.scaling"):
        scalers = fit_scalers([tmp_path / "a.parquet"], tmp_path / "s.json", 0.2, 0.8)
    messages = " | ".join(caplog.messages)
    assert "channel mic_1 is constant" in messages and "channel ft_fz: 98 %" in messages
    assert len(caplog.messages) == 2  # the ordinary channels are not named
    # the defined behaviour: a constant channel reads `low`, the others keep min-max
    scaled = normalise(values, scalers)
    assert np.all(scaled[:, CHANNEL_NAMES.index("mic_1")] == 0.2) and np.isfinite(scaled).all()
