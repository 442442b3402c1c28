"""The package's rooms: every import (module-level or inside a function) points one way,
down the layers below, and no two modules import each other, directly or in a circle."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "favbot_rl"

#: room -> layer; a module may import its own room and rooms of a lower layer only.
LAYERS = {
    "favbot_rl.config": 0, "favbot_rl.io": 0, "favbot_rl.actuation": 0,
    "favbot_rl.physics": 1, "favbot_rl.camera": 1,
    "favbot_rl.vision": 2,
    "favbot_rl.envs": 3,
    "favbot_rl.agents": 4,
    "favbot_rl.control": 5,
    "favbot_rl.bridge": 6,
    "favbot_rl.analysis": 7,
    "favbot_rl.cli": 8,
}
#: the package's ``__init__`` only registers the gymnasium ids (``envs.registration``).
ENTRY = "favbot_rl"
FOUNDATIONS = {"config", "io", "actuation"}


def modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def import_graph() -> dict[str, set[str]]:
    """module -> the package modules it imports anywhere in its file."""
    mods = modules()
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for name, path in mods.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[:len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([node.module] if node.module else []))
                subs = [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in mods]
                targets = subs if len(subs) == len(node.names) else [base] + subs
            for target in targets:
                while target not in mods and "." in target:
                    target = target.rpartition(".")[0]
                if target in mods and target != name and target.startswith("favbot_rl"):
                    graph[name].add(target)
    return graph


def room(module: str) -> str:
    for prefix in sorted(LAYERS, key=len, reverse=True):
        if module == prefix or module.startswith(prefix + "."):
            return prefix
    raise AssertionError(f"{module} is in no room; rooms: {sorted(LAYERS)}")


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_circle():
    assert cycles(import_graph()) == []


def test_every_import_points_down():
    upward = []
    for module, targets in import_graph().items():
        if module == ENTRY:
            continue
        for target in targets:
            if target == ENTRY:
                upward.append(f"{module} -> {target} (the package entry)")
            elif LAYERS[room(target)] > LAYERS[room(module)]:
                upward.append(f"{module} -> {target}")
    assert upward == []


def test_the_entry_only_registers_the_envs():
    assert import_graph()[ENTRY] == {"favbot_rl.envs.registration"}


def test_the_root_holds_only_foundations():
    root = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__"}
    assert root == FOUNDATIONS and len(root) <= 5


@pytest.mark.parametrize("module", sorted(modules()))
def test_every_module_is_in_a_room(module):
    if module != ENTRY:
        room(module)
