"""Outputs that appear only when the step that writes them succeeds."""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path

from xmodal.core.errors import DiskFullError, is_disk_full

EVERY_FILE = ("**/*",)  # the patterns of a folder that one step writes alone


@contextmanager
def staged_files(*folders: Path | str) -> Iterator[list[Path]]:
    """Yield one scratch folder per output folder; when the block succeeds, each file written there
    moves (os.replace, one rename per file) into its folder, and when it fails none does. A step
    that writes more files than its rule declares (tables beside the declared ones, a figure's svg
    beside its png) then leaves nothing behind on failure, as Snakemake does for the declared ones.
    The scratch folders sit beside their folders, on the same file system, so the renames are atomic.
    A full disk is named by the output folders, not by the scratch folders that are gone by then."""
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
    except OSError as err:
        if is_disk_full(err):
            raise DiskFullError.from_staged(err, scratches, finals) from err
        raise
    finally:
        for scratch in scratches:
            shutil.rmtree(scratch, ignore_errors=True)


@contextmanager
def replaced_files(owned: Mapping[Path | str, Sequence[str]]) -> Iterator[list[Path]]:
    """`staged_files` for a step that reruns into folders it has written before. `owned` maps each output
    folder to the glob patterns of the files the step writes there (EVERY_FILE for a folder that is its
    alone, `stems` in one it shares). When the block succeeds, the owned files are exactly those it wrote
    now: a file of the previous run that this one did not write goes. When it fails, every owned file of
    the previous run goes too, as Snakemake deletes a failed job's declared outputs: an earlier run's
    table or figure never stays beside a failed rerun, where it would pass for this run's."""
    folders = [Path(f) for f in owned]
    written: list[set[Path]] = []
    try:
        with staged_files(*folders) as scratches:
            yield scratches
            for scratch, patterns in zip(scratches, owned.values()):
                written.append(_written(scratch, patterns))
    except BaseException:
        for folder, patterns in zip(folders, owned.values()):
            _remove(_matching(folder, patterns))
        raise
    for folder, patterns, new in zip(folders, owned.values(), written):
        _remove(path for path in _matching(folder, patterns) if path.relative_to(folder) not in new)


def stems(*names: str) -> tuple[str, ...]:
    """The patterns of the files written under each stem in a shared folder: a figure's png and svg."""
    return tuple(f"{name}.*" for name in names)


def _written(scratch: Path, patterns: Sequence[str]) -> set[Path]:
    """The files the step wrote (relative to its scratch folder), each one it owns: a file outside its
    patterns would stay behind on the next failure."""
    every = {path.relative_to(scratch) for path in _matching(scratch, EVERY_FILE)}
    unowned = every - {path.relative_to(scratch) for path in _matching(scratch, patterns)}
    if unowned:
        raise ValueError(f"the step wrote {sorted(map(str, unowned))}, outside the files it owns ({list(patterns)})")
    return every


def _matching(folder: Path, patterns: Sequence[str]) -> set[Path]:
    return {path for pattern in patterns for path in folder.glob(pattern) if path.is_file()}


def _remove(paths: Iterable[Path]) -> None:
    for path in paths:
        path.unlink(missing_ok=True)


@contextmanager
def staged_paths(*paths: Path | str) -> Iterator[list[Path]]:
    """`staged_files` for a step's output files: yields each path moved into the scratch folder of its
    own folder (the same name), so that a step written against its output paths needs no other change."""
    finals = [Path(p) for p in paths]
    folders = list(dict.fromkeys(p.parent for p in finals))
    with staged_files(*folders) as scratches:
        scratch_of = dict(zip(folders, scratches))
        yield [scratch_of[p.parent] / p.name for p in finals]
