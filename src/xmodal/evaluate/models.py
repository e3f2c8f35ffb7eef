"""The models every table and figure names, and the one colour each model has in every figure."""

from __future__ import annotations

VISION = "vision (phase 1)"
# one answer for every window, from the training labels: what a model that learned nothing scores
CONSTANT = "constant guess (training labels)"
MODEL_NAMES = {
    "head": "proposed (head)",
    "none": "baseline (none)",
    "distill": "distill",
    "init_state": "init_state (oracle)",
    "gru_none": "GRU reference (none)",
    "gru_head": "GRU reference (head)",
    "gru_distill": "GRU reference (distill)",
    "trees": "ExtraTrees reference",
}
# each target's metric, and how tables and figures label it
METRIC_OF = {"position": "position_error_mm", "orientation": "orientation_error_deg", "shape": "shape_accuracy"}
METRIC_LABELS = {
    "position_error_mm": "position error [mm]",
    "orientation_error_deg": "orientation error [deg]",
    "shape_accuracy": "shape accuracy",
}
# seaborn's "deep" palette, one fixed entry per model, so a model looks the same in every plot
MODEL_COLOURS = {
    VISION: "#55a868",
    MODEL_NAMES["head"]: "#4c72b0",
    MODEL_NAMES["none"]: "#dd8452",
    MODEL_NAMES["distill"]: "#8172b3",
    MODEL_NAMES["init_state"]: "#937860",
    MODEL_NAMES["gru_none"]: "#c44e52",
    MODEL_NAMES["gru_head"]: "#da8bc3",
    MODEL_NAMES["gru_distill"]: "#8c8c8c",
    MODEL_NAMES["trees"]: "#ccb974",
    CONSTANT: "#b0b0b0",
}


def palette(models) -> dict[str, str]:
    """Colours of the given models; a model without a fixed colour fails loudly."""
    missing = sorted(set(models) - set(MODEL_COLOURS))
    if missing:
        raise KeyError(f"no colour for model(s) {missing}: add them to xmodal.evaluate.models.MODEL_COLOURS")
    return {m: MODEL_COLOURS[m] for m in models}
