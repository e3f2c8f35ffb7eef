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
