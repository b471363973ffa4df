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
