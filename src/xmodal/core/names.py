"""Names that become file or folder names (objects, recordings): one rule for all, checked where they enter."""

from __future__ import annotations

import os
import re
from pathlib import Path

from xmodal.core.errors import InputError

# letters, digits and '_' first, then also '.' and '-': never '..', '/', a leading dot or an empty name
NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")
# object ids are also Snakemake wildcards and column values: no '.' or '-'
OBJECT_ID = re.compile(r"^[A-Za-z0-9_]+$")


def check_name(value: object, what: str, where: Path | str, pattern: re.Pattern = NAME) -> str:
    """`value` as a name that is safe as one path component; an InputError naming `where` otherwise."""
    if not isinstance(value, str) or not pattern.fullmatch(value):
        raise InputError(
            where,
            f"{what} {value!r} may hold only letters, digits and '_'"
            + (", '.' and '-' (not first)" if pattern is NAME else ""),
        )
    return value


def inside(root: Path | str, path: Path | str, where: Path | str) -> Path:
    """`path`, once its name puts it inside `root` ('..' resolved; links inside are the data's own)."""
    root_name = Path(os.path.normpath(os.path.abspath(root)))
    name = Path(os.path.normpath(os.path.abspath(path)))
    if name != root_name and root_name not in name.parents:
        raise InputError(where, f"{path} would lie outside {root}")
    return Path(path)
