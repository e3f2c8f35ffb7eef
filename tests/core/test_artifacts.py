"""Saved tensors are read without running code: a crafted payload is refused, nothing executed."""

import os

import pytest
import torch

from xmodal.core.artifacts import load_tensors
from xmodal.core.errors import InputError
from xmodal.learn.haptic import load_haptic
from xmodal.learn.vision import load_vision


class Payload:
    """Unpickling this runs os.system: what a hostile model.pt would carry."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return os.system, (f"touch {self.marker}",)


@pytest.mark.parametrize("load", [load_haptic, load_vision, lambda p: load_tensors(p, "transfer artifact")])
def test_a_payload_that_runs_code_is_refused_and_never_runs(tmp_path, load):
    marker = tmp_path / "ran"
    path = tmp_path / "model.pt"
    torch.save({"model": {}, "params": {}, "n_channels": 30, "info": Payload(marker)}, path)
    with pytest.raises(InputError, match="holds only tensors and plain values"):
        load(path)
    assert not marker.exists()


def test_missing_and_garbage_files_name_the_file(tmp_path):
    with pytest.raises(InputError, match="transfer artifact is missing"):
        load_tensors(tmp_path / "none.pt", "transfer artifact")
    (tmp_path / "garbage.pt").write_bytes(b"PK\x03\x04 not really a zip")
    with pytest.raises(InputError, match="garbage.pt"):
        load_tensors(tmp_path / "garbage.pt", "transfer artifact")
    (tmp_path / "empty.pt").write_bytes(b"")
    with pytest.raises(InputError, match="empty.pt"):
        load_tensors(tmp_path / "empty.pt", "transfer artifact")
    torch.save([1, 2, 3], tmp_path / "list.pt")
    with pytest.raises(InputError, match="not a mapping"):
        load_tensors(tmp_path / "list.pt", "transfer artifact")
