"""Ablation plots draw every row of their table, and each model keeps its colour in every figure."""

import matplotlib.colors as mcolors
import numpy as np
import pandas as pd

from xmodal.evaluate.ablations import ablation_figure, setting_order
from xmodal.evaluate.models import MODEL_COLOURS, MODEL_NAMES, VISION


def rows(settings, models) -> pd.DataFrame:
    """Rows as collect() builds them: the table spans every axis, so its setting column holds Python objects."""
    rng = np.random.default_rng(0)
    table = pd.DataFrame(
        [
            {
                "axis": "alpha",
                "experiment": f"e{s}",
                "model": m,
                "seeds": 1,
                "position_error_mm": rng.uniform(5, 40),
                "orientation_error_deg": rng.uniform(5, 40),
                "shape_accuracy": rng.uniform(0, 1),
            }
            for s in settings
            for m in models
        ]
    )
    table["setting"] = pd.Series([s for s in settings for _ in models], dtype=object)
    return table


def drawn(fig) -> list[dict]:
    """Per panel: model colour -> the (x, y) points its line draws."""
    panels = []
    for ax in fig.axes:
        # the data lines (legend handles are lines without data)
        lines = [line for line in ax.lines if line.get_marker() not in (None, "None", "") and len(line.get_xdata())]
        panels.append({mcolors.to_hex(line.get_color()): np.column_stack(line.get_data()) for line in lines})
    return panels


def test_mixed_int_and_float_settings_are_all_drawn():
    # alpha 0 (an int in the config) beside 0.25 and 1: seaborn once dropped the ints
    models = [VISION, MODEL_NAMES["head"]]
    table = rows([0, 0.25, 1], models)
    for panel, metric in zip(
        drawn(ablation_figure(table, "alpha")), ("position_error_mm", "orientation_error_deg", "shape_accuracy")
    ):
        assert set(panel) == {MODEL_COLOURS[m] for m in models}
        for model in models:
            points = panel[MODEL_COLOURS[model]]
            expected = table[table["model"] == model][metric].to_numpy()  # settings listed in increasing order
            assert len(points) == 3 and np.isfinite(points).all()
            assert np.allclose(points[:, 1], expected)


def test_settings_sort_by_value_and_names_keep_their_order():
    assert setting_order([0.25, 0, 1, 0.25]) == ["0", "0.25", "1"]
    assert setting_order(["reproduction", "strategies"]) == ["reproduction", "strategies"]


def test_a_model_has_one_colour_in_every_ablation():
    first = drawn(ablation_figure(rows([0, 1], [MODEL_NAMES["head"], MODEL_NAMES["none"]]), "alpha"))[0]
    second = drawn(ablation_figure(rows([50, 250], [MODEL_NAMES["none"], MODEL_NAMES["distill"]]), "window"))[0]
    assert MODEL_COLOURS[MODEL_NAMES["none"]] in first and MODEL_COLOURS[MODEL_NAMES["none"]] in second
