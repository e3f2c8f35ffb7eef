"""The runs an experiment can train: the paper's phase-2 model under each transfer strategy, and the
references beside it (learn.transfer describes each strategy)."""

from __future__ import annotations

from xmodal.core.errors import InputError

TRANSFER_STRATEGIES = ("head", "distill", "init_state")
STRATEGIES = ("none", *TRANSFER_STRATEGIES)
# run name -> (model, transfer strategy); the paper's model runs under the bare strategy name
RUNS = {
    **{strategy: ("lstm", strategy) for strategy in STRATEGIES},
    "gru_none": ("gru", "none"),
    "gru_head": ("gru", "head"),
    "gru_distill": ("gru", "distill"),
    "trees": ("trees", "none"),
}


def parse_run(run: str) -> tuple[str, str]:
    """A run's model ('lstm', 'gru' or 'trees') and transfer strategy."""
    if run not in RUNS:
        raise InputError("config: learning.strategies", f"unknown run {run!r}; choose from {list(RUNS)}")
    return RUNS[run]
