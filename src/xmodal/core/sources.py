"""The package files a workflow script runs, derived from the import graph (so none is forgotten).

A rule lists these files as inputs: editing a module reruns exactly the jobs whose script imports
it, directly or through other modules, and no rule depends on code it never runs.
"""

from __future__ import annotations

import ast
import functools
import os
from pathlib import Path

import grimp

from xmodal.core.errors import InputError

PACKAGE = "xmodal"
NOT_CODE = {"py.typed"}


@functools.cache
def _graph() -> grimp.ImportGraph:
    return grimp.build_graph(PACKAGE, cache_dir=None)


def imported_modules(script: Path | str) -> set[str]:
    """The package modules a script imports itself (`import xmodal.a` or `from xmodal.a import b`)."""
    tree = ast.parse(Path(script).read_text(), filename=str(script))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == PACKAGE}
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == PACKAGE:
            modules = _graph().modules
            found |= {f"{node.module}.{a.name}" for a in node.names if f"{node.module}.{a.name}" in modules}
            found.add(node.module)
    return found


def module_closure(modules: set[str]) -> set[str]:
    """The modules, everything they import inside the package, and the packages that hold them."""
    graph = _graph()
    unknown = sorted(modules - graph.modules)
    if unknown:
        raise ModuleNotFoundError(f"no such module(s) in {PACKAGE}: {unknown}")
    closure, todo = set(), set(modules)
    while todo:  # importing a module also runs its packages' __init__, and what those import
        module = todo.pop()
        closure.add(module)
        parents = {".".join(module.split(".")[:i]) for i in range(1, module.count(".") + 1)}
        todo |= (graph.find_upstream_modules(module) | parents) - closure
    return closure


def module_files(modules: set[str], src: Path | str) -> list[str]:
    """Source file of each module, plus the data files (templates) beside it, as paths under `src`."""
    src = Path(src)
    files = set()
    for module in modules:
        base = src.joinpath(*module.split("."))
        path = base / "__init__.py" if base.is_dir() else base.with_suffix(".py")
        files.add(path)
        if not base.is_dir():
            files |= {
                p
                for p in path.parent.iterdir()
                if p.is_file() and p.suffix not in (".py", ".pyc") and p.name not in NOT_CODE
            }
    return sorted(str(p) for p in files)


def package_sources(script: Path | str, src: Path | str = "src") -> list[str]:
    """Every package file that running `script` may execute or read, as paths under `src`."""
    return module_files(module_closure(imported_modules(script)), src)


def visible_files(folder: Path | str) -> list[str]:
    """Every file under `folder`, through links, without hidden ones (Snakemake's timestamp, .DS_Store) and
    without walking a folder twice through a link to it. A link that leads nowhere (one that points to
    itself, a loop of links, a missing target) is an InputError naming it: Snakemake would otherwise
    take it for a missing input file while it builds the DAG."""
    found, seen = [], set()
    for dirpath, dirnames, filenames in os.walk(folder, followlinks=True):
        real = os.path.realpath(dirpath)
        if real in seen:
            dirnames[:] = []
            continue
        seen.add(real)
        dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
        found += [os.path.join(dirpath, f) for f in filenames if not f.startswith(".")]
    for path in found:
        if not os.path.exists(path):  # os.walk lists an unresolvable link among the files
            target = os.readlink(path) if os.path.islink(path) else "?"
            raise InputError(path, f"is a link that leads nowhere (to {target!r}: a loop of links or a missing file)")
    return sorted(found)
