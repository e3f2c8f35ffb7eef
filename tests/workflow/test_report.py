"""The Snakemake HTML report of the quick run opens in headless Chromium and shows its figures."""

import base64
import re
import shutil
import subprocess

import cv2
import numpy as np
import pytest

from helpers.workflow import snakemake

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
]


@pytest.fixture(scope="module")
def report(quick_run):
    workdir, run = quick_run
    assert run.returncode == 0, run.stderr[-3000:]
    out = workdir / "results/report.html"
    result = snakemake(workdir, "all", "ablations", "--report", str(out), "--configfile", "config/quick.yaml")
    assert result.returncode == 0, result.stderr[-3000:]
    return out


@pytest.mark.slow
def test_report_embeds_every_figure(report):
    html = report.read_text()
    for name in ("latent_pca", "training_curves", "error_boxplots", "shape_confusion", "untrained", "label_audit"):
        assert f"{name}.png" in html, name
    images = re.findall(r"data:image/png[^,\"]*;base64,([A-Za-z0-9+/=]+)", html)
    assert len(images) >= 6
    decoded = [cv2.imdecode(np.frombuffer(base64.b64decode(b), np.uint8), cv2.IMREAD_COLOR) for b in images]
    assert all(img is not None and img.std() > 5 for img in decoded)  # real, non-blank plots


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (.ci/run installs it)")
def test_report_renders_in_headless_chromium(report, tmp_path):
    shot = tmp_path / "report.png"
    profile = tmp_path / "profile"
    subprocess.run(
        [
            CHROMIUM,
            *FLAGS,
            f"--user-data-dir={profile}",
            "--window-size=1280,1600",
            "--virtual-time-budget=10000",
            f"--screenshot={shot}",
            report.as_uri(),
        ],
        check=True,
        capture_output=True,
        timeout=120,
    )
    image = cv2.imread(str(shot))
    assert image is not None and image.shape[0] >= 1000
    assert image.std() > 10  # the page drew something: not a blank white or black screen
    dom = subprocess.run(
        [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", "--virtual-time-budget=10000", "--dump-dom", report.as_uri()],
        check=True,
        capture_output=True,
        text=True,
        timeout=120,
    ).stdout
    assert "twin-quick" in dom or "reproduction" in dom
