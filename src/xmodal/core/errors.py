"""The one exception type for bad user input: it always names the file or key at fault; and a write
that ran out of disk space, named by its folder, its file and the space left."""

from __future__ import annotations

import errno
import math
import os
import shutil
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

DISK_FULL = (errno.ENOSPC, errno.EDQUOT)  # no space left on the device; the user's quota used up


class InputError(Exception):
    """Bad recording, image, metadata or config. The message names the culprit and the problem."""

    def __init__(self, where: object, problem: str):
        self.where = str(where)
        self.problem = problem
        super().__init__(f"{self.where}: {problem}")


def check_finite(value: object, where: object, key: str = "") -> None:
    """NaN and infinity are never meant as values (YAML and JSON schema let them through): refuse them,
    naming `where` (a file or "config") and the dotted key."""
    if isinstance(value, dict):
        for k, v in value.items():
            check_finite(v, where, f"{key}.{k}" if key else str(k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            check_finite(v, where, f"{key}[{i}]")
    elif isinstance(value, float) and not math.isfinite(value):
        raise InputError(where, f"{key}: {value} is not a finite number")


def is_disk_full(err: BaseException) -> bool:
    return isinstance(err, OSError) and err.errno in DISK_FULL


@contextmanager
def writing(path: Path | str) -> Iterator[None]:
    """Name `path` on an OSError raised while writing it that names no file: pyarrow's writes and a
    buffered file's write or final flush raise without one, and a full disk should say which file it stopped."""
    try:
        yield
    except OSError as err:
        if err.filename is None:
            err.filename = str(path)
        raise


class DiskFullError(OSError):
    """A write that ran out of space (DISK_FULL), named as the user finds it: the output folder, and the
    file in it when its writer said which (`writing`)."""

    def __init__(self, err: OSError, folder: Path | str, file: Path | str | None = None):
        super().__init__(err.errno, os.strerror(err.errno), None if file is None else str(file))
        self.folder = Path(folder)

    @classmethod
    def from_staged(cls, err: OSError, scratches: Sequence[Path], finals: Sequence[Path]) -> DiskFullError:
        """`err`, raised while a step wrote into scratch folders (each staged for the final folder beside
        it in `finals`), named by the final folders: the scratch folders are gone when anyone reads it."""
        if isinstance(err, cls):
            return err
        if err.filename is None:
            return cls(err, os.path.commonpath([str(final) for final in finals]))
        file = Path(os.fsdecode(err.filename))
        for scratch, final in zip(scratches, finals):
            if file.is_relative_to(scratch):
                return cls(err, final, final / file.relative_to(scratch))
        return cls(err, file.parent, file)


def disk_full_line(err: OSError) -> str:
    """One line for a write that ran out of space: the file (when its writer said), its folder and the space
    left there; without either, the working directory, where the workflow's data and results live."""
    file = None if err.filename is None else Path(os.fsdecode(err.filename))
    folder = err.folder if isinstance(err, DiskFullError) else file.parent if file else Path.cwd()
    what = f"writing {file}" if file else "writing a file (its writer did not say which)"
    return f"{os.strerror(err.errno)}: {what} into {folder} failed, {free_space(folder)} free there"


def free_space(folder: Path | str) -> str:
    """The space an unprivileged user may still write on the file system of `folder` (or of its nearest
    existing parent: a failed step may have left no folder), e.g. '83.2 GB'."""
    path = Path(folder).absolute()
    while not path.exists():
        path = path.parent
    size, units = float(shutil.disk_usage(path).free), ["B", "kB", "MB", "GB", "TB"]
    while size >= 1000 and len(units) > 1:
        size, units = size / 1000, units[1:]
    return f"{size:.0f} B" if units[0] == "B" else f"{size:.1f} {units[0]}"
