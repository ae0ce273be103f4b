"""The packages import only downward (docs/architecture.md): checked from the source, so a new import that
crosses a room fails here instead of growing a cycle."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# package or module (as a path under the repository) -> module prefixes it must never import
FORBIDDEN: dict[str, tuple[str, ...]] = {
    "conductor/run": ("conductor.results", "conductor.tui", "conductor.commands"),
    "conductor/results": ("conductor.run", "conductor.tui", "conductor.commands"),
    "conductor/tui/services": ("conductor.tui.widgets", "conductor.tui.screens", "conductor.tui.app"),
    "sim": ("conductor", "analysis", "db"),
    "analysis": ("conductor", "sim", "db", "rclpy", "rosidl_runtime_py"),
    # the readers (analysis/sources) build TrialData and GaitEvents; those never import a reader
    "analysis/trial_data.py": ("analysis.sources",),
    "analysis/gait_events.py": ("analysis.sources",),
    "db": ("conductor", "sim", "analysis"),
    "robot_config": ("conductor", "sim", "analysis", "db"),
    "i3sa_errors": ("conductor", "sim", "analysis", "db", "robot_config", "i3sa_records"),
    "i3sa_records": ("conductor", "sim", "analysis", "db", "robot_config", "i3sa_errors"),
    # the helpers shared by tests and benchmarks are below both
    "benchmarks": ("tests",),
    "testkit": ("tests", "benchmarks"),
}


def imported_modules(source: str) -> list[tuple[int, str]]:
    """Every absolute module a source imports, at module level or inside a function, with its line."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module))
            found += [(node.lineno, f"{node.module}.{alias.name}") for alias in node.names]
    return found


def violations(package: str, forbidden: tuple[str, ...]) -> list[str]:
    """`file:line imports module` for every import of a forbidden prefix from `package` (a directory or a file)."""
    out = []
    base = ROOT / package
    for path in [base] if base.suffix == ".py" else sorted(base.rglob("*.py")):
        for line, module in imported_modules(path.read_text()):
            if any(module == f or module.startswith(f + ".") for f in forbidden):
                out.append(f"{path.relative_to(ROOT)}:{line} imports {module}")
    return sorted(set(out))


def test_every_package_imports_only_downward() -> None:
    problems = [v for package, forbidden in FORBIDDEN.items() for v in violations(package, forbidden)]
    assert problems == [], "imports against docs/architecture.md:\n" + "\n".join(problems)


def test_the_check_sees_imports_inside_functions_and_from_lists() -> None:
    source = "import os\ndef f():\n    from conductor import results\n    import conductor.run.session\n"
    modules = [m for _, m in imported_modules(source)]
    assert "conductor.results" in modules and "conductor.run.session" in modules and "os" in modules


def test_every_room_named_in_the_rules_exists() -> None:
    missing = [p for p in FORBIDDEN if not (ROOT / p / "__init__.py").is_file() and not (ROOT / p).is_file()]
    assert missing == []
