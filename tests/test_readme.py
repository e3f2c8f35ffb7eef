"""README.md is usage: it quotes results only as a verbatim copy of the generated paper/reproduction.md,
and nothing it states by hand is a measured quantity that no generated document holds."""

from __future__ import annotations

from helpers.readme import BEGIN, END, GENERATED, README, REPRODUCTION, unsourced_quantities, with_results


def generated_documents() -> list[str]:
    return [path.read_text() for path in GENERATED if path.is_file()]


def test_the_results_block_is_the_generated_documents_section():
    readme = README.read_text()
    assert readme == with_results(readme, REPRODUCTION.read_text()), "run `make readme` after regenerating paper/"


def test_readme_states_no_quantity_that_no_generated_document_holds():
    assert unsourced_quantities(README.read_text(), generated_documents()) == []


def test_a_number_typed_into_the_readme_is_caught():
    readme = README.read_text()
    edited = readme.replace("## Configuration and ablations\n", "## Configuration and ablations\n\nOnline: 13.23 mm.\n")
    assert edited != readme
    assert unsourced_quantities(edited, generated_documents()) == ["13.23 mm"]


def test_a_hand_edit_inside_the_results_block_is_caught():
    readme = README.read_text()
    head, rest = readme.split(BEGIN, 1)
    block, tail = rest.split(END, 1)
    edited = head + BEGIN + block.replace("| 12.14 |", "| 12.41 |", 1) + END + tail
    assert edited != readme and edited != with_results(edited, REPRODUCTION.read_text())


def test_readme_is_short_and_says_no_rerun_is_due():
    readme = README.read_text()
    assert len(readme.splitlines()) <= 170
    for path in (README, REPRODUCTION):
        assert "due a rerun" not in path.read_text()
