"""benchmarks/compare.py: a new benchmark result beside the committed one, number by number."""

import json
from pathlib import Path

from helpers.benchmarks import load_benchmark

compare = load_benchmark("compare")

MACHINE = {"cpu": "AMD EPYC", "cores": 2}
VERSIONS = {"python": "3.11.7", "torch": "2.13.0+cpu"}
COMMITTED = {
    "benchmark": "run",
    "about": "A timed run.",
    "command": "snakemake --cores 2",
    "commit": "abc1234",
    "machine": MACHINE,
    "versions": VERSIONS,
    "numbers": {
        "elapsed_s": 2000,
        "passed": True,
        "job_seconds_by_rule": {"train_vision": 1000, "simulate_sequences": 0},
        "objects": [{"object": "cube", "physics": 90.0}, {"object": "sphere", "physics": 40.0}],
    },
}


def write(path: Path, record: dict) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record))
    return path


def with_numbers(**numbers) -> dict:
    return {**COMMITTED, "numbers": {**COMMITTED["numbers"], **numbers}}


def test_numbers_are_found_by_path_and_list_entries_by_their_label():
    found = compare.numbers(COMMITTED["numbers"])
    assert found == {
        "elapsed_s": 2000,
        "job_seconds_by_rule.train_vision": 1000,
        "job_seconds_by_rule.simulate_sequences": 0,
        "objects[cube].physics": 90.0,
        "objects[sphere].physics": 40.0,
    }  # a boolean is not a number to compare


def test_ratios_follow_entries_by_label_not_position():
    new = with_numbers(elapsed_s=1000, objects=[{"object": "sphere", "physics": 80.0}])
    rows = {path: ratio for path, _, _, ratio in compare.compare(new, COMMITTED)}
    assert rows["elapsed_s"] == 0.5
    assert rows["objects[sphere].physics"] == 2.0
    assert "objects[cube].physics" not in rows  # only what both hold
    assert rows["job_seconds_by_rule.simulate_sequences"] is None  # no ratio to a committed 0


def test_only_the_numbers_are_compared():
    new = {**with_numbers(), "machine": {**MACHINE, "cores": 4}, "history": [{**COMMITTED}]}
    paths = {path for path, *_ in compare.compare(new, COMMITTED)}
    assert paths == set(compare.numbers(COMMITTED["numbers"]))  # neither the machine nor a history


def test_a_report_names_a_different_machine_and_a_missing_record(tmp_path, capsys):
    committed = tmp_path / "results"
    write(committed / "run.json", COMMITTED)
    same = write(tmp_path / "new" / "run.json", with_numbers(elapsed_s=3000))
    assert compare.main([str(same), "--against", str(committed)]) == 0
    out = capsys.readouterr().out
    assert "1.50×" in out and "machines differ" not in out

    other = write(tmp_path / "other" / "run.json", {**COMMITTED, "machine": {**MACHINE, "cpu": "Intel Xeon"}})
    compare.main([str(other), "--against", str(committed)])
    assert "the machines differ" in capsys.readouterr().out

    unknown = write(tmp_path / "new" / "fresh.json", COMMITTED)
    compare.main([str(unknown), "--against", str(committed)])
    assert "NO COMMITTED RESULT" in capsys.readouterr().out


def test_entries_a_label_does_not_tell_apart_are_matched_by_position():
    runs = {
        "results": [
            {"units": 8, "patch_steps": 5, "seed": 0, "s": 1.0},
            {"units": 8, "patch_steps": 5, "seed": 1, "s": 3.0},
        ]
    }
    assert compare.numbers(runs) == {
        "results[0].units": 8,
        "results[0].patch_steps": 5,
        "results[0].seed": 0,
        "results[0].s": 1.0,
        "results[1].units": 8,
        "results[1].patch_steps": 5,
        "results[1].seed": 1,
        "results[1].s": 3.0,
    }


def test_machines_and_versions_are_compared_field_by_field():
    newer = {**COMMITTED, "machine": {**MACHINE, "cpu_id": "family 26"}, "versions": {**VERSIONS, "torch": "2.14"}}
    assert compare.machine_differences(newer, COMMITTED) == [
        "cpu_id: not recorded -> family 26",
        "versions.torch: 2.13.0+cpu -> 2.14",
    ]
    assert compare.machine_differences(dict(COMMITTED), COMMITTED) == []
    unknown = {**COMMITTED, "machine": None, "machine_note": "not recorded", "versions": None, "versions_note": "-"}
    assert "cpu: AMD EPYC -> not recorded" in compare.machine_differences(unknown, COMMITTED)


def test_bad_records_are_named_and_the_others_still_compared(tmp_path, capsys):
    committed = tmp_path / "results"
    write(committed / "run.json", COMMITTED)
    (tmp_path / "list.json").write_text("[1, 2]")
    (committed / "list.json").write_text("[1, 2]")
    old_shape = {k: v for k, v in COMMITTED.items() if k != "numbers"} | COMMITTED["numbers"]
    write(committed / "old.json", old_shape)
    write(tmp_path / "old.json", COMMITTED)
    good = write(tmp_path / "run.json", COMMITTED)
    paths = [str(tmp_path / "list.json"), str(tmp_path / "old.json"), str(good)]
    assert compare.main([*paths, "--against", str(committed)]) == 1
    captured = capsys.readouterr()
    assert "not a JSON object" in captured.err and "list.json" in captured.err
    assert "old.json" in captured.err and "no 'numbers' field" in captured.err  # a record of no schema
    assert "elapsed_s" in captured.out  # the other file is still compared
