"""Hand-made phase-2 predictions for the evaluation tests: windows of known truth, answered by a model
that is close to it (`trained`) or by one constant answer (`constant`)."""

import numpy as np
import pandas as pd

from xmodal.core import targets as tg

SHAPES = {"box_a": 0.2, "box_b": 0.35, "ball": 0.5, "small_ball": 0.8}


def predictions(path, rng, predict, objects=("box_a", "box_b", "ball"), thetas=None, fixed_pose=False):
    """Windows of 3 recordings per object and split (4 windows each), truth drawn at random; the
    prediction is predict(truth) (n, 5)."""
    rows = []
    for split in ("train", "test"):
        for obj in objects:
            for rec in range(3):
                for step in range(4):
                    x, y = (0.0, 0.0) if fixed_pose else rng.uniform(-30, 30, 2)
                    theta = rng.choice(thetas) if thetas is not None else rng.uniform(0, 180)
                    angle = np.radians(2 * theta)
                    sin2t, cos2t = (0.0, 0.0) if obj in ("ball", "small_ball") else (np.sin(angle), np.cos(angle))
                    rows.append(
                        {
                            "split": split,
                            "recording": f"{split}-{obj}-{rec:03d}",
                            "object": obj,
                            "end_step": 250 + 50 * step,
                            "true": [x, y, sin2t, cos2t, SHAPES[obj]],
                        }
                    )
    truth = np.array([r.pop("true") for r in rows])
    frame = pd.DataFrame(rows)
    predicted = predict(truth)
    for i, c in enumerate(tg.TARGETS):
        frame[f"true_{c}"], frame[f"pred_{c}"] = truth[:, i], predicted[:, i]
    frame.to_parquet(path, index=False)
    return path


def trained(truth):
    rng = np.random.default_rng(int(abs(truth).sum() * 1000))  # each call's truth differs: so does its noise
    return truth + np.column_stack(
        [rng.normal(0, 2, (len(truth), 2)), rng.normal(0, 0.05, (len(truth), 2)), np.zeros(len(truth))]
    )


def constant(truth):
    return np.tile([1.0, -1.0, 0.0, 1.0, 0.2], (len(truth), 1))
