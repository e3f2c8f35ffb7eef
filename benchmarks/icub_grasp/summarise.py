"""benchmarks/results/icub_grasp.json from the run of benchmarks/icub_grasp/config.yaml: per model,
each seed's shape accuracy on the test grasps (per grasp and per window), the seeds at the
majority share (chance), and the best learned model's gap to ExtraTrees.

    python benchmarks/icub_grasp/summarise.py
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[2]
EVALUATION = ROOT / "results/icub_grasp/reproduction/evaluation"
sys.path.insert(0, str(ROOT / "benchmarks"))

from record import write_record  # noqa: E402

ABOUT = (
    "The learned models against ExtraTrees on real, camera-free tactile data, the iCub Grasp Dataset"
    " (benchmarks/icub_grasp/convert.py): each model's shape accuracy per seed on the test grasps, per grasp and per"
    " window, the seeds at or below the majority share (chance), and the best learned model's gap to ExtraTrees."
)


def main() -> None:
    per_seed = pd.read_csv(EVALUATION / "per_seed.csv")
    shares = pd.read_csv(EVALUATION / "majority_shares.csv").set_index(["split", "unit"])["majority_share"]
    out = {"units": {}}
    for unit in ("sequence", "window"):
        test = per_seed[(per_seed["split"] == "test") & (per_seed["unit"] == unit)]
        chance = float(shares[("test", unit)])
        models = {}
        for model, rows in test.groupby("model"):
            accuracy = rows.sort_values("seed")["shape_accuracy"]
            models[model] = {
                "seeds": rows["seed"].astype(int).tolist(),
                "shape_accuracy": [round(float(a), 4) for a in accuracy],
                "mean": round(float(accuracy.mean()), 4),
                "seeds_at_or_below_chance": int((accuracy <= chance + 1e-9).sum()),
            }
        trees = models["ExtraTrees reference"]["mean"]
        learned = {m: v["mean"] for m, v in models.items() if m.startswith(("baseline", "GRU"))}
        best = max(learned, key=learned.get)
        out["units"][unit] = {
            "majority_share": round(chance, 4),
            "models": models,
            "best_learned": best,
            "best_learned_minus_trees_points": round(100 * (learned[best] - trees), 2),
        }
    # the machine this summary runs on, which is the run's where both ran in one checkout
    command = "snakemake --cores 2 --configfile benchmarks/icub_grasp/config.yaml"
    write_record(ROOT / "benchmarks/results/icub_grasp.json", "icub_grasp", out, about=ABOUT, command=command)
    print(json.dumps(out["units"]["sequence"], indent=1))


if __name__ == "__main__":
    main()
