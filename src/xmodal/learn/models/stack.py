"""What the training loop needs from K models trained as one computation."""

from __future__ import annotations

import torch


class Stack(torch.nn.Module):
    """K models with stacked parameters (a leading model axis). Subclasses give each model's own
    state and can drop models; position j of the stack is the j-th model still training."""

    def model_state(self, j: int) -> dict[str, torch.Tensor]:
        raise NotImplementedError

    def select(self, keep: list[int]) -> None:
        raise NotImplementedError


class SingleModel(Stack):
    """A stack of one ordinary module (K = 1)."""

    def __init__(self, model: torch.nn.Module):
        super().__init__()
        self.model = model

    def forward(self, *args, **kwargs):
        return self.model(*args, **kwargs)

    def model_state(self, j: int) -> dict[str, torch.Tensor]:
        return {k: v.detach().clone() for k, v in self.model.state_dict().items()}

    def select(self, keep: list[int]) -> None:
        if keep != [0]:
            raise ValueError(f"a single model cannot keep {keep}")


class LossWeighted(Stack):
    """A stack with a learnable log-variance per loss term and model (loss_balance: uncertainty).

    The weights are a training device, not part of a model: `model_state` is the inner model's, so
    model files are the same as under the other balances. They sit beside the stacked parameters,
    row j for the j-th model still training, and leave the stack with their model."""

    def __init__(self, inner: Stack, n_terms: int):
        super().__init__()
        self.inner = inner
        self.log_var = torch.nn.Parameter(torch.zeros(len(inner), n_terms))  # weight exp(-0) = 1: the plain sum

    def __len__(self) -> int:
        return len(self.inner)

    def forward(self, *args, **kwargs):
        return self.inner(*args, **kwargs)

    def model_state(self, j: int) -> dict[str, torch.Tensor]:
        return self.inner.model_state(j)

    def select(self, keep: list[int]) -> None:
        self.inner.select(keep)
        with torch.no_grad():
            self.log_var = torch.nn.Parameter(self.log_var[keep].clone())
