"""Short, stable digests of settings and files (checkpoint keys, artifact ids)."""

from __future__ import annotations

import hashlib
import json


def digest(settings: dict) -> str:
    return hashlib.sha256(json.dumps(settings, sort_keys=True, default=str).encode()).hexdigest()[:12]


def file_digest(paths: list) -> str:
    """Checksum of a job's input files, so a checkpoint is never resumed on other data."""
    h = hashlib.sha256()
    for path in paths:
        with open(path, "rb") as handle:
            for block in iter(lambda: handle.read(1 << 20), b""):
                h.update(block)
    return h.hexdigest()[:12]
