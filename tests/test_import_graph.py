"""The package's modules import one another without a cycle (function-level imports included), each only from its own
layer or lower ones."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "sb3_plume"


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path, known: set[str]) -> set[str]:
    """sb3_plume modules that ``path`` imports anywhere (``from a import b`` counts a.b when it is a module)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module, *(f"{node.module}.{alias.name}" for alias in node.names)]
        else:
            continue
        found |= {name for name in names if name in known}
    return found


def import_graph() -> dict[str, set[str]]:
    paths = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    known = set(paths)
    # A package's __init__ importing its own submodules is how packages expose them, not a cycle.
    return {name: {m for m in imported_modules(path, known) if m != name and not m.startswith(name + ".")}
            for name, path in paths.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def test_no_import_cycle_inside_the_package():
    graph = import_graph()
    assert "sb3_plume.imitation.dagger" in graph and graph["sb3_plume.imitation.dagger"]  # the walk sees imports
    cycle = find_cycle(graph)
    assert cycle is None, " -> ".join(cycle)


def test_the_cycle_finder_finds_a_planted_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


#: The package's layers, lowest first: a module imports only from its own layer or lower ones. Top-level helpers
#: sit where what they import and who imports them puts them: checks and seeding import nothing of the package;
#: the shipped agents (pretrained) are exports of the algorithm; zoo (rl-zoo3's entry point) and __main__ are
#: command lines. The package root registers the env and so stands with it.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("checks", "seeding"),
    ("simulator",),
    ("navigators",),
    ("envs", ""),
    ("recurrent_td3", "pretrained"),
    ("experiments",),
    ("imitation",),
    ("cli", "zoo", "__main__"),
)


def layer_of(module: str) -> int:
    """The index in :data:`LAYERS` of a module's top-level part (``""`` for the package root)."""
    part = module.split(".")[1] if "." in module else ""
    for index, parts in enumerate(LAYERS):
        if part in parts:
            return index
    raise LookupError(f"{module}: place its top-level part {part!r} in LAYERS")


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    """Every import from a lower layer to a higher one, as ``"a (layer) -> b (layer)"``. An import of the package
    root alone (``from sb3_plume import pretrained`` names it too) is not counted: Python imports it first anyway."""
    return [f"{module} ({LAYERS[layer_of(module)][0]}) -> {target} ({LAYERS[layer_of(target)][0]})"
            for module in sorted(graph) for target in sorted(graph[module])
            if target != "sb3_plume" and layer_of(target) > layer_of(module)]


def test_every_module_has_a_layer():
    for module in import_graph():
        layer_of(module)


def test_no_module_imports_from_a_higher_layer():
    upward = upward_imports(import_graph())
    assert not upward, "imports from a lower layer to a higher one:\n" + "\n".join(upward)


def test_the_layer_check_finds_a_planted_upward_import():
    graph = {"sb3_plume.envs.task": {"sb3_plume.simulator", "sb3_plume"},
             "sb3_plume.experiments.settings": {"sb3_plume.imitation.demonstrations"}}
    assert upward_imports(graph) == ["sb3_plume.experiments.settings (experiments) -> "
                                     "sb3_plume.imitation.demonstrations (imitation)"]
    with pytest.raises(LookupError, match="place its top-level part 'newthing'"):
        layer_of("sb3_plume.newthing")
