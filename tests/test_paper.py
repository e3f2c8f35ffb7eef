"""paper/ captions every figure the pipeline draws, once, in the document's order."""

from pathlib import Path

from xmodal.evaluate.figures import FIGURES, ONLINE_FIGURES
from xmodal.paper.document import (
    FIGURE_TEXT,
    LABEL_AUDIT,
    ablation_sections,
    efficiency_section,
    remove_unshown_figures,
)

PAPER = Path(__file__).resolve().parents[1] / "paper"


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


def test_the_reproduction_table_has_the_papers_column_only_where_the_evaluation_wrote_it():
    import pandas as pd

    from xmodal.paper.tables import reproduction_markdown

    row = {"model": "baseline (none)", "metric": "position_error_mm", "value": 12.0, "ci_low": 11.0, "ci_high": 13.0}
    lab = pd.DataFrame([{**row, "dataset": "lab", "seeds": 10, "n_per_seed": 40}])
    text = reproduction_markdown(lab)
    assert "| lab (mean over seeds) |" in text and "paper" not in text and "| 10 × 40 |" in text
    twin = reproduction_markdown(lab.assign(dataset="twin", paper=42.08))
    assert "| paper | twin (mean over seeds) |" in twin and "| 42.08 | 12.00 |" in twin


def test_the_headline_table_carries_the_spread_between_twins_when_the_robustness_target_ran():
    import pandas as pd

    from xmodal.paper.document import between_twins_sentence
    from xmodal.paper.tables import reproduction_markdown

    rows = [
        {"model": m, "metric": "position_error_mm", "value": 12.0, "ci_low": 11.0, "ci_high": 13.0}
        for m in ("vision (phase 1)", "baseline (none)")
    ]
    twin = pd.DataFrame(rows).assign(dataset="twin", seeds=10, n_per_seed=135, paper=42.08)
    spread = pd.DataFrame(
        [
            {
                "model": "baseline (none)",
                "metric": "position_error_mm",
                "mean_twin": 12.1,
                "mean_twin_sim1": 11.5,
                "mean_twin_sim2": 12.4,
                "mean": 12.0,
                "sd_between_datasets": 0.384,
                "sd_between_seeds": 0.29,
            }
        ]
    )
    text = reproduction_markdown(twin, spread)
    assert "| 95 % CI | SD between twins | seeds × n |" in text
    # the compared model gets its spread; vision, not part of the robustness target, a dash
    assert "| baseline (none) | position error [mm] | 42.08 | 12.00 | 11.00 – 13.00 | 0.38 | 10 × 135 |" in text
    assert "| vision (phase 1) | position error [mm] | 42.08 | 12.00 | 11.00 – 13.00 | – | 10 × 135 |" in text
    assert "SD between twins" not in reproduction_markdown(twin)
    assert "between 3 independently simulated twins" in between_twins_sentence(spread)
    assert "snakemake --cores 2 robustness" in between_twins_sentence(None)


def test_the_orientation_sentence_is_read_off_the_histogram():
    import pandas as pd

    from xmodal.paper.document import orientation_sentence

    counts = [50, 0, 0, 0, 0, 0, 0, 0, 0, 30, 0, 0, 0, 0, 0, 0, 0, 20]
    labels = pd.DataFrame({"low_deg": range(0, 180, 10), "high_deg": range(10, 190, 10), "windows": counts})
    labels["share"] = labels["windows"] / labels["windows"].sum()
    text = orientation_sentence(labels)
    assert "100 training windows" in text and "0–10° (50 %), 90–100° (30 %), 170–180° (20 %)" in text
    assert "6 % in each" in text


def test_the_robustness_section_brings_the_claims_over_twins_when_included(tmp_path):
    from xmodal.paper.document import robustness_section

    claims = tmp_path / "claims.md"
    claims.write_text(
        "| claim | verdict over datasets |\n| --- | --- |\n| head lowers position error | **equivalent** |\n"
    )
    assert "**equivalent**" in "\n".join(robustness_section({"claims": claims, "models": tmp_path / "models.csv"}))
    assert robustness_section(None)[0].startswith("Not included: run `snakemake --cores 2 robustness`")


def test_a_figure_of_a_section_left_out_is_removed(tmp_path):
    for name in ("latent_pca.png", "data_efficiency.png"):
        (tmp_path / name).write_bytes(b"png")
    remove_unshown_figures(tmp_path, "text\n![PCA](figures/latent_pca.png)\n## Data efficiency\nNot included")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["latent_pca.png"]


def test_the_committed_paper_holds_only_the_figures_its_documents_show():
    shown = (PAPER / "reproduction.md").read_text() + (PAPER / "methods.md").read_text()
    unshown = [p.name for p in sorted((PAPER / "figures").iterdir()) if f"](figures/{p.name})" not in shown]
    assert not unshown, f"paper/figures holds figures no document shows: {unshown}"


def test_the_committed_methods_are_the_docs_methods():
    """write_paper copies docs/methods.md: paper/ never keeps a second, drifted copy."""
    docs = (PAPER.parent / "docs/methods.md").read_text()
    assert (PAPER / "methods.md").read_text() == docs, "regenerate paper/ (or copy docs/methods.md) after editing it"
