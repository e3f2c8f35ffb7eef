"""Outputs appear only when the step that writes them succeeds (core.staging)."""

import pytest

from xmodal.core.staging import staged_paths


def test_staged_paths_land_together_or_not_at_all(tmp_path):
    table, figure = tmp_path / "tables/claims.csv", tmp_path / "figures/plot.png"
    with pytest.raises(RuntimeError), staged_paths(table, figure) as (staged_table, staged_figure):
        staged_table.write_text("a,b\n")
        staged_figure.with_suffix(".svg").write_text("<svg/>")  # an extra beside a declared file
        raise RuntimeError("the figure failed")
    assert not list(tmp_path.rglob("*.*"))  # neither the table nor the extra, and no scratch folder left
    with staged_paths(table, figure) as (staged_table, staged_figure):
        assert staged_table.name == "claims.csv" and staged_table.parent != table.parent
        staged_table.write_text("a,b\n")
        staged_figure.write_bytes(b"png")
        staged_figure.with_suffix(".svg").write_text("<svg/>")
    assert table.read_text() == "a,b\n" and figure.exists() and figure.with_suffix(".svg").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures", "tables"]
