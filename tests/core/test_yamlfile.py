"""User YAML is read with limits: an alias bomb or a huge file is a clear error, not a hang."""

import pytest

from xmodal.core.errors import InputError
from xmodal.core.yamlfile import expanded_size, read_yaml
from xmodal.importers.mapping import load_yaml
from xmodal.raw.metadata import read_metadata
from xmodal.raw.objects import load_objects

LEVELS = "abcdefghi"


def alias_bomb() -> str:
    """Each level lists the previous one ten times: 10**9 strings once expanded, a few hundred bytes as text."""
    lines = ['a: &a ["x", "x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for previous, level in zip(LEVELS, LEVELS[1:]):
        lines.append(f"{level}: &{level} [{', '.join([f'*{previous}'] * 10)}]")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("reader", [load_objects, read_metadata, load_yaml, lambda p: read_yaml(p, "file")])
def test_an_alias_bomb_is_refused_by_every_reader(tmp_path, reader):
    path = tmp_path / "bomb.yaml"
    path.write_text(alias_bomb())
    with pytest.raises(InputError, match="aliases") as err:
        reader(path)
    assert str(path) in str(err.value)


def test_an_oversized_file_is_refused(tmp_path, monkeypatch):
    monkeypatch.setattr("xmodal.core.yamlfile.MAX_BYTES", 100)
    path = tmp_path / "big.yaml"
    path.write_text("a: " + "x" * 200 + "\n")
    with pytest.raises(InputError, match="larger than"):
        read_yaml(path, "objects file")


def test_expanded_size_counts_shared_values_without_expanding_them():
    leaf = ["x"] * 10
    shared = {"a": [leaf] * 10, "b": [leaf] * 10}
    assert expanded_size(shared, 10**6) == 1 + 2 * (1 + 10 * 11)
    nested = leaf
    for _ in range(9):
        nested = [nested] * 10
    assert expanded_size(nested, 1000) > 1000  # stops early: 10**9 values are never walked


def test_an_alias_that_contains_itself_is_refused(tmp_path):
    path = tmp_path / "loop.yaml"
    path.write_text("a: &x [1, *x]\n")
    with pytest.raises(InputError, match="refers to itself"):
        read_yaml(path, "objects file")
