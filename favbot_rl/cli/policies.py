"""``favbot-rl policies``: the learned policies shipped in ``favbot_rl/data/policies/``, one
per line, name first (then its env id and a one-line description; a recurrent policy's
description starts with ``[recurrent, GRU <size>]``, from its ``info.json``)."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("policies", help="list the shipped learned policies, one per line, name first")
    p.set_defaults(func=run)


def run(args) -> int:
    from favbot_rl.control.learned import POLICY_ROOT, shipped_policies

    names = shipped_policies()
    if not names:
        print(f"(no shipped policies in {POLICY_ROOT})")
    for name in names:
        import json

        import yaml

        cfg = yaml.safe_load((POLICY_ROOT / name / "config.yaml").read_text()) or {}
        info_path = POLICY_ROOT / name / "info.json"
        info = json.loads(info_path.read_text()) if info_path.exists() else {}
        desc = info.get("description", "")
        if info.get("recurrent"):
            desc = f"[recurrent, GRU {info.get('gru_size', '?')}] {desc}"
        print(f"{name}\t{cfg.get('env_id', '?')}\t{desc}")
    return 0
