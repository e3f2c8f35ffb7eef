"""The twin's content digests travel with the results: a recording perturbed in its last bit is
named, the warning fires on a changed twin and not on an identical one, and the paper states it."""

import json
import shutil

import numpy as np
import pandas as pd

from xmodal.core.numerics import PINS
from xmodal.paper.document import pins_line, provenance_section
from xmodal.raw.format import sequence_shard, snapshot_shard
from xmodal.sim.digests import check_twin, compare_digests, cpu_description, difference_message


def shards(root):
    return (
        [sequence_shard(root, "train", o) for o in ("prism_wood", "sphere_small")],
        [snapshot_shard(root, "train", o) for o in ("prism_wood", "sphere_small")],
    )


def test_a_twin_compared_with_itself_is_identical_and_says_nothing(tiny_raw, tmp_path):
    reference = check_twin(*shards(tiny_raw), tiny_raw, None, tmp_path / "reference.json")
    assert reference["comparison"] is None and reference["recordings"] == 2 and reference["snapshots"] == 4
    again = check_twin(*shards(tiny_raw), tiny_raw, tmp_path / "reference.json", tmp_path / "again.json")
    assert again["comparison"]["identical"] and again["dataset_digest"] == reference["dataset_digest"]
    assert difference_message(again) is None
    assert any("Identical, item for item" in line for line in provenance_section(tmp_path / "again.json"))


def test_a_value_changed_in_its_last_bit_is_named(tiny_raw, tmp_path):
    check_twin(*shards(tiny_raw), tiny_raw, None, tmp_path / "reference.json")
    copy = tmp_path / "tiny"
    shutil.copytree(tiny_raw, copy)
    recording = sorted(p for p in sequence_shard(copy, "train", "sphere_small").iterdir() if p.is_dir())[0]
    signals = pd.read_parquet(recording / "signals.parquet")
    column = signals.columns[5]
    signals.loc[10, column] = np.nextafter(signals.loc[10, column], np.inf)  # one bit
    signals.to_parquet(recording / "signals.parquet", index=False)
    record = check_twin(*shards(copy), copy, tmp_path / "reference.json", tmp_path / "changed.json")
    comparison = record["comparison"]
    assert comparison["differing"] == {"signals": 1} and comparison["recordings_differing"] == 1
    assert comparison["first_differing"]["signals"] == str(recording.relative_to(copy))
    message = difference_message(record)
    assert "differs from the one behind" in message and "in 1 recordings (signals)" in message
    assert "between-dataset spread" in message
    assert any("Differs from the twin" in line for line in provenance_section(tmp_path / "changed.json"))


def test_missing_and_extra_items_count_as_differences():
    mine = {"a": {"signals": "1"}, "b": {"signals": "2"}}
    assert not compare_digests(mine, {"a": {"signals": "1"}})["identical"]
    assert compare_digests(mine, {"a": {"signals": "1"}, "b": {"signals": "2"}})["identical"]
    assert compare_digests(mine, {"a": {"signals": "1", "frames": "x"}})["differing"] == {"frames": 1}
    assert json.dumps(compare_digests(mine, mine))  # serialisable as written


def test_the_record_names_the_cpu_and_the_pins_in_effect_and_the_paper_states_them(tiny_raw, tmp_path, monkeypatch):
    for name, value in PINS.items():
        monkeypatch.setenv(name, value)
    record = check_twin(*shards(tiny_raw), tiny_raw, None, tmp_path / "pinned.json")
    assert record["machine"]["pins"] == PINS
    lines = provenance_section(tmp_path / "pinned.json")
    assert any(f"`NPY_DISABLE_CPU_FEATURES={PINS['NPY_DISABLE_CPU_FEATURES']}`" in line for line in lines)
    assert any("compute on an AVX-512 CPU as on an AVX2 one" in line for line in lines)


def test_pins_set_otherwise_or_missing_are_named_and_not_claimed():
    overridden = pins_line({**PINS, "ATEN_CPU_CAPABILITY": "default"})
    assert "`ATEN_CPU_CAPABILITY`" in overridden and "AVX2 one" not in overridden
    partial = pins_line({"NPY_DISABLE_CPU_FEATURES": PINS["NPY_DISABLE_CPU_FEATURES"]})
    assert "`DNNL_MAX_CPU_ISA`" in partial and "`NPY_DISABLE_CPU_FEATURES`," not in partial
    assert "not pinned" in pins_line({}) and "does not say" in pins_line(None)


X86_CPUINFO = (
    "processor\t: 0\nvendor_id\t: AuthenticAMD\ncpu family\t: 26\nmodel\t\t: 2\nmodel name\t: AMD EPYC\n"
    "stepping\t: 1\n\nprocessor\t: 1\n"
)
ARM_CPUINFO = "processor\t: 0\nBogoMIPS\t: 50.00\nCPU implementer\t: 0x41\nCPU part\t: 0xd0c\nCPU variant\t: 0x3\n\n"


def test_the_cpu_is_told_apart_by_family_and_model_or_by_its_arm_part(tmp_path):
    (tmp_path / "x86").write_text(X86_CPUINFO)
    assert cpu_description(tmp_path / "x86") == ("AMD EPYC", "family 26 model 2 stepping 1")
    (tmp_path / "arm").write_text(ARM_CPUINFO)
    assert cpu_description(tmp_path / "arm")[1] == "implementer 0x41 part 0xd0c variant 0x3"
    assert cpu_description(tmp_path / "absent")[1] is None
