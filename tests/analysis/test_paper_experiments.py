"""The paper-experiments summary: Experiment 2's verdict follows from Set 2's success and
SEARCH cycles against Set 1's, and ``--summary-only`` rewrites paper.md from paper.json."""

from __future__ import annotations

import json
import sys

import pytest


def _stat(mean, lo, hi):
    return {"mean": mean, "ci95": [lo, hi]}


@pytest.mark.parametrize("s2_success, s2_search, words", [
    (_stat(0.90, 0.88, 0.92), _stat(20.0, 19.0, 21.0), "succeeds less and searches more"),
    (_stat(0.90, 0.88, 0.92), _stat(17.0, 16.0, 18.0), "costs Set 2 success"),
    (_stat(0.94, 0.93, 0.96), _stat(20.0, 19.0, 21.0), "without a measurable cost in success"),
    (_stat(0.94, 0.93, 0.96), _stat(17.0, 16.0, 18.0), "does not make Set 2 lose the star"),
])
def test_overcorrection_verdict_follows_success_and_search(load_script, s2_success, s2_search,
                                                           words):
    pe = load_script("experiments/paper_experiments.py")
    s1 = {"success_rate": _stat(0.944, 0.93, 0.96), "search_cycles": _stat(17.3, 16.5, 18.1)}
    s2 = {"success_rate": s2_success, "search_cycles": s2_search}
    assert words in pe._overcorrection_verdict(s1, s2)


def test_summary_only_needs_paper_json(load_script, tmp_path, monkeypatch):
    pe = load_script("experiments/paper_experiments.py")
    monkeypatch.setattr(sys, "argv", ["paper_experiments.py", "--summary-only", "--out", str(tmp_path)])
    with pytest.raises(SystemExit, match="paper.json does not exist"):
        pe.main()
    assert not (tmp_path / "paper.md").exists()


def test_summary_only_reproduces_the_committed_summary(load_script, tmp_path, monkeypatch):
    """The committed paper.md is what write_summary makes of the committed paper.json."""
    pe = load_script("experiments/paper_experiments.py")
    src = pe.ROOT / "results"
    (tmp_path / "paper.json").write_text((src / "paper.json").read_text())
    monkeypatch.setattr(sys, "argv", ["paper_experiments.py", "--summary-only", "--out", str(tmp_path)])
    pe.main()
    assert (tmp_path / "paper.md").read_text() == (src / "paper.md").read_text()
    assert json.loads((tmp_path / "paper.json").read_text())["episodes"] >= 1
