"""paper/ captions every figure the pipeline draws, once, in the document's order."""

from xmodal.evaluate.figures import FIGURES, ONLINE_FIGURES
from xmodal.paper import FIGURE_TEXT, LABEL_AUDIT, ablation_sections, efficiency_section


def test_every_figure_has_one_caption():
    assert list(FIGURE_TEXT) == [*FIGURES, *ONLINE_FIGURES, LABEL_AUDIT]


def test_the_ablation_and_data_efficiency_sections_bring_their_tables_and_figures(tmp_path):
    figs = tmp_path / "figures"
    figs.mkdir()
    for name, text in (("modality.md", "| modality table |"), ("by_size.md", "| size table |"), ("claims.md", "| c |")):
        (tmp_path / name).write_text(text)
    for name in ("modality.png", "data_efficiency.png"):
        (tmp_path / name).write_bytes(b"png")
    ablation = ablation_sections({"modality": (tmp_path / "modality.md", tmp_path / "modality.png")}, figs)
    assert "### modality" in ablation and "| modality table |" in ablation
    efficiency = {
        "claims": tmp_path / "claims.md",
        "table": tmp_path / "by_size.csv",
        "figure": tmp_path / "data_efficiency.png",
    }
    section = efficiency_section(efficiency, figs)
    assert "| size table |" in section and "| c |" in section
    assert (figs / "ablation_modality.png").is_file() and (figs / "data_efficiency.png").is_file()
    assert efficiency_section(None, figs)[0].startswith("Not included") and ablation_sections({}, figs)[0].startswith(
        "Not"
    )
