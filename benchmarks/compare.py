"""Compare new benchmark results with the committed ones: every number both hold, with the ratio.

Each NEW.json is compared with the file of the same name in --against (default benchmarks/results,
the records benchmarks/README.md shows); both are records of the schema of benchmarks/record.py, and
what they compare is their `numbers`, path by path; ratio = new / committed, so above 1 is slower for a
time and faster for a rate (the key's name says which). Where the two records name different machines
(their `machine` and `versions`), the ratios compare the machines as much as the code, and the output
says so. Run by `make benchmark` after the benchmarks, or alone:

    python benchmarks/compare.py benchmarks/new/*.json [--against benchmarks/results]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from record import RecordError, read_record

REPO = Path(__file__).resolve().parents[1]
# list entries that carry one of these keys are matched by it rather than by position
LABEL_KEYS = ("name", "object", "rule", "strategy", "setting", "what")


def _label(entry, index: int) -> str:
    if isinstance(entry, dict):
        for key in LABEL_KEYS:
            if isinstance(entry.get(key), str):
                return entry[key]
        if all(isinstance(entry.get(k), int | float) for k in ("units", "patch_steps")):
            return ":".join(str(entry.get(k)) for k in ("units", "patch_steps", "step_encoder"))
    return str(index)


def numbers(record, prefix: str = "") -> dict[str, float]:
    """Every finite number of a JSON value (a record's `numbers`) by its path (a.b[label].c); booleans excluded."""
    found: dict[str, float] = {}
    if isinstance(record, dict):
        for key, value in record.items():
            found.update(numbers(value, f"{prefix}.{key}" if prefix else str(key)))
    elif isinstance(record, list):
        labels = [_label(entry, index) for index, entry in enumerate(record)]
        if len(set(labels)) < len(labels):  # entries a label does not tell apart: by position
            labels = [str(index) for index in range(len(record))]
        for label, entry in zip(labels, record):
            found.update(numbers(entry, f"{prefix}[{label}]"))
    elif isinstance(record, int | float) and not isinstance(record, bool) and math.isfinite(record):
        found[prefix] = float(record)
    return found


def compare(new: dict, committed: dict) -> list[tuple[str, float, float, float | None]]:
    """(path, committed, new, new / committed or None where committed is 0) for the paths both records'
    numbers hold."""
    old, now = numbers(committed["numbers"]), numbers(new["numbers"])
    rows = []
    for path in sorted(set(old) & set(now)):
        rows.append((path, old[path], now[path], now[path] / old[path] if old[path] else None))
    return rows


def machine_differences(new: dict, committed: dict) -> list[str]:
    """'key: committed -> new' for each field of the two records' machines and versions that differs (a
    field one of them lacks included: a record that does not say cannot be taken as the same machine)."""
    flat = [_flat({**(r.get("machine") or {}), "versions": r.get("versions") or {}}) for r in (committed, new)]
    keys = sorted(set(flat[0]) | set(flat[1]))
    return [
        f"{k}: {flat[0].get(k, 'not recorded')} -> {flat[1].get(k, 'not recorded')}"
        for k in keys
        if flat[0].get(k) != flat[1].get(k)
    ]


def _flat(record: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in record.items():
        name = f"{prefix}{key}"
        out.update(_flat(value, f"{name}.") if isinstance(value, dict) else {name: value})
    return out


def report(new_path: Path, against: Path) -> str:
    """The comparison of one new result with its committed namesake, as text."""
    committed_path = against / new_path.name
    if not committed_path.is_file():
        return f"{new_path.name}: NO COMMITTED RESULT in {against} to compare with (copy it there to record it)"
    new, committed = read_record(new_path), read_record(committed_path)
    lines = [f"{new_path.name}: new / committed ({committed_path})"]
    differences = machine_differences(new, committed)
    if differences:
        lines.append("  the machines differ, so the ratios compare them too: " + "; ".join(differences))
    rows = compare(new, committed)
    if not rows:
        lines.append("  no number in common")
    width = max((len(path) for path, *_ in rows), default=0)
    for path, old, now, ratio in rows:
        shown = "—" if ratio is None else f"{ratio:.2f}×"
        lines.append(f"  {path:<{width}}  {old:>12.6g}  {now:>12.6g}  {shown}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("new", nargs="+", type=Path, help="new result files (JSON)")
    parser.add_argument("--against", type=Path, default=REPO / "benchmarks/results", help="the committed results")
    args = parser.parse_args(argv)
    failed = False
    for path in args.new:
        try:
            if not path.is_file():
                raise RecordError(f"{path}: no such file")
            print(report(path, args.against))
        except RecordError as err:
            print(err, file=sys.stderr)
            failed = True
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
