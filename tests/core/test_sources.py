"""Code inputs come from the import graph, and the package's layers hold (import-linter)."""

import subprocess
import sys
from pathlib import Path

import pytest

from helpers.workflow import REPO
from xmodal.core.sources import module_closure, package_sources

SCRIPTS = sorted((REPO / "workflow/scripts").glob("*.py"))


def sources(rule: str) -> set[str]:
    return {
        Path(p).relative_to("src/xmodal").as_posix()
        for p in package_sources(REPO / f"workflow/scripts/{rule}.py", "src")
    }


def test_a_rule_gets_what_it_imports_and_nothing_more():
    vision = sources("train_vision")
    assert {
        "learn/vision.py",
        "learn/models/vision.py",
        "learn/loop.py",
        "core/digests.py",
        "learn/__init__.py",
    } <= vision
    assert not {"learn/haptic.py", "learn/models/haptic.py", "sim/twin.py", "importers/csv.py"} & vision
    # phase 2 imports the transfer strategies, which import phase 1's model
    assert {"learn/haptic.py", "learn/transfer.py", "learn/vision.py"} <= sources("train_haptic")


def test_templates_beside_a_module_are_code_inputs():
    sim = sources("simulate_sequences")
    assert "sim/scene.py" in sim
    data_files = [
        p.name for p in (REPO / "src/xmodal/sim").iterdir() if p.suffix not in (".py", ".pyc") and p.is_file()
    ]
    assert {f"sim/{name}" for name in data_files} <= sim


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_every_script_has_existing_sources(script):
    files = package_sources(script, REPO / "src")
    assert files and all(Path(f).is_file() for f in files)


def test_an_unknown_module_is_an_error():
    with pytest.raises(ModuleNotFoundError, match="xmodal.no_such_stage"):
        module_closure({"xmodal.no_such_stage"})


def test_import_contracts_hold():
    lint = Path(sys.executable).parent / "lint-imports"
    result = subprocess.run([str(lint)], cwd=REPO, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 broken" in result.stdout


def test_a_recording_link_that_leads_nowhere_is_named_before_the_dag_is_built(tmp_path):
    """Issue 'real logs, second pass': a link loop in a recording surfaced as a missing input file (or
    a traceback) while Snakemake built the DAG; the listing of a shard's files names it instead."""
    from xmodal.core.errors import InputError
    from xmodal.core.sources import visible_files

    recording = tmp_path / "sequences/train/cube/train-cube-000"
    recording.mkdir(parents=True)
    (recording / "signals.parquet").write_bytes(b"x")
    (recording / "up").symlink_to("..")  # a folder reached twice through a link: walked once, no error
    assert visible_files(tmp_path / "sequences") == [str(recording / "signals.parquet")]
    for name, target in (("self", "self"), ("a", "b"), ("gone", "no/such/file")):
        (recording / name).symlink_to(target)
    (recording / "b").symlink_to("a")
    with pytest.raises(InputError, match=r"train-cube-000/(a|b|gone|self): is a link that leads nowhere"):
        visible_files(tmp_path / "sequences")
