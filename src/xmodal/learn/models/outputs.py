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


# --- one scale for every target (config: loss_balance) -------------------------------------------
# none         the loss above: the paper's unweighted sum (the reproduction's).
# chance       each target's term divided by the loss of the best constant predictor of that term on
#              the model's own training windows, then the mean of the terms: a model that learned
#              nothing scores 1 on every term and overall, whatever each target's natural scale.
# uncertainty  Kendall, Gal & Cipolla (2018): a learned log-variance s per term and model, the loss
#              sum over terms of exp(-s) L + s (their simplified form, the same for every term).
LOSS_BALANCES = ("none", "chance", "uncertainty")
TERMS = ("position", "orientation", "shape")
TERM_COLUMNS = {"position": slice(0, 2), "orientation": slice(2, 4)}  # of the five target columns
# a term whose labels do not vary on the training windows (a fixed pose, one class) has nothing to
# learn and a constant predictor already scores 0 on it: it leaves the balanced loss rather than
# dividing by ~0 (labels are in [0.2, 0.8]; a varying target's chance loss is orders above this)
CHANCE_FLOOR = 1e-10


def loss_terms(out: dict, targets: torch.Tensor, classes: torch.Tensor) -> torch.Tensor:
    """Per model, each target's loss term (position, orientation, shape), mean over windows:
    (..., N, 5) targets, (..., N) classes -> (..., 3). Position and orientation: the squared error
    summed over their two outputs; shape: the regressed label's squared error, or under the class
    loss the cross-entropy."""
    prediction = out["prediction"]
    terms = [((prediction[..., c] - targets[..., c]) ** 2).sum(-1).mean(-1) for c in TERM_COLUMNS.values()]
    if "shape_logits" in out:
        logits = out["shape_logits"]
        entropy = F.cross_entropy(logits.reshape(-1, logits.shape[-1]), classes.reshape(-1), reduction="none")
        terms.append(entropy.view(classes.shape).mean(-1))
    else:
        terms.append(((prediction[..., 4] - targets[..., 4]) ** 2).mean(-1))
    return torch.stack(terms, -1)


def chance_losses(targets: torch.Tensor, classes: torch.Tensor, n_classes: int | None) -> torch.Tensor:
    """The loss of the best constant predictor of each term on these labels, per model: (..., N, 5),
    (..., N) -> (..., 3). Squared error: the labels' mean is best, its loss their variance (summed
    over a term's columns); cross-entropy (n_classes given: the class loss): the class frequencies
    are best, their loss the frequencies' entropy (nats, as F.cross_entropy)."""
    y = targets.double()
    spread = [y[..., c].var(-2, unbiased=False).sum(-1) for c in TERM_COLUMNS.values()]
    if n_classes is None:
        spread.append(y[..., 4].var(-1, unbiased=False))
    else:
        freq = F.one_hot(classes, n_classes).double().mean(-2)
        spread.append(-torch.special.xlogy(freq, freq).sum(-1))
    return torch.stack(spread, -1).to(targets.dtype)


def balanced_loss(terms: torch.Tensor, chance: torch.Tensor, log_var: torch.Tensor | None = None) -> torch.Tensor:
    """terms, chance (..., 3) -> (...). log_var None: the chance-scaled mean over the terms that have
    something to learn; else the uncertainty-weighted sum over them (log_var (..., 3))."""
    learnable = chance > CHANCE_FLOOR
    if log_var is None:
        scaled = torch.where(learnable, terms / chance.clamp_min(CHANCE_FLOOR), 0.0)
        return scaled.sum(-1) / learnable.sum(-1)
    return torch.where(learnable, torch.exp(-log_var) * terms + log_var, 0.0).sum(-1)


def chance_scaled(terms: torch.Tensor, chance: torch.Tensor) -> torch.Tensor:
    """Each term over its constant predictor's loss (1: learned nothing); NaN where the term has
    nothing to learn (and leaves the balanced loss)."""
    return torch.where(chance > CHANCE_FLOOR, terms / chance.clamp_min(CHANCE_FLOOR), torch.nan)
