"""The one shape of a benchmark record (benchmarks/results/*.json): what each field holds, the function
every benchmark script writes its record with, and the check that benchmarks/index.py, compare.py and
tests/benchmarks/test_index.py run on every record.

A record is a JSON object with these fields, in this order:

    benchmark  the script that wrote it (benchmarks/<benchmark>.py, or the folder benchmarks/<benchmark>/;
               summarise_run for a timed workflow run), or for a record put together by hand, the name of
               what it measures
    about      what it measures and on what: a sentence or two
    command    how to rerun it: a command line, or a list of them where several processes shared the work
    commit     the code commit the measurement ran on (`git rev-parse --short HEAD`, with `-dirty` where
               the checkout had uncommitted changes)
    machine    the machine: cpu, and as far as known cpu_id, avx2, avx512f, the code-path pins in effect
               (xmodal.core.numerics), cores, renderer
    versions   python's and the packages' versions
    numbers    everything measured, in the benchmark's own structure: compare.py compares it by path

command, commit, machine and versions may be null where a record does not know them (a record committed
before they were recorded); then `<field>_note` says why, e.g. commit_note "recorded in abc1234; the code
commit it ran on is not recorded". No other field is allowed, apart from these optional ones:

    machine_note  how the machine was filled in (e.g. after the run, from the machine it ran on)
    history       earlier records of the same benchmark, newest first, each with the fields above but
                  benchmark (and no history of its own): the record's history stays inside it
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

FIELDS = ("benchmark", "about", "command", "commit", "machine", "versions", "numbers")
NULLABLE = ("command", "commit", "machine", "versions")
OPTIONAL = ("machine_note", "history", *(f"{field}_note" for field in NULLABLE if field != "machine"))
COMMIT = re.compile(r"^[0-9a-f]{7,40}(-dirty)?$")
NAME = re.compile(r"^[a-z0-9_]+$")
# what a missing field should hold, for the error message
MEANING = {
    "benchmark": "the script that wrote it, benchmarks/<benchmark>.py",
    "about": "what it measures and on what, a sentence or two",
    "command": "how to rerun it; null with a command_note where it is not known",
    "commit": "the code commit the measurement ran on; null with a commit_note where it is not known",
    "machine": "the machine, an object with at least cpu; null with a machine_note where it is not known",
    "versions": "python's and the packages' versions; null with a versions_note where they are not known",
    "numbers": "everything measured, an object",
}


class RecordError(ValueError):
    """A result file that is not a benchmark record of the schema."""


def record_problems(record, *, earlier: bool = False) -> list[str]:
    """What keeps `record` from being a record of the schema (nothing: it is one). `earlier`: a
    record of a history, which has no benchmark and no history of its own."""
    if not isinstance(record, dict):
        return ["not a JSON object, so not a benchmark record"]
    found = []
    fields = FIELDS[1:] if earlier else FIELDS
    for field in fields:
        if field not in record:
            found.append(f"no '{field}' field ({MEANING[field]})")
    allowed = set(fields) | (set(OPTIONAL) - ({"history"} if earlier else set()))
    for field in record:
        if field not in allowed:
            found.append(f"'{field}' is not a field of the schema (benchmarks/record.py): put it under numbers")
    if not earlier and "benchmark" in record:
        if not (isinstance(record["benchmark"], str) and NAME.match(record["benchmark"])):
            found.append(f"benchmark {record['benchmark']!r} is not a script's name")
    if "about" in record and not (isinstance(record["about"], str) and record["about"].strip()):
        found.append("about is empty: say what it measures and on what")
    for field in NULLABLE:
        if record.get(field, ...) is None:
            note = record.get(f"{field}_note")
            if not (isinstance(note, str) and note.strip()):
                found.append(f"{field} is null without a {field}_note saying why")
    command = record.get("command")
    if command is not None and not (
        (isinstance(command, str) and command.strip())
        or (isinstance(command, list) and command and all(isinstance(c, str) and c.strip() for c in command))
    ):
        found.append("command is neither a command line nor a list of them")
    commit = record.get("commit")
    if commit is not None and not (isinstance(commit, str) and COMMIT.match(commit)):
        found.append(f"commit {commit!r} is not a short commit hash (with -dirty where the tree was)")
    machine = record.get("machine")
    if machine is not None and not (isinstance(machine, dict) and isinstance(machine.get("cpu"), str)):
        found.append("machine is not an object naming its cpu")
    if isinstance(machine, dict) and ("versions" in machine or "python" in machine):
        found.append("machine holds versions: they go under versions")
    versions = record.get("versions")
    if versions is not None and not (isinstance(versions, dict) and all(isinstance(v, str) for v in versions.values())):
        found.append("versions is not an object of version strings")
    if "numbers" in record and not (isinstance(record["numbers"], dict) and record["numbers"]):
        found.append("numbers is not an object holding what was measured")
    history = record.get("history")
    if history is not None:
        if not (isinstance(history, list) and history):
            found.append("history is not a list of earlier records")
        else:
            for index, entry in enumerate(history):
                found += [f"history[{index}]: {problem}" for problem in record_problems(entry, earlier=True)]
    return found


def check_record(record, source: str | Path) -> dict:
    """`record` itself where it is a record of the schema; else RecordError naming `source` and every
    field that is wrong."""
    found = record_problems(record)
    if found:
        raise RecordError(f"{source}: " + "; ".join(found))
    return record


def read_record(path: Path) -> dict:
    """The record in the file at `path`, checked."""
    path = Path(path)
    try:
        record = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise RecordError(f"{path}: not JSON ({err})") from None
    return check_record(record, path)


def split_machine(machine: dict) -> tuple[dict, dict]:
    """(the machine, the versions) of a machine as xmodal.sim.digests.machine() gives it (python and the
    packages' versions inside) or an older record held it (versions beside the cpu)."""
    rest, versions = {}, {}
    for key, value in machine.items():
        if key == "versions":
            versions.update(value)
        elif key in ("cpu", "cpu_id", "avx2", "avx512f", "pins", "cores", "renderer"):
            rest[key] = value
        else:  # python, torch, numpy, snakemake, ...
            versions[key] = value
    return rest, {**({"python": versions.pop("python")} if "python" in versions else {}), **versions}


def this_machine() -> tuple[dict, dict]:
    """(the machine, the versions) of this process (xmodal.sim.digests.machine())."""
    from xmodal.sim.digests import machine

    return split_machine(machine())


def this_commit() -> tuple[str | None, str | None]:
    """(this checkout's short commit, with -dirty where tracked files have uncommitted changes; a note
    where it has none)."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True)
        status = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO, capture_output=True, text=True
        )
    except OSError as err:
        return None, f"not known: git did not run ({err})"
    if head.returncode or status.returncode:
        return None, f"not known: {REPO} is not a git checkout"
    return head.stdout.strip() + ("-dirty" if status.stdout.strip() else ""), None


def this_command(script: str, argv: list[str] | None = None) -> str:
    """`python benchmarks/<script>.py` with the arguments given (default: this process's)."""
    args = sys.argv[1:] if argv is None else argv
    return " ".join([f"python benchmarks/{script}.py", *(_quoted(a) for a in args)])


def _quoted(arg: str) -> str:
    return arg if arg and re.fullmatch(r"[\w@%+=:,./-]+", arg) else "'" + arg.replace("'", "'\"'\"'") + "'"


def build_record(
    benchmark: str,
    numbers: dict,
    *,
    about: str,
    command: str | list[str],
    machine: dict | None = None,
    versions: dict | None = None,
    commit: str | None = None,
    **optional,
) -> dict:
    """The record of a measurement, checked. machine: default this process's (a machine with versions
    inside, as xmodal.sim.digests.machine() gives it, is split); versions: added to the machine's;
    commit: default this checkout's (this_commit)."""
    if machine is None:
        machine, found = this_machine()
    else:
        machine, found = split_machine(machine)
    record = {"benchmark": benchmark, "about": about, "command": command}
    if commit is None:
        commit, note = this_commit()
        if note:
            optional["commit_note"] = note
    record["commit"] = commit
    record.update(machine=machine, versions={**found, **(versions or {})}, numbers=numbers)
    return check_record(ordered({**record, **optional}), f"the record of {benchmark}")


def ordered(record: dict) -> dict:
    """The record's fields in the schema's order, each note after its field."""
    order = []
    for field in FIELDS:
        order += [field, f"{field}_note"]
    order.append("history")
    rank = {field: index for index, field in enumerate(order)}
    return {key: record[key] for key in sorted(record, key=lambda k: rank.get(k, len(rank)))}


def dumps(record: dict) -> str:
    """The record as the files hold it: JSON, one space per level, a final newline; numpy scalars as
    numbers, NaN as NaN (pandas' empty cells)."""
    return json.dumps(record, indent=1, default=_plain) + "\n"


def _plain(value):
    if hasattr(value, "item"):  # numpy scalars
        return value.item()
    return str(value)


def write_record(path: str | Path, benchmark: str, numbers: dict, **fields) -> dict:
    """build_record() the record and write it to `path` (its folder made); returns it."""
    record = build_record(benchmark, numbers, **fields)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dumps(record))
    return record
