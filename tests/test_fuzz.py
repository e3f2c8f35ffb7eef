"""Property-based bad input: random damage to a recording, its metadata or an import mapping.

Every case either succeeds with valid output or fails with an InputError (a message naming the
file), never another exception, never partial output, never a changed input. CI runs a fixed set
of 25 cases per test; `XMODAL_FUZZ_EXAMPLES=300 pytest tests/test_fuzz.py` explores new random ones.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helpers.workflow import REPO, tree_digest
from xmodal.core.errors import InputError
from xmodal.importers.csv import load_csv_mapping
from xmodal.importers.rosmapping import load_rosbag_mapping
from xmodal.ingest.signals import ingest_shard
from xmodal.label.labelling import label_frames
from xmodal.raw.format import sequence_shard
from xmodal.raw.metadata import read_metadata

OBJ = "prism_wood"
LABELLING = {"hsv_lower": [100, 120, 40], "hsv_upper": [130, 255, 255], "min_area_px": 12}
FUZZ = settings(
    max_examples=int(os.environ.get("XMODAL_FUZZ_EXAMPLES", 25)),
    deadline=None,
    database=None,
    derandomize=os.environ.get("XMODAL_FUZZ_EXAMPLES") is None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=False),
    st.text(max_size=8),
)
values = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=False),
    st.text(max_size=8),
    st.lists(st.integers(-5, 5), max_size=4),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
)


def paths(tree, prefix=()):
    """Every key path of a nested mapping/list."""
    if isinstance(tree, dict):
        items = tree.items()
    elif isinstance(tree, list):
        items = enumerate(tree)
    else:
        return
    for key, value in items:
        yield (*prefix, key)
        yield from paths(value, (*prefix, key))


def set_path(tree, path, value):
    for key in path[:-1]:
        tree = tree[key]
    tree[path[-1]] = value


def outcome(action, outputs: list[Path], inputs: Path, culprits: list[str]) -> None:
    """Run a case: success, or an InputError whose message names one of the culprits (the damaged
    file, the recording holding it, or the damaged key); never partial output or a changed input."""
    before = tree_digest(inputs)
    try:
        action()
    except InputError as err:
        assert any(str(c) in str(err) for c in culprits), f"the error names none of {culprits}: {err}"
        assert not any(p.exists() for p in outputs), "partial output after a failure"
    assert tree_digest(inputs) == before, "an input was changed"


def key_names(where: tuple) -> list[str]:
    """How an error may name a damaged key: any string component of its path, or its dotted form."""
    dotted = ".".join(str(k) for k in where)
    return [dotted, *(k for k in where if isinstance(k, str) and k)]


def run_data_stages(root: Path, work: Path, culprits: list[str]) -> None:
    """Ingestion and labelling, each judged on its own output."""
    shard = sequence_shard(root, "train", OBJ)
    signals, labels = work / "signals.parquet", work / "labels.parquet"

    def ingest():
        ingest_shard(shard, read_metadata(root / "dataset.yaml"), signals, 50)
        assert len(pd.read_parquet(signals)) > 0

    def label():
        label_frames(shard, read_metadata(root / "dataset.yaml"), OBJ, LABELLING, labels)
        assert len(pd.read_parquet(labels)) > 0

    outcome(ingest, [signals], root, culprits)
    outcome(label, [labels], root, culprits)


@FUZZ
@given(data=st.data())
def test_damaged_metadata(tiny_raw, data):
    with tempfile.TemporaryDirectory() as scratch:
        root = Path(scratch) / "raw"
        shutil.copytree(tiny_raw, root)
        meta = yaml.safe_load((root / "dataset.yaml").read_text())
        where = data.draw(st.sampled_from(list(paths(meta))))
        set_path(meta, where, data.draw(values))
        (root / "dataset.yaml").write_text(yaml.safe_dump(meta))
        run_data_stages(root, Path(scratch), ["dataset.yaml", *key_names(where)])


@FUZZ
@given(data=st.data())
def test_damaged_signals_and_frames(tiny_raw, data):
    with tempfile.TemporaryDirectory() as scratch:
        root = Path(scratch) / "raw"
        shutil.copytree(tiny_raw, root)
        rec = next(sequence_shard(root, "train", OBJ).iterdir())
        culprits = [rec.name]  # the recording (its folder is in every path below it)
        kind = data.draw(st.sampled_from(["signal value", "signal column", "frames cell", "truncate", "frame bytes"]))
        if kind in ("signal value", "signal column"):
            frame = pd.read_parquet(rec / "signals.parquet")
            column = data.draw(st.sampled_from(list(frame.columns)))
            if kind == "signal column":
                frame = frame.drop(columns=column)
            else:
                row = data.draw(st.integers(0, len(frame) - 1))
                frame[column] = frame[column].astype(float)
                frame.loc[row, column] = data.draw(
                    st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=False)
                )
            frame.to_parquet(rec / "signals.parquet", index=False)
        elif kind == "frames cell":
            index = pd.read_csv(rec / "frames.csv").astype(object)
            row = data.draw(st.integers(0, len(index) - 1))
            index.loc[row, data.draw(st.sampled_from(["file", "time_s"]))] = data.draw(scalars)
            index.to_csv(rec / "frames.csv", index=False)
        else:
            target = rec / data.draw(st.sampled_from(["signals.parquet", "frames.csv", "frames/0002.png"]))
            content = target.read_bytes()
            cut = data.draw(st.integers(0, len(content)))
            noise = data.draw(st.binary(max_size=64)) if kind == "frame bytes" else b""
            target.write_bytes(content[:cut] + noise)
        run_data_stages(root, Path(scratch), culprits)


@FUZZ
@given(data=st.data(), which=st.sampled_from(["rosbag", "csv"]))
def test_damaged_import_mappings(data, which):
    source = REPO / f"config/import/{which}-mapping.yaml"
    mapping = yaml.safe_load(source.read_text())
    where = data.draw(st.sampled_from(list(paths(mapping))))
    set_path(mapping, where, data.draw(values))
    with tempfile.TemporaryDirectory() as scratch:
        path = Path(scratch) / "mapping.yaml"
        path.write_text(yaml.safe_dump(mapping))
        load = load_rosbag_mapping if which == "rosbag" else load_csv_mapping
        outcome(lambda: load(path), [], Path(scratch), [str(path)])


def test_the_property_fails_on_a_message_that_names_neither_file_nor_key(tmp_path):
    def refuse():
        raise InputError("config", "something is wrong")

    try:
        outcome(refuse, [], tmp_path, ["dataset.yaml", "rate_hz"])
    except AssertionError as err:
        assert "names none of ['dataset.yaml', 'rate_hz']" in str(err)
    else:
        raise AssertionError("a message naming neither the file nor the key passed")
    outcome(lambda: (_ for _ in ()).throw(InputError("x/dataset.yaml", "rate_hz: bad")), [], tmp_path, ["rate_hz"])


def test_the_fuzzed_inputs_are_valid_when_left_alone(tiny_raw, tmp_path):
    """The baseline every case above damages: it runs through, so a failure there comes from the damage."""
    shutil.copytree(tiny_raw, tmp_path / "raw")
    run_data_stages(tmp_path / "raw", tmp_path, [])
    assert (tmp_path / "labels.parquet").exists()
    load_rosbag_mapping(REPO / "config/import/rosbag-mapping.yaml")
    load_csv_mapping(REPO / "config/import/csv-mapping.yaml")
    assert np.isfinite(pd.read_parquet(tmp_path / "signals.parquet").select_dtypes("number").to_numpy()).all()
