"""The core's layering: plain Python (no rclpy, no PyBullet), one package per part, no cycle between the parts."""
import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CORE = ROOT / "peel_ros" / "core"
PARTS = ("physics", "arm", "studies", "estimation", "vision", "gap", "reality", "recording", "report")


def _core_modules() -> list[str]:
    return sorted(".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
                  for p in CORE.rglob("*.py"))


def _top_level_imports(path: Path) -> set[str]:
    """Modules imported at module level (not inside a function: a lazy import is how a cycle is broken)."""
    names = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
    return names


def part_graph() -> dict[str, set[str]]:
    g = {p: set() for p in PARTS}
    for f in CORE.rglob("*.py"):
        rel = f.relative_to(CORE).parts
        if len(rel) < 2:
            continue
        for n in _top_level_imports(f):
            bits = n.split(".")
            if bits[:2] == ["peel_ros", "core"] and len(bits) > 2 and bits[2] != rel[0]:
                g[rel[0]].add(bits[2])
    return g


def _cycle(g: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(g.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state and (c := visit(m)):
                return c
        state[n] = 2
        stack.pop()
        return None

    for n in sorted(g):
        if n not in state and (c := visit(n)):
            return c
    return None


def test_the_core_is_a_package_per_part_with_no_loose_modules():
    loose = sorted(p.name for p in CORE.glob("*.py") if p.name != "__init__.py")
    assert not loose, f"modules directly under peel_ros/core: {loose}"
    assert sorted(p.name for p in CORE.iterdir() if (p / "__init__.py").exists()) == sorted(PARTS)


def test_importing_the_whole_core_loads_neither_rclpy_nor_pybullet():
    mods = _core_modules()
    assert len(mods) > 30
    code = (f"import importlib, sys\nfor m in {mods!r}:\n    importlib.import_module(m)\n"
            "print(sorted({m.split('.')[0] for m in sys.modules} & {'rclpy', 'pybullet', 'rosbags', 'dask'}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_no_cycle_between_the_parts():
    g = part_graph()
    assert _cycle(g) is None, f"import cycle between core parts: {' -> '.join(_cycle(g))}"
    assert "physics" in g["arm"] or "physics" in g["studies"]      # the graph is read, not empty
    assert not g["physics"] - {"physics"}, f"physics imports {g['physics']}: it is the bottom layer"


def test_the_cycle_check_can_fail():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None
