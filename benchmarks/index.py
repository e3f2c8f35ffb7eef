"""benchmarks/README.md from the records in benchmarks/results/: per record its benchmark, what it
measures, how to rerun it, the commit and machine it ran on and its headline numbers.

    python benchmarks/index.py [--check]      # or: make benchmark-index

Every record is checked against the schema first (benchmarks/record.py); one that fails is named and
nothing is written. --check writes nothing and fails where benchmarks/README.md is not what the records
give (tests/benchmarks/test_index.py checks the same). The output depends on the records alone.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from record import RecordError, read_record

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
README = HERE / "README.md"

INLINE_LIST = 12  # a list of up to this many numbers or words is shown in one line or cell
ROWS = 12  # table rows shown of a list or a mapping
COLUMNS = 10  # table columns shown
CELL = 80  # characters in a table cell
VALUE = 200  # characters of a top-level value
LINE = 500  # characters of a one-line mapping
DEPTH = 3  # how deep nested tables go under numbers

HEADER = """# Benchmark records

Generated from the records in [results/](results/) by `python benchmarks/index.py` (`make benchmark-index`):
do not edit it by hand; change or add a record, then regenerate this file
(tests/benchmarks/test_index.py fails where the two differ). Every record has the fields of
[record.py](record.py): `benchmark` (the script that wrote it), `about`, `command` (how to rerun it),
`commit` (the code it ran on), `machine`, `versions` and `numbers` (everything measured); the records it
replaced stay in its `history`. `make benchmark` reruns the quick benchmarks into `benchmarks/new/` and
prints each number beside the record of the same name here, with the ratio (benchmarks/compare.py).
Below, per record, its top-level numbers and the first rows of its tables; the record holds them all.
"""


def render(results: Path = RESULTS) -> str:
    """The text of benchmarks/README.md for the records in `results`."""
    records = [(path.name, read_record(path)) for path in sorted(results.glob("*.json"))]
    lines = [HEADER, "| record | benchmark | commit | machine |", "| --- | --- | --- | --- |"]
    for name, record in records:
        anchor = "".join(c for c in name.lower() if c.isalnum() or c in "-_ ").replace(" ", "-")
        lines.append(
            f"| [{name}](#{anchor}) | {record['benchmark']} | {commit_line(record, short=True)} | "
            f"{cell(machine_line(record['machine']), CELL)} |"
        )
    for name, record in records:
        lines += ["", *section(name, record)]
    text = "\n".join(lines) + "\n"
    while "\n\n\n" in text:
        text = text.replace("\n\n\n", "\n\n")
    return text


def section(name: str, record: dict) -> list[str]:
    command = record["command"]
    commands = command if isinstance(command, list) else [command]
    lines = [f"## {name}", "", record["about"], ""]
    lines.append(f"- benchmark: `{record['benchmark']}`; the record: [results/{name}](results/{name})")
    if command is None:
        lines.append(f"- command: {record['command_note']}")
    else:
        lines.append("- command: " + "; ".join(f"`{c}`" for c in commands))
    lines.append(f"- commit: {commit_line(record)}")
    if record["machine"] is None:
        lines.append(f"- machine: {record['machine_note']}")
    else:
        note = f" ({record['machine_note']})" if "machine_note" in record else ""
        lines.append(f"- machine: {machine_line(record['machine'])}{note}")
    versions = record["versions"]
    if versions is None:
        lines.append(f"- versions: {record['versions_note']}")
    elif versions:
        lines.append("- versions: " + ", ".join(f"{k} {v}" for k, v in versions.items()))
    lines += ["", *numbers_lines(record["numbers"])]
    history = record.get("history", [])
    if history:
        lines += ["", f"Earlier records ({len(history)}, newest first; `history` in the record):", ""]
        for earlier in history:
            lines.append(f"- {commit_line(earlier)}: " + clip(scalars_line(earlier["numbers"]), LINE))
    return lines


def commit_line(record: dict, short: bool = False) -> str:
    if record["commit"] is not None:
        return record["commit"]
    return "not recorded" if short else record["commit_note"]


def machine_line(machine: dict | None) -> str:
    """The CPU in one line: its name and model, its widest vector instructions, its cores."""
    if machine is None:
        return "not recorded"
    parts = [machine["cpu"] + (f" ({machine['cpu_id']})" if machine.get("cpu_id") else "")]
    if machine.get("avx512f"):
        parts.append("AVX-512")
    elif machine.get("avx2"):
        parts.append("AVX2")
    if "cores" in machine:
        parts.append(f"{machine['cores']} cores")
    return ", ".join(parts)


def numbers_lines(numbers: dict) -> list[str]:
    top = [(k, v) for k, v in numbers.items() if inline(v)]
    lines = []
    if top:
        lines += ["| number | value |", "| --- | --- |"]
        lines += [f"| {k} | {cell(shown(v), VALUE)} |" for k, v in top]
    for key, value in numbers.items():
        if not inline(value):
            lines += block(key, value, 1)
    return lines


def block(path: str, value, depth: int) -> list[str]:
    """A nested value of `numbers` under its path: a line for a mapping of numbers, a table for a
    mapping of mappings or a list of mappings, the first values of a long list."""
    if isinstance(value, list):
        if all(isinstance(v, dict) for v in value):
            return ["", f"`{path}`:", "", *table([str(i) for i in range(len(value))], value, index=False)]
        return ["", f"`{path}`: " + clip(", ".join(shown(v) for v in value[:ROWS]), LINE) + more(len(value), ROWS)]
    if value and all(isinstance(v, dict) for v in value.values()):
        lines = ["", f"`{path}`:", "", *table(list(value), list(value.values()), index=True)]
        if depth < DEPTH:
            for row, entry in list(value.items())[:ROWS]:
                for key, child in entry.items():
                    if not inline(child) and isinstance(child, dict):
                        lines += block(f"{path}.{row}.{key}", child, depth + 1)
        return lines
    flat = [(k, v) for k, v in value.items() if inline(v)]
    lines = []
    if flat:
        lines = ["", f"`{path}`: " + clip(", ".join(f"{k} {shown(v)}" for k, v in flat), LINE)]
    if depth < DEPTH:
        for key, child in value.items():
            if not inline(child):
                lines += block(f"{path}.{key}", child, depth + 1)
    return lines


def table(labels: list[str], entries: list[dict], index: bool) -> list[str]:
    """A markdown table of the entries' fields (numbers and words first, then counts of what they
    nest), ROWS rows and COLUMNS columns at most, with a line on what is left out."""
    keys: list[str] = []
    for entry in entries:
        keys += [k for k in entry if k not in keys]
    keys = sorted(keys, key=lambda k: not all(inline(e.get(k)) for e in entries))  # stable: order kept
    shown_keys, hidden = keys[:COLUMNS], keys[COLUMNS:]
    head = ([""] if index else []) + shown_keys
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for label, entry in list(zip(labels, entries))[:ROWS]:
        cells = ([label] if index else []) + [cell(shown(entry[k]), CELL) if k in entry else "" for k in shown_keys]
        lines.append("| " + " | ".join(cells) + " |")
    left = []
    if len(entries) > ROWS:
        left.append(f"{plural(len(entries) - ROWS, 'more row')}")
    if hidden:
        left.append(f"{plural(len(hidden), 'more column')} ({clip(', '.join(hidden), CELL)})")
    if left:
        lines += ["", f"({'; '.join(left)} in the record.)"]
    return lines


def inline(value) -> bool:
    """Whether a value is shown in one cell: a number, a word, or a short list of them."""
    if isinstance(value, list):
        return len(value) <= INLINE_LIST and all(not isinstance(v, dict | list) for v in value)
    return not isinstance(value, dict)


def shown(value) -> str:
    if isinstance(value, dict):
        return f"{{{len(value)} fields}}"
    if isinstance(value, list):
        if inline(value):
            return ", ".join(shown(v) for v in value) if value else "[]"
        return f"[{len(value)} entries]"
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "NaN" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        if value.is_integer() and abs(value) < 1e15:
            return str(int(value))
        return f"{value:.0f}" if abs(value) >= 1e4 else f"{value:.4g}"
    return str(value)


def scalars_line(numbers: dict) -> str:
    return ", ".join(f"{k} {shown(v)}" for k, v in numbers.items() if inline(v) and not isinstance(v, str))


def cell(text: str, width: int) -> str:
    return clip(" ".join(text.split()), width).replace("|", "\\|")


def clip(text: str, width: int) -> str:
    return text if len(text) <= width else text[: width - 1].rstrip() + "…"


def plural(count: int, what: str) -> str:
    return f"{count} {what}" + ("" if count == 1 else "s")


def more(count: int, shown_count: int) -> str:
    return f" … ({count} in all)" if count > shown_count else ""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=RESULTS, help="the records")
    parser.add_argument("--out", type=Path, default=README)
    parser.add_argument("--check", action="store_true", help="write nothing; fail where --out differs")
    args = parser.parse_args(argv)
    try:
        text = render(args.results)
    except RecordError as err:
        print(err, file=sys.stderr)
        return 1
    if args.check:
        if not args.out.is_file() or args.out.read_text() != text:
            print(f"{args.out} is not what the records give: run python benchmarks/index.py", file=sys.stderr)
            return 1
        return 0
    args.out.write_text(text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
