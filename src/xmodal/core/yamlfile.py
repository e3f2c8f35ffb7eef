"""YAML files from users, read with limits: a huge file or an alias bomb is an error, not a hang."""

from __future__ import annotations

from pathlib import Path

import yaml

from xmodal.core.errors import InputError

MAX_BYTES = 16 * 2**20  # far above any mapping, objects or dataset file
MAX_ALIASES = 1000  # anchors are handy, thousands of them are an attack
MAX_VALUES = 1_000_000  # once aliases are expanded


class LimitedLoader(yaml.SafeLoader):
    """SafeLoader that refuses more than MAX_ALIASES alias uses (billion-laughs documents)."""

    def __init__(self, stream):
        super().__init__(stream)
        self.aliases = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self.aliases += 1
            if self.aliases > MAX_ALIASES:
                raise yaml.YAMLError(f"more than {MAX_ALIASES} aliases (an alias bomb?)")
        return super().compose_node(parent, index)


def read_yaml(path: Path | str, what: str, loader: type[yaml.SafeLoader] = LimitedLoader) -> object:
    """The parsed file; unreadable, oversized or malformed YAML is an InputError naming the file."""
    path = Path(path)
    try:
        if path.stat().st_size > MAX_BYTES:
            raise InputError(path, f"{what} is larger than {MAX_BYTES >> 20} MiB")
        data = yaml.load(path.read_text(), Loader=loader)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise InputError(path, f"cannot read the {what} ({err})") from err
    try:
        size = expanded_size(data, MAX_VALUES)
    except RecursionError as err:  # an alias that contains itself
        raise InputError(path, f"{what} refers to itself through a YAML alias") from err
    if size > MAX_VALUES:  # shared nodes are cheap to load, not to walk
        raise InputError(path, f"{what} expands to more than {MAX_VALUES} values (YAML aliases?)")
    return data


def expanded_size(value, limit: int, seen: dict | None = None) -> int:
    """How many values `value` holds once aliases are expanded, counted without expanding (stops past limit)."""
    seen = {} if seen is None else seen
    if id(value) in seen:
        return seen[id(value)]
    if isinstance(value, dict):
        items = value.values()
    elif isinstance(value, list):
        items = value
    else:
        return 1
    total = 1
    for item in items:
        total += expanded_size(item, limit, seen)
        if total > limit:
            break
    seen[id(value)] = total
    return total
