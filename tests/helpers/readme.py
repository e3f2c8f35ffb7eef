"""README.md quotes results only from the generated documents.

    python tests/helpers/readme.py     # (make readme) copy paper/reproduction.md's headline section into README.md

README.md's results block is a verbatim copy of one section of the generated paper/reproduction.md,
between two markers; any other number with a unit that README.md states outside code must appear in a
generated document (paper/, benchmarks/README.md), so that a result typed by hand, or left over
from an older run, fails tests/test_readme.py.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
REPRODUCTION = REPO / "paper/reproduction.md"
# the documents the pipeline and the benchmark index generate
GENERATED = [REPRODUCTION, REPO / "paper/methods.md", REPO / "benchmarks/README.md"]
SECTION = "## Results beside the paper's"
BEGIN = '<!-- results: generated from paper/reproduction.md, "Results beside the paper\'s" -->'
END = "<!-- end of results -->"
# a measured quantity: a number with a unit or a percent sign, or any number with decimals
QUANTITY = re.compile(r"(?<![\w.])[-+−]?\d+(?:[.,]\d+)*(?:\s?(?:mm|°|deg|%|ms|s|min|h|GB|MB|GiB|MiB)(?!\w)|\.\d+)")


def results_section(reproduction: str) -> str:
    """The headline section of the generated document, heading excluded, up to the next section."""
    start = reproduction.index(SECTION) + len(SECTION)
    end = reproduction.find("\n## ", start)
    return reproduction[start : end if end >= 0 else None].strip("\n")


def with_results(readme: str, reproduction: str) -> str:
    """README with its results block replaced by the document's section."""
    head, rest = readme.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{BEGIN}\n{results_section(reproduction)}\n{END}{tail}"


def prose(readme: str) -> str:
    """README without its generated block, its code blocks and inline code: what was typed by hand."""
    head, rest = readme.split(BEGIN, 1)
    text = head + rest.split(END, 1)[1]
    text = re.sub(r"```.*?```", " ", text, flags=re.S)
    text = re.sub(r"<!--.*?-->", " ", text, flags=re.S)
    return re.sub(r"`[^`]*`", " ", text)


def unsourced_quantities(readme: str, generated: list[str]) -> list[str]:
    """The quantities README states by hand that no generated document holds."""
    sources = " ".join(generated)
    return [q for q in QUANTITY.findall(prose(readme)) if q.lstrip("+-−") not in sources]


def main() -> None:
    README.write_text(with_results(README.read_text(), REPRODUCTION.read_text()))
    print(f"{README}: results block copied from {REPRODUCTION}", file=sys.stderr)


if __name__ == "__main__":
    main()
