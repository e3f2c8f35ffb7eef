"""A full disk is one line, not a traceback (issue 'Real logs, third pass', item 3): the importers' command
line and the workflow's jobs (core.logs.run_step) name the folder, the file and the space left."""

import errno
import os

import numpy as np
import pandas as pd
import pyarrow.parquet
import pytest
import yaml

from helpers.workflow import REPO
from xmodal.cli import main
from xmodal.core.errors import writing
from xmodal.core.logs import run_step
from xmodal.core.staging import staged_files

CSV_MAPPING = REPO / "config/import/csv-mapping.yaml"
SIGNALS = "sequences/train/prism_wood/train-prism_wood-000/signals.parquet"


def camera_free_lab(root):
    """A two-channel CSV log of prism_wood with a fixed pose: the smallest import there is."""
    mapping = yaml.safe_load(CSV_MAPPING.read_text())
    for key in ("camera", "frame_rate_hz", "quaternion"):
        mapping.pop(key)
    mapping["columns"] = {"ft_fx": "fx", "ft_fy": "fy"}
    (root / "mapping.yaml").write_text(yaml.safe_dump(mapping))
    t = np.arange(301) / 100
    (root / "logs").mkdir()
    pd.DataFrame({"t": 1.7e9 + t, "fx": 1 + t, "fy": 2 - t}).to_csv(root / "logs/run.csv", index=False)
    entry = {
        "split": "train",
        "object": "prism_wood",
        "path": "logs/run.csv",
        "pose": {"x_mm": 1, "y_mm": 2, "theta_deg": 3},
    }
    recordings = {"name": "lab", "objects_file": str(REPO / "config/objects.yaml"), "sequences": [entry]}
    (root / "recordings.yaml").write_text(yaml.safe_dump(recordings))
    return ["--mapping", str(root / "mapping.yaml"), "--recordings", str(root / "recordings.yaml")]


def failing_write(code):
    """pyarrow's write_table as it fails: an OSError with the errno and no file name."""

    def write_table(*args, **kwargs):
        raise OSError(code, f"Error writing bytes to file. Detail: [errno {code}] {os.strerror(code)}")

    return write_table


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EDQUOT], ids=["ENOSPC", "EDQUOT"])
def test_an_import_onto_a_full_disk_ends_in_one_line(tmp_path, capsys, monkeypatch, code):
    arguments = camera_free_lab(tmp_path)
    out = tmp_path / "raw" / "lab"
    monkeypatch.setattr(pyarrow.parquet, "write_table", failing_write(code))
    assert main(["import-csv", *arguments, "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert f"writing {out / SIGNALS} into {out} failed" in err and " free there" in err
    assert err.startswith(f"xmodal: {os.strerror(code)}: ")
    assert not (tmp_path / "raw").exists() or not any((tmp_path / "raw").iterdir())  # nothing partial


def test_other_write_errors_are_left_as_they_were(tmp_path, monkeypatch):
    arguments = camera_free_lab(tmp_path)
    monkeypatch.setattr(pyarrow.parquet, "write_table", failing_write(errno.EIO))
    with pytest.raises(OSError) as raised:
        main(["import-csv", *arguments, "--out", str(tmp_path / "raw")])
    assert raised.value.errno == errno.EIO and type(raised.value) is OSError


def test_a_job_that_fills_the_disk_ends_in_one_line(tmp_path, capsys):
    log = tmp_path / "job.log"
    folder = tmp_path / "results/twin/reproduction/evaluation"

    def evaluate():  # a staged job whose writer (pyarrow, a buffered flush) names no file
        with staged_files(folder) as (scratch,):
            (scratch / "overall.csv").write_text("model\n")
            raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(SystemExit) as stopped:
        run_step(str(log), evaluate)
    assert stopped.value.code == 1
    err = capsys.readouterr().err
    assert f"writing a file (its writer did not say which) into {folder} failed" in err and " free there" in err
    assert "Traceback" not in err + log.read_text() and len(log.read_text().splitlines()) == 1
    assert not folder.exists() and sorted(p.name for p in folder.parent.iterdir()) == []

    def write_table():  # a writer that names its file: the final one is named, not the scratch one
        with staged_files(folder) as (scratch,), writing(scratch / "errors.parquet"):
            raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(SystemExit):
        run_step(str(log), write_table)
    assert f"writing {folder / 'errors.parquet'} into {folder} failed" in capsys.readouterr().err


def test_a_job_with_another_write_error_keeps_its_traceback(tmp_path):
    def evaluate():
        raise OSError(errno.EIO, "Input/output error")

    with pytest.raises(OSError, match="Input/output error"):
        run_step(str(tmp_path / "job.log"), evaluate)
    assert "Traceback" in (tmp_path / "job.log").read_text()
