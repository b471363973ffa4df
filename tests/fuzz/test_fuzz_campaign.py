"""The campaign machinery itself: failures are counted (not stopped at), unnamed errors count as failures."""

from __future__ import annotations

from pathlib import Path

import pytest

from game.bench.fuzz import Campaign, damaged, fuzz_all, run_campaign


def _fragile(path: Path) -> str | None:
    data = path.read_bytes()
    if b"[" in data:
        raise ValueError("unbalanced")  # an unhandled exception: a failure
    if b"=" not in data:
        raise OSError("no name here")
    return None


def test_failures_are_counted_and_the_run_goes_on(tmp_path: Path) -> None:
    base = b"a = 1\n"
    (tmp_path / "f.toml").write_bytes(base)
    result = run_campaign(Campaign("fragile", tmp_path / "f.toml", base, _fragile, examples=(b"[",)), 100)
    assert result.cases >= 101 and 0 < result.failures < result.cases
    assert result.first_failure.startswith("ValueError: unbalanced")
    assert set(result.failure_kinds) <= {"ValueError", "OSError"} and sum(result.failure_kinds.values()) == \
        result.failures


def test_a_broken_base_file_is_refused(tmp_path: Path) -> None:
    (tmp_path / "f.toml").write_bytes(b"nothing")
    with pytest.raises(RuntimeError, match="base file fails"):
        run_campaign(Campaign("broken", tmp_path / "f.toml", b"nothing", lambda p: "broken"), 10)


def test_damaged_copies_differ_from_the_base() -> None:
    from hypothesis import given, settings

    seen: list[bytes] = []

    @settings(max_examples=50, database=None)
    @given(data=damaged(b"key = [1, 2]\n"))
    def collect(data: bytes) -> None:
        seen.append(data)

    collect()
    assert len(set(seen)) > 25 and any(len(d) > 100 for d in seen)


def test_without_hypothesis_the_section_is_skipped(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "hypothesis", None)  # makes `import hypothesis` fail
    assert fuzz_all(tmp_path, 5) == {"skipped": "hypothesis not installed"}


def test_every_target_is_reported_with_its_cases_and_failures(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                             ctx) -> None:
    """Every target of CASES or SETUPS is run and listed (one added to either table shows up on its own); a
    target without a set-up is one failure, not a silent gap."""
    from game.bench import fuzz

    def extra(folder: Path) -> Campaign:
        return Campaign("extra", folder / "f.toml", b"a = 1\n", _fragile)

    monkeypatch.setattr(fuzz, "SETUPS", {**fuzz.SETUPS, "extra": extra})
    monkeypatch.setattr(fuzz, "CASES", {**fuzz.CASES, "orphan": 10})
    lines: list[str] = []
    result = fuzz.fuzz_all(tmp_path, 2, lines.append, ctx)
    names = [r["target"] for r in result["targets"]]
    assert names == [*fuzz.CASES, "extra"] and "replay" in names and "orphan" in names
    for record in result["targets"]:
        assert any(line.startswith(f"fuzz: {record['target']}: {record['cases']} cases, "
                                   f"{record['failures']} failures") for line in lines), lines
    orphan = next(r for r in result["targets"] if r["target"] == "orphan")
    assert (orphan["cases"], orphan["failures"]) == (0, 1) and "SETUPS" in orphan["first_failure"]
    extra_record = next(r for r in result["targets"] if r["target"] == "extra")
    assert extra_record["cases"] >= 2
    assert result["cases"] == sum(r["cases"] for r in result["targets"])
    assert result["failures"] == sum(r["failures"] for r in result["targets"]) >= 1
    assert lines[-1] == f"fuzz: all {len(names)} targets: {result['cases']} cases, {result['failures']} failures"


def test_the_bench_command_lists_every_target_and_fails_on_failures(tmp_path: Path, capsys) -> None:
    from game.commands.bench import _fuzz_failures

    fuzz = {"targets": [{"target": "replay", "cases": 201, "failures": 0},
                        {"target": "simfile_ssc", "cases": 90, "failures": 3}]}
    assert _fuzz_failures(fuzz) == 3
    out = capsys.readouterr().out.splitlines()
    assert [line.split()[1:6] for line in out] == [["replay", "201", "cases", "0", "failures"],
                                                   ["simfile_ssc", "90", "cases", "3", "failures"],
                                                   ["all", "291", "cases", "3", "failures"]]
    assert _fuzz_failures({"skipped": "hypothesis not installed"}) == 0
