"""make-table (a sweep -> a table by the stated rule) and tune-table (seeded optuna search)."""

import json

import pytest

from favbot_rl import cli
from favbot_rl.actuation import load_table
from favbot_rl.analysis.make_table import TableRule, choose_frequencies, table_from_sweep


def _rec(f, v_t, omega, v=None):
    return {"freq_khz": f, "v": abs(v_t) if v is None else v, "v_t": v_t, "v_l": 0.0, "omega": omega}


def synthetic_sweep():
    """A made-up robot: 3 kHz fast and straight, 8 kHz faster but curving (radius 10 cm),
    12 / 14 kHz turning CCW / CW while moving, 20 kHz a fast CCW spin that barely moves,
    30 / 31 kHz clockwise in place, the rest immobile."""
    recs = {f: _rec(f, 0.0, 0.0, 0.01) for f in range(1, 101)}
    recs.update({3: _rec(3, 4.0, 0.02), 8: _rec(8, 5.0, 0.5), 12: _rec(12, 2.0, 0.7),
                 13: _rec(13, 0.5, 0.9), 14: _rec(14, 1.5, -0.25), 20: _rec(20, 0.05, 0.95),
                 30: _rec(30, 0.1, -0.3, 0.3), 31: _rec(31, 0.05, -0.2, 0.2)})
    return list(recs.values())


def test_rule_picks_straight_turns_and_search():
    freqs = choose_frequencies(synthetic_sweep())
    # STRAIGHT: 8 kHz is faster but its radius (10 cm) is below 30 cm; LEFT: 13 kHz turns
    # faster but below the speed floor (0.25 x 4 cm/s); SEARCH: 30 kHz, the fastest CW in place
    assert freqs == {"straight": 3, "left": 12, "right": 14, "search": 30}
    assert choose_frequencies(synthetic_sweep(), TableRule(search_direction="any"))["search"] == 20
    table = table_from_sweep(synthetic_sweep())
    set1 = load_table("set1")
    assert [table[m].duration_s for m in range(4)] == [set1[m].duration_s for m in range(4)]


def test_rule_without_a_candidate_is_an_error():
    recs = [r if r["omega"] >= 0 else {**r, "omega": 0.0} for r in synthetic_sweep()]
    with pytest.raises(ValueError, match="RIGHT"):
        choose_frequencies(recs)


def test_make_table_cli_writes_a_loadable_table(tmp_path):
    sweep = tmp_path / "sweep.json"
    sweep.write_text(json.dumps({"records": synthetic_sweep()}))
    out = tmp_path / "t.yaml"
    assert cli.main(["make-table", "--sweep", str(tmp_path), "--out", str(out)]) == 0
    table = load_table(out)
    assert table.straight.freq_khz == 3 and table.search.freq_khz == 30
    assert "Generated, do not edit: favbot-rl make-table" in out.read_text()
    assert "Model:" not in out.read_text()      # a sweep naming no model (a measured one)


def test_make_table_on_a_simulated_sweep(tmp_path):
    """On the simulated robot's own sweep the rule finds a table whatever the fit: STRAIGHT
    moves forward, LEFT / RIGHT turn CCW / CW, SEARCH turns clockwise."""
    assert cli.main(["sweep", "--out", str(tmp_path), "--trials", "2", "--no-plots"]) == 0
    data = json.loads((tmp_path / "sweep.json").read_text())
    recs = {r["freq_khz"]: r for r in data["records"]}
    table = table_from_sweep(list(recs.values()))
    out = tmp_path / "t.yaml"     # the table names the model of the sweep it came from
    assert cli.main(["make-table", "--sweep", str(tmp_path), "--out", str(out)]) == 0
    assert load_table(out) == table and f"Model: {data['model']}." in out.read_text()
    assert recs[table.straight.freq_khz]["v_t"] > 0
    assert recs[table.left.freq_khz]["omega"] > 0 > recs[table.right.freq_khz]["omega"]
    assert recs[table.search.freq_khz]["omega"] < 0


@pytest.mark.slow
def test_tune_table_is_deterministic_and_writes_a_valid_table(tmp_path):
    argv = ["tune-table", "--budget", "4", "--episodes", "8", "--seed", "3"]
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    assert cli.main(argv + ["--out", str(a)]) == 0
    assert cli.main(argv + ["--out", str(b)]) == 0
    ta, tb = load_table(a), load_table(b)
    assert ta == tb
    ra = json.loads(a.with_suffix(".trials.json").read_text())
    rb = json.loads(b.with_suffix(".trials.json").read_text())
    assert [t["table"] for t in ra["trials"]] == [t["table"] for t in rb["trials"]]
    assert [t["value"] for t in ra["trials"]] == [t["value"] for t in rb["trials"]]
    # Set 1 (Set 2 lies outside the default frequency window) is the first trial; the best is no worse
    assert ra["trials"][0]["table"] == load_table("set1").to_dict()
    assert ra["value"] == min(t["value"] for t in ra["trials"])
    assert 0 < ra["value"] <= 300.0
    # another seed samples other tables
    assert cli.main(["tune-table", "--budget", "4", "--episodes", "8", "--seed", "4", "--out",
                     str(tmp_path / "c.yaml")]) == 0
    rc = json.loads((tmp_path / "c.trials.json").read_text())
    assert [t["table"] for t in rc["trials"][1:]] != [t["table"] for t in ra["trials"][1:]]
    # the default window keeps every frequency within 6 kHz of Set 1's; the full range
    # also starts from Set 2
    set1 = load_table("set1").to_dict()
    for t in ra["trials"]:
        assert all(abs(t["table"][m]["freq_khz"] - set1[m]["freq_khz"]) <= 6 for m in set1)
    assert cli.main(["tune-table", "--budget", "3", "--episodes", "8", "--freq-window", "100", "--out",
                     str(tmp_path / "d.yaml")]) == 0
    rd = json.loads((tmp_path / "d.trials.json").read_text())
    assert rd["trials"][1]["table"] == load_table("set2").to_dict()
    # the table drives the paper's controller
    assert cli.main(["evaluate", "--actuation", str(a), "--episodes", "8", "--out", str(tmp_path / "ev")]) == 0
    m = json.loads((tmp_path / "ev" / "metrics.json").read_text())
    assert m["actuation"] == ta.to_dict()
    # the table and its trials name the model they were tuned on: the episodes' own
    assert ra["models"] == [m["model"]] and f"Model: {m['model']}." in a.read_text()


def test_tune_table_rejects_a_bad_budget(tmp_path, capsys):
    assert cli.main(["tune-table", "--budget", "0", "--out", str(tmp_path / "t.yaml")]) == 2
    assert "budget" in capsys.readouterr().err
