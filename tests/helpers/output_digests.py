"""Digests of everything a run wrote under data/ and results/, minus what differs from run to run.

Used to show that a refactor leaves outputs byte-identical: run the quick configuration in two
checkouts, write each digest table, and compare them:

    python tests/helpers/output_digests.py OLD_WORKDIR > old.json
    python tests/helpers/output_digests.py NEW_WORKDIR > new.json
    python tests/helpers/output_digests.py --compare old.json new.json

Left out: per-job benchmarks (timings), the `seconds` column of training histories, the `<dc:date>`
and random element ids of SVG files, and every weight file's pickled metadata (`*.pt` are compared by their tensors).
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import re
import sys
from pathlib import Path

TIMING_COLUMNS = {"seconds"}
SKIPPED_PARTS = {"benchmarks", ".snakemake", "__pycache__", ".gitkeep", "README.md"}


def _csv_without_timings(data: bytes) -> bytes:
    import pandas as pd

    table = pd.read_csv(io.BytesIO(data))
    return table.drop(columns=[c for c in table.columns if c in TIMING_COLUMNS]).to_csv(index=False).encode()


def _tensors(value, prefix: str = ""):
    """(name, bytes) of every tensor or array inside a loaded checkpoint, in a stable order."""
    import numpy as np
    import torch

    if isinstance(value, torch.Tensor):
        yield prefix, value.detach().cpu().contiguous().numpy().tobytes()
    elif isinstance(value, np.ndarray):
        yield prefix, value.tobytes()
    elif isinstance(value, dict):
        for key in sorted(value, key=str):
            yield from _tensors(value[key], f"{prefix}/{key}")
    elif isinstance(value, list | tuple):
        for i, item in enumerate(value):
            yield from _tensors(item, f"{prefix}/{i}")


def _weights(path: Path) -> bytes:
    import torch

    digest = hashlib.sha256()
    # only outputs of the runs being compared are read here; the old layout pickled numpy arrays into .pt
    for name, data in _tensors(torch.load(path, map_location="cpu", weights_only=False)):
        digest.update(name.encode())
        digest.update(data)
    return digest.hexdigest().encode()


def normalised(path: Path) -> bytes:
    data = path.read_bytes()
    if path.suffix == ".svg":  # matplotlib stamps the date and draws random element ids
        data = re.sub(rb"<dc:date>[^<]*</dc:date>", b"", data)
        for k, name in enumerate(dict.fromkeys(re.findall(rb'id="([^"]+)"', data))):
            data = re.sub(rb"(?<=[\"#])" + re.escape(name) + rb"(?=[\")])", b"id%d" % k, data)
        return data
    if path.name == "history.csv":
        return _csv_without_timings(data)
    if path.suffix == ".pt":
        return _weights(path)
    return data


def digests(workdir: Path) -> dict[str, str]:
    out = {}
    for top in ("data", "results"):
        for path in sorted((workdir / top).rglob("*")):
            rel = path.relative_to(workdir)
            if path.is_file() and not SKIPPED_PARTS & set(rel.parts):
                out[str(rel)] = hashlib.sha256(normalised(path)).hexdigest()
    return out


def compare(old: dict[str, str], new: dict[str, str]) -> list[str]:
    problems = [f"only before: {k}" for k in sorted(old.keys() - new.keys())]
    problems += [f"only after: {k}" for k in sorted(new.keys() - old.keys())]
    problems += [f"differs: {k}" for k in sorted(old.keys() & new.keys()) if old[k] != new[k]]
    return problems


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("paths", nargs="+", type=Path)
    parser.add_argument("--compare", action="store_true", help="compare two digest tables")
    args = parser.parse_args()
    if args.compare:
        old, new = (json.loads(p.read_text()) for p in args.paths)
        problems = compare(old, new)
        print("\n".join(problems) or f"identical: {len(old)} files")
        return 1 if problems else 0
    json.dump(digests(args.paths[0]), sys.stdout, indent=1, sort_keys=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
