"""paper/ captions every figure the pipeline draws, once, in the document's order."""

from xmodal.evaluate.figures import FIGURES, ONLINE_FIGURES
from xmodal.paper import FIGURE_TEXT, LABEL_AUDIT


def test_every_figure_has_one_caption():
    assert list(FIGURE_TEXT) == [*FIGURES, *ONLINE_FIGURES, LABEL_AUDIT]
