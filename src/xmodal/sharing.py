"""The manifest of a published run: what a colleague's clone must match before it reuses the pull.

`snakemake publish` writes `results/<dataset>/published.json` (tracked by git, beside the DVC
pointers): the dataset, the experiments and folders shared, the commit, a digest of the resolved
config (and the config itself, to name what differs) and a digest of every workflow and package
file. After `dvc pull`, the touch step (`snakemake --touch published`) compares the clone with it and
refuses to mark anything done when the config or the code differ.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
from pathlib import Path

from xmodal import __version__
from xmodal.core.digests import digest
from xmodal.core.errors import InputError

CODE_GLOBS = (
    "pyproject.toml",
    "envs/*.yaml",
    "src/xmodal/**/*.yaml",
    "Snakefile",
    "workflow/**/*.smk",
    "workflow/**/*.py",
    "workflow/**/*.yaml",
    "src/xmodal/**/*.py",
    "src/xmodal/**/*.xml",
)


def code_digests(root: Path | str) -> dict[str, str]:
    """sha256 (12 hex) of every file the workflow runs, by path relative to `root`."""
    root = Path(root)
    files = sorted({p for pattern in CODE_GLOBS for p in root.glob(pattern) if p.is_file()})
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()[:12] for p in files}


def _objects_digest(config: dict, root: Path | str) -> str | None:
    """The objects file's content: the config only names it."""
    path = Path(root) / config.get("data", {}).get("objects_file", "")
    return hashlib.sha256(path.read_bytes()).hexdigest()[:12] if path.is_file() else None


def _commit(root: Path) -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return None
    return out.stdout.strip()


def manifest(config: dict, root: Path | str, dataset: str, experiments: list[str], folders: list[str]) -> dict:
    return {
        "dataset": dataset,
        "experiments": list(experiments),
        "folders": list(folders),
        "commit": _commit(Path(root)),
        "xmodal_version": __version__,
        "config_digest": digest(config),
        "objects_digest": _objects_digest(config, root),
        "config": json.loads(json.dumps(config, default=str)),
        "code": code_digests(root),
    }


def write_manifest(
    path: Path | str, config: dict, root: Path | str, dataset: str, experiments: list[str], folders: list[str]
) -> dict:
    data = manifest(config, root, dataset, experiments, folders)
    Path(path).write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    return data


def _differing_keys(a, b, prefix: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        keys = sorted(set(a) | set(b), key=str)
        return [k for key in keys for k in _differing_keys(a.get(key), b.get(key), f"{prefix}{key}.")]
    return [] if a == b else [prefix.rstrip(".")]


def manifest_problems(path: Path | str, config: dict, root: Path | str, dataset: str) -> list[str]:
    """What differs between this clone and the published run; empty when the pull may be marked done."""
    path = Path(path)
    if not path.is_file():
        return [f"{path} is missing: pull a commit that `snakemake publish` wrote, or publish first"]
    try:
        published = json.loads(path.read_text())
        config_digest, published_config, code = published["config_digest"], published["config"], published["code"]
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise InputError(path, f"is not a publish manifest ({err})") from err
    problems = []
    if published.get("dataset") != dataset:
        problems.append(f"it publishes dataset {published.get('dataset')!r}, this run is for {dataset!r}")
    if digest(config) != config_digest:
        keys = _differing_keys(published_config, json.loads(json.dumps(config, default=str)))
        problems.append(f"the config differs in {', '.join(keys) or 'its values'} (was --configfile the same?)")
    if published.get("objects_digest") != _objects_digest(config, root):
        problems.append(f"the objects file {config.get('data', {}).get('objects_file')} differs")
    ours = code_digests(root)
    changed = sorted(k for k in set(code) | set(ours) if code.get(k) != ours.get(k))
    if changed:
        shown = ", ".join(changed[:8]) + (f" and {len(changed) - 8} more" if len(changed) > 8 else "")
        problems.append(f"the code differs from commit {published.get('commit') or '?'}: {shown}")
    return problems
