"""Every figure is written the same way: PNG for the report and paper/, SVG for editing."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def save_figure(fig, stem: Path | str, dpi: int = 200) -> None:
    """Write `<stem>.png` and `<stem>.svg`, then close the figure."""
    fig.savefig(f"{stem}.png", dpi=dpi)
    fig.savefig(f"{stem}.svg")
    plt.close(fig)
