"""What a phase-2 model's last layer means, and the loss it is trained with.

Two readings of the same head (config: learning.phase2.shape_loss):
  regression  the paper's: five sigmoid outputs, shape as one regressed label value.
  class       position and orientation as before (four sigmoid outputs), shape as one logit per
              class, trained with cross-entropy.
Either way a model's 'prediction' has the five target columns (xmodal.core.targets.TARGETS): with
the class loss the shape column holds the label value of the most likely class, so evaluation,
model files and online recognition read both alike.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

SHAPE_LOSSES = ("regression", "class")
N_REGRESSED = 4  # x, y, sin 2θ, cos 2θ: regressed under both losses


def head_outputs(shape_loss: str, n_classes: int) -> int:
    """Width of the head: 5 for the paper's regression, 4 + one logit per shape class for the class loss."""
    if shape_loss not in SHAPE_LOSSES:
        raise ValueError(f"unknown shape loss {shape_loss!r}; choose from {list(SHAPE_LOSSES)}")
    return N_REGRESSED + 1 if shape_loss == "regression" else N_REGRESSED + n_classes


def readout(raw: torch.Tensor, shape_values: torch.Tensor | None) -> dict:
    """The head's raw output (..., N, width) as {'prediction' (..., N, 5)[, 'shape_logits' (..., N, classes)]}.

    shape_values: None for the regression head, else the label value of each class, broadcastable
    to the logits (..., 1, classes)."""
    if shape_values is None:
        return {"prediction": torch.sigmoid(raw)}
    logits = raw[..., N_REGRESSED:]
    values = shape_values.expand_as(logits)
    shape = values.gather(-1, logits.argmax(-1, keepdim=True))
    return {"prediction": torch.cat([torch.sigmoid(raw[..., :N_REGRESSED]), shape], -1), "shape_logits": logits}


def recognition_loss(out: dict, targets: torch.Tensor, classes: torch.Tensor) -> torch.Tensor:
    """Per model: the paper's squared error summed over the five outputs, mean over windows; under the
    class loss the shape term is the cross-entropy of its logits instead. targets (..., N, 5),
    classes (..., N) shape class indices -> (...)."""
    if "shape_logits" not in out:
        return prediction_error(out["prediction"], targets)
    regressed = ((out["prediction"][..., :N_REGRESSED] - targets[..., :N_REGRESSED]) ** 2).sum(-1)
    logits = out["shape_logits"]
    entropy = F.cross_entropy(logits.reshape(-1, logits.shape[-1]), classes.reshape(-1), reduction="none")
    return (regressed + entropy.view(classes.shape)).mean(-1)


def prediction_error(prediction: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    """The paper's phase-2 loss per model: squared error summed over the five outputs, mean over
    windows. prediction, targets: (..., N, 5) -> (...)."""
    return ((prediction - targets) ** 2).sum(-1).mean(-1)
