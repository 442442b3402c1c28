"""``favbot-rl make-table``: the paper's procedure automated, an actuation table from a
characterisation sweep (``favbot-rl sweep --out DIR`` -> ``DIR/sweep.json``) by a stated rule
(``favbot_rl.analysis.make_table``): STRAIGHT the fastest forward frequency with a turning radius
of at least ``--straight-min-radius``; LEFT / RIGHT the fastest-turning CCW / CW frequency still
moving forward at ``--turn-speed-fraction`` of STRAIGHT's speed; SEARCH the fastest turn in place
(radius at most ``--search-max-radius``), clockwise as the paper's. Durations: Set 1's.

    favbot-rl sweep --out experiments/results/sweep --no-plots
    favbot-rl make-table --sweep experiments/results/sweep/sweep.json --out favbot_rl/configs/actuation/sweep.yaml
"""

from __future__ import annotations

from pathlib import Path


def register(sub) -> None:
    from favbot_rl.analysis.make_table import TableRule

    d = TableRule()
    p = sub.add_parser("make-table", help="an actuation table from a characterisation sweep (sweep.json), "
                                          "by a stated rule")
    p.add_argument("--sweep", required=True, type=Path, help="favbot-rl sweep's sweep.json (or its directory)")
    p.add_argument("--out", required=True, type=Path, help="the table YAML to write")
    p.add_argument("--straight-min-radius", type=float, default=d.straight_min_radius_cm,
                   help=f"STRAIGHT: turning radius at least this, cm (default {d.straight_min_radius_cm:g})")
    p.add_argument("--turn-speed-fraction", type=float, default=d.turn_speed_fraction,
                   help=f"LEFT / RIGHT: forward speed at least this x STRAIGHT's (default {d.turn_speed_fraction:g})")
    p.add_argument("--search-max-radius", type=float, default=d.search_max_radius_cm,
                   help=f"SEARCH: turning radius at most this, cm (default {d.search_max_radius_cm:g})")
    p.add_argument("--search-direction", choices=("cw", "ccw", "any"), default=d.search_direction)
    p.add_argument("--durations", default=d.durations, help="table whose durations are kept (default set1)")
    p.set_defaults(func=run)


def run(args) -> int:
    from favbot_rl.analysis.make_table import TableRule, load_sweep, save_table, sweep_model, table_from_sweep

    rule = TableRule(args.straight_min_radius, args.turn_speed_fraction, args.search_max_radius,
                     args.search_direction, args.durations)
    table = table_from_sweep(load_sweep(args.sweep), rule)
    model = sweep_model(args.sweep)
    from favbot_rl.io import check_out_file
    check_out_file(args.out)
    cmd = (f"favbot-rl make-table --sweep {args.sweep} --out {args.out} --straight-min-radius "
           f"{rule.straight_min_radius_cm:g} --turn-speed-fraction {rule.turn_speed_fraction:g} "
           f"--search-max-radius {rule.search_max_radius_cm:g} --search-direction {rule.search_direction} "
           f"--durations {rule.durations}")
    save_table(table, args.out, "Actuation table from a characterisation sweep (favbot_rl.analysis.make_table):\n"
               "STRAIGHT fastest forward with a large turning radius, LEFT / RIGHT fastest CCW / CW turn\n"
               "with a forward-speed floor, SEARCH fastest turn in place; durations of "
               f"{rule.durations}.\n" + (f"Model: {model}.\n" if model else "")
               + f"Generated, do not edit: {cmd}")
    print("make-table: " + ", ".join(f"{m.upper()} {v['freq_khz']} kHz / {v['duration_s']:g} s"
                                     for m, v in table.to_dict().items()) + f" -> {args.out}")
    return 0
