"""Outputs that appear only when the step that writes them succeeds."""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def staged_files(*folders: Path | str) -> Iterator[list[Path]]:
    """Yield one scratch folder per output folder; when the block succeeds, each file written there
    moves (os.replace, one rename per file) into its folder, and when it fails none does. A step
    that writes more files than its rule declares (tables beside the declared ones, a figure's svg
    beside its png) then leaves nothing behind on failure, as Snakemake does for the declared ones.
    The scratch folders sit beside their folders, on the same file system, so the renames are atomic."""
    finals = [Path(f) for f in folders]
    scratches = []
    try:
        for final in finals:
            final.parent.mkdir(parents=True, exist_ok=True)
            scratches.append(Path(tempfile.mkdtemp(prefix=f".{final.name}.staged.", dir=final.parent)))
        yield scratches
        for final, scratch in zip(finals, scratches):
            final.mkdir(parents=True, exist_ok=True)
            for path in sorted(scratch.rglob("*")):
                if path.is_file():
                    target = final / path.relative_to(scratch)
                    target.parent.mkdir(parents=True, exist_ok=True)
                    os.replace(path, target)
    finally:
        for scratch in scratches:
            shutil.rmtree(scratch, ignore_errors=True)


@contextmanager
def staged_paths(*paths: Path | str) -> Iterator[list[Path]]:
    """`staged_files` for a step's output files: yields each path moved into the scratch folder of its
    own folder (the same name), so that a step written against its output paths needs no other change."""
    finals = [Path(p) for p in paths]
    folders = list(dict.fromkeys(p.parent for p in finals))
    with staged_files(*folders) as scratches:
        scratch_of = dict(zip(folders, scratches))
        yield [scratch_of[p.parent] / p.name for p in finals]
