"""Collect per-seed metrics of an experiment into one table: mean and spread over seeds."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from xmodal.evaluate.models import METRIC_OF


def summarise(vision_paths: list, haptic_paths: list, table_csv, table_md, evaluation_json=None) -> pd.DataFrame:
    """The training jobs' own metrics per model and split, mean and spread over seeds. evaluation_json:
    the experiment's evaluation summary, whose left_out_targets (a label the same in every window, a
    fixed pose) are left out here too, with the reason."""
    left_out = json.loads(Path(evaluation_json).read_text())["left_out_targets"] if evaluation_json else {}
    metrics = [m for t, m in METRIC_OF.items() if t not in left_out]
    rows = []
    for path in vision_paths:
        m = json.loads(Path(path).read_text())
        rows.append(
            {
                "model": "vision (phase 1)",
                "split": "test",
                "seed": Path(path).parent.name,
                **{k: m["test"][k] for k in metrics},
            }
        )
    for path in haptic_paths:
        m = json.loads(Path(path).read_text())
        for split in ("test", "untrained"):
            if split in m:
                rows.append(
                    {
                        "model": f"phase 2: {m['strategy']}",
                        "split": split,
                        "seed": m["seed"],
                        "best_epoch": m["best_epoch"],
                        **{k: m[split][k] for k in metrics},
                    }
                )
    per_seed = pd.DataFrame(rows)
    stats = per_seed.groupby(["model", "split"])[metrics].agg(["mean", "std", "count"])
    stats.columns = [f"{a}_{b}" for a, b in stats.columns]
    stats = stats.reset_index()
    stats.to_csv(table_csv, index=False)
    reasons = "".join(f"\n\n{target} is left out: {why}." for target, why in left_out.items())
    Path(table_md).write_text(
        stats.to_markdown(index=False, floatfmt=".3f")
        + reasons
        + "\n\nPer seed:\n\n"
        + per_seed.to_markdown(index=False, floatfmt=".3f")
        + "\n"
    )
    return stats
