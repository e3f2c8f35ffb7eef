"""What a twin dataset holds, as digests that travel with the results: a run on another machine can
tell whether its twin is the one behind the published numbers (docs/twin.md, "Numbers across machines").

Per recording: a digest of its signals (every column's values as stored, float64 bytes, in column
order), of its simulator truth, and of its camera frames (the decoded pixels, in frame order); per
snapshot, of its pixels. A difference in the last bit of one value changes its recording's digest.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
from importlib import metadata
from pathlib import Path

import numpy as np
import pandas as pd

from xmodal.raw.format import read_image

KINDS = ("signals", "truth", "frames", "pixels")


def table_digest(path: Path) -> str:
    table = pd.read_parquet(path)
    h = hashlib.sha256()
    for column in table.columns:
        h.update(str(column).encode())
        h.update(np.ascontiguousarray(table[column].to_numpy()).tobytes())
    return h.hexdigest()[:16]


def pixels_digest(paths: list[Path]) -> str:
    h = hashlib.sha256()
    for path in paths:
        h.update(read_image(path).tobytes())
    return h.hexdigest()[:16]


def twin_digests(sequence_shards: list, snapshot_shards: list, root: Path | str) -> dict[str, dict[str, str]]:
    """{item: {kind: digest}} for every recording of the sequence shards and every snapshot image of
    the snapshot shards; items are named by their path below the dataset's root."""
    root = Path(root)
    items: dict[str, dict[str, str]] = {}
    for shard in map(Path, sequence_shards):
        for recording in sorted(p for p in shard.iterdir() if p.is_dir()):
            entry = {"signals": table_digest(recording / "signals.parquet")}
            if (recording / "truth.parquet").is_file():
                entry["truth"] = table_digest(recording / "truth.parquet")
            frames = sorted((recording / "frames").glob("*.png"))
            if frames:
                entry["frames"] = pixels_digest(frames)
            items[str(recording.relative_to(root))] = entry
    for shard in map(Path, snapshot_shards):
        for image in sorted(shard.glob("*.png")):
            items[str(image.relative_to(root))] = {"pixels": pixels_digest([image])}
    return items


def dataset_digest(items: dict[str, dict[str, str]]) -> str:
    """One digest of the whole dataset's content, for a line of text."""
    return hashlib.sha256(json.dumps(items, sort_keys=True).encode()).hexdigest()[:16]


def compare_digests(mine: dict, reference: dict) -> dict:
    """How a twin differs from a reference: per kind, the items whose digest differs, the first of
    them; the items only one of the two has."""
    shared = sorted(set(mine) & set(reference))
    differs: dict[str, list[str]] = {}
    for item in shared:
        for kind in KINDS:
            if mine[item].get(kind) != reference[item].get(kind):
                differs.setdefault(kind, []).append(item)
    return {
        "items_compared": len(shared),
        "only_here": len(set(mine) - set(reference)),
        "only_in_reference": len(set(reference) - set(mine)),
        "differing": {kind: len(items) for kind, items in differs.items()},
        "first_differing": {kind: items[0] for kind, items in differs.items()},
        "recordings_differing": len({i for items in differs.values() for i in items}),
        "identical": not differs and set(mine) == set(reference),
    }


CPU_ID_FIELDS = (
    ("cpu family", "family"),
    ("model", "model"),
    ("stepping", "stepping"),
    ("CPU implementer", "implementer"),  # ARM
    ("CPU part", "part"),
    ("CPU variant", "variant"),
)


def cpu_description(cpuinfo: Path | str = "/proc/cpuinfo") -> tuple[str, str | None]:
    """The CPU's model name and, where cpuinfo has them, its family, model and stepping (ARM: its
    implementer, part and variant): two CPUs of one name can be different generations, and compute
    differently."""
    cpu = platform.processor() or platform.machine()
    try:
        text = Path(cpuinfo).read_text()
    except OSError:
        return cpu, None
    fields: dict[str, str] = {}
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if not key.strip():
            break  # the first processor's block is enough
        fields.setdefault(key.strip(), value.strip())
    ident = " ".join(f"{name} {fields[key]}" for key, name in CPU_ID_FIELDS if key in fields)
    return fields.get("model name", cpu), (ident or None)


def machine() -> dict:
    """The CPU, the numeric libraries' code-path pins in effect (xmodal.core.numerics) and the versions
    the twin's numbers can depend on (docs/twin.md)."""
    from numpy._core._multiarray_umath import __cpu_features__

    from xmodal.core.numerics import PINS

    cpu, ident = cpu_description()
    versions = {}
    for package in ("mujoco", "numpy", "torch", "opencv-python-headless", "scipy"):
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            continue
    return {
        "cpu": cpu,
        "cpu_id": ident,
        "avx2": bool(__cpu_features__.get("AVX2")),
        "avx512f": bool(__cpu_features__.get("AVX512F")),
        "pins": {name: os.environ[name] for name in PINS if name in os.environ},
        "python": platform.python_version(),
        "versions": versions,
    }


def renderer() -> str:
    """The OpenGL renderer MuJoCo's offscreen context runs on (llvmpipe: Mesa on the CPU)."""
    try:
        import mujoco
        from OpenGL import GL

        context = mujoco.GLContext(16, 16)
        context.make_current()
        try:
            return " ".join(GL.glGetString(name).decode() for name in (GL.GL_RENDERER, GL.GL_VERSION))
        finally:
            context.free()
    except Exception as err:  # no renderer is no reason to fail the check: say so instead
        return f"unknown ({type(err).__name__})"


def check_twin(
    sequence_shards: list, snapshot_shards: list, root, reference: Path | str | None, out: Path | str
) -> dict:
    """Rule digest_twin: this twin's digests, the machine, and the comparison with the digests of the
    twin behind the committed numbers (reference; None or absent: nothing to compare with)."""
    items = twin_digests(sequence_shards, snapshot_shards, root)
    record = {
        "dataset_digest": dataset_digest(items),
        "recordings": sum(1 for k in items if k.startswith("sequences/")),
        "snapshots": sum(1 for k in items if k.startswith("snapshots/")),
        "machine": {**machine(), "renderer": renderer()},
    }
    if reference is not None and Path(reference).is_file():
        known = json.loads(Path(reference).read_text())
        record["reference"] = {
            "file": str(reference),
            "dataset_digest": known["dataset_digest"],
            "machine": known["machine"],
        }
        record["comparison"] = compare_digests(items, known["items"])
    else:
        record["comparison"] = None
    record["items"] = items
    Path(out).write_text(json.dumps(record, indent=1, sort_keys=True))
    return record


def difference_message(record: dict) -> str | None:
    """The line a finished run prints when its twin is not the reference's (None when it is, or when
    there is no reference)."""
    comparison = record.get("comparison")
    if not comparison or comparison["identical"]:
        return None
    kinds = "/".join(sorted(comparison["differing"])) or "recordings"
    return (
        f"your twin differs from the one behind {record['reference']['file']} in "
        f"{comparison['recordings_differing']} recordings ({kinds}); expect the numbers to move within the "
        "between-dataset spread (snakemake --cores 2 robustness)"
    )
