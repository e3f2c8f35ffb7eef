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
