"""benchmarks/README.md is generated from the records in benchmarks/results/ (benchmarks/index.py), and
every record there has the schema's fields (benchmarks/record.py)."""

import json

import pytest

from helpers.benchmarks import BENCHMARKS, RESULTS, load_benchmark

index = load_benchmark("index")
record = load_benchmark("record")

RECORD = {
    "benchmark": "toy",
    "about": "A toy measurement.",
    "command": "python benchmarks/toy.py",
    "commit": "abc1234",
    "machine": {"cpu": "AMD EPYC", "cores": 2},
    "versions": {"python": "3.11.7"},
    "numbers": {"elapsed_s": 12.5, "rows": [{"name": "a", "s": 1.0}, {"name": "b", "s": 2.0}]},
}


def test_the_readme_is_what_the_records_give():
    assert (BENCHMARKS / "README.md").read_text() == index.render(RESULTS), (
        "benchmarks/README.md is not what the records give: run python benchmarks/index.py (make benchmark-index)"
    )


@pytest.mark.parametrize("path", sorted(RESULTS.glob("*.json")), ids=lambda p: p.name)
def test_every_committed_record_has_the_schemas_fields(path):
    record.read_record(path)  # raises RecordError naming the file and every field that is wrong


def test_a_record_without_a_field_of_the_schema_is_refused_by_name(tmp_path):
    path = tmp_path / "toy.json"
    path.write_text(json.dumps({k: v for k, v in RECORD.items() if k != "commit"}))
    with pytest.raises(record.RecordError, match=r"toy\.json: no 'commit' field"):
        record.read_record(path)
    with pytest.raises(record.RecordError, match=r"toy\.json: .*no 'commit' field"):
        index.render(tmp_path)  # and nothing is generated from it


def test_an_unknown_field_needs_a_note_and_a_stray_one_is_refused():
    unknown = {**RECORD, "commit": None}
    assert record.record_problems(unknown) == ["commit is null without a commit_note saying why"]
    assert record.record_problems({**unknown, "commit_note": "recorded in abc1234"}) == []
    stray = {**RECORD, "elapsed_s": 3}
    assert record.record_problems(stray) == [
        "'elapsed_s' is not a field of the schema (benchmarks/record.py): put it under numbers"
    ]
    inside = {**RECORD, "machine": {"cpu": "x86_64", "versions": {"torch": "2.13"}}}
    assert record.record_problems(inside) == ["machine holds versions: they go under versions"]
    earlier = {**RECORD, "history": [{k: v for k, v in RECORD.items() if k not in ("benchmark", "about")}]}
    assert record.record_problems(earlier) == [
        "history[0]: no 'about' field (what it measures and on what, a sentence or two)"
    ]


def test_a_written_record_has_the_schema_and_this_machines_versions(tmp_path):
    out = tmp_path / "new" / "toy.json"
    written = record.write_record(out, "toy", RECORD["numbers"], about="A toy.", command="python benchmarks/toy.py")
    assert json.loads(out.read_text()) == written
    assert list(written)[:2] == ["benchmark", "about"] and written["numbers"] == RECORD["numbers"]
    assert "versions" not in written["machine"] and written["versions"]["python"]
    assert written["commit"] is None or record.COMMIT.match(written["commit"])


def test_the_index_renders_a_record_compactly(tmp_path):
    long = {**RECORD, "numbers": {**RECORD["numbers"], "note": "x" * 5000, "rows": [{"s": i} for i in range(50)]}}
    (tmp_path / "toy.json").write_text(json.dumps(long))
    text = index.render(tmp_path)
    assert "## toy.json" in text and "A toy measurement." in text and "AMD EPYC, 2 cores" in text
    assert "| elapsed_s | 12.5 |" in text and "38 more rows" in text
    assert max(len(line) for line in text.splitlines()) < 1000
    assert index.render(tmp_path) == text  # the same records, the same text
    assert index.main(["--results", str(tmp_path), "--out", str(tmp_path / "README.md"), "--check"]) == 1
    assert index.main(["--results", str(tmp_path), "--out", str(tmp_path / "README.md")]) == 0
    assert index.main(["--results", str(tmp_path), "--out", str(tmp_path / "README.md"), "--check"]) == 0
