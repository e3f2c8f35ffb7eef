"""The one exception type for bad user input: it always names the file or key at fault."""

import math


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
