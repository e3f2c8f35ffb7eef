"""Each lab-log layout of tests/helpers/lab_layouts.py through the whole DAG, camera-free.

    python benchmarks/lab_layouts.py [--layouts vio_pose ...] [--out benchmarks/results/lab_layouts.json]

Per layout: write the log and the mapping a lab writes from docs/import.md, import it with the CLI
(warnings kept), then run the quick configuration on a private copy of the workflow with the
imported folder as `data.source: path`, and record the import's messages, the run's exit status and
wall time, the models evaluated and each model's test numbers; for a layout the workflow refuses
(DEGENERATE_LAYOUTS), the refusal it prints before any job. The tests import every layout and take it
to the windows; this script is the slower check that each one trains and evaluates.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import yaml
from record import write_record

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from helpers.lab_layouts import DEGENERATE_LAYOUTS, LAYOUTS, import_layout  # noqa: E402
from helpers.workflow import copy_workflow, snakemake  # noqa: E402

# what the workflow says of a lab's dataset when it starts: phase 1 left out, or the dataset refused
DAG_SAYS = ("phase 1 and the runs", "invalid data source")


class Messages(logging.Handler):
    def __init__(self):
        super().__init__(logging.INFO)
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        if record.levelno >= logging.WARNING:
            self.lines.append(record.getMessage())


def run_layout(name: str, work: Path) -> dict:
    messages = Messages()
    logging.getLogger("xmodal").addHandler(messages)
    try:
        raw, _, _ = import_layout(work / "lab", name)
    finally:
        logging.getLogger("xmodal").removeHandler(messages)
    workdir = copy_workflow(work / "wf")
    lab = work / "lab.yaml"
    lab.write_text(
        yaml.safe_dump({"dataset": name, "data": {"source": "path", "path": str(raw), "objects": ["prism_wood"]}})
    )
    start = time.perf_counter()
    result = snakemake(workdir, "--cores", "2", "all", "--configfile", "config/quick.yaml", str(lab), timeout=1800)
    seconds = time.perf_counter() - start
    said = result.stdout + result.stderr  # Snakemake prints a workflow error on stdout
    record = {
        "layout": name,
        "import_warnings": [m.split(": ", 1)[-1] for m in messages.lines],
        "dag_returncode": result.returncode,
        "dag_wall_s": round(seconds, 1),
        "dag_said": [line for line in said.splitlines() if any(k in line for k in DAG_SAYS)][:2],
    }
    overall = workdir / f"results/{name}/reproduction/evaluation/overall.csv"
    if overall.exists():
        table = pd.read_csv(overall)
        record["models"] = table.to_dict(orient="records")
    else:
        record["stderr_tail"] = said[-3000:]
    return record


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    every = sorted(LAYOUTS) + sorted(DEGENERATE_LAYOUTS)
    parser.add_argument("--layouts", nargs="*", default=every)
    parser.add_argument("--out", default=str(ROOT / "benchmarks/results/lab_layouts.json"))
    args = parser.parse_args()
    rows = []
    for name in args.layouts:
        with tempfile.TemporaryDirectory() as tmp:
            rows.append(run_layout(name, Path(tmp)))
        print(json.dumps({k: v for k, v in rows[-1].items() if k != "models"}), flush=True)
    about = (
        "Each lab-log layout of tests/helpers/lab_layouts.py imported with the CLI and run through the quick"
        " configuration's whole DAG, camera-free: the import's warnings, the run's exit status and wall time, and"
        " each evaluated model's test numbers; for a layout the workflow refuses, the refusal it prints."
    )
    command = "python benchmarks/lab_layouts.py" + (
        f" --layouts {' '.join(args.layouts)}" if args.layouts != every else ""
    )
    # the commit (git rev-parse --short HEAD, -dirty where the checkout has changes) and machine: write_record's
    write_record(args.out, "lab_layouts", {"results": rows}, about=about, command=command)


if __name__ == "__main__":
    main()
