"""Every committed result that depends on the model names today's model: a refit (or a
dynamics revision) that moves results fails here until ``experiments/rerun_model.py --run``
has rerun what depends on it."""

from __future__ import annotations


def test_every_committed_result_names_todays_model(load_script):
    rm = load_script("experiments/rerun_model.py")
    # Training runs live in runs/ (not committed, absent on a fresh clone); the committed
    # results they feed (adaptive/results.json, the shipped policies) are checked here.
    committed = [s for s in rm.steps() if not any(isinstance(p, rm.Run) for p in s.probes)]
    assert len(committed) >= 30
    states = {s.name: s.state() for s in committed}
    stale = {name: state for name, state in states.items() if state != "current"}
    assert not stale, (f"not on today's model {rm.nominal_model()}: {stale}; rerun them with "
                       f"python experiments/rerun_model.py --run")
