"""docs/conventions.md §5: the core packages import no ROS (no rclpy, no *_msgs, no rosidl, no
builtin_interfaces), checked on the sources with ``ast`` and at run time in a fresh interpreter."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CORE_DIRS = (
    REPO / "auv_dock_guidance" / "auv_dock_guidance" / "core",
    REPO / "auv_dock_sim" / "auv_dock_sim" / "core",
)


def _is_ros(module: str) -> bool:
    top = module.split(".")[0]
    return (
        top == "rclpy"
        or top == "builtin_interfaces"
        or top.startswith("rosidl")
        or top.endswith("_msgs")
        or module.endswith("_msgs")
    )


def _imports(tree: ast.AST) -> list[tuple[int, str]]:
    """(line, module) of every absolute import, including ``from x import y`` as ``x`` and
    ``x.y`` (``from auv_dock_msgs import msg``), and ``importlib.import_module("...")`` /
    ``__import__("...")`` with a literal name."""
    found: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module))
            found += [(node.lineno, f"{node.module}.{alias.name}") for alias in node.names]
        elif (
            isinstance(node, ast.Call)
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            if name in ("import_module", "__import__"):
                found.append((node.lineno, node.args[0].value))
    return found


def _core_sources() -> list[Path]:
    return sorted(p for d in CORE_DIRS for p in d.rglob("*.py"))


def test_core_directories_exist() -> None:
    for d in CORE_DIRS:
        assert (d / "__init__.py").is_file(), d
    assert len(_core_sources()) >= 2


@pytest.mark.parametrize(
    "module",
    [
        "rclpy",
        "rclpy.node",
        "auv_dock_msgs.msg",
        "nav_msgs",
        "geometry_msgs.msg",
        "builtin_interfaces.msg",
        "rosidl_runtime_py",
        "rosidl_parser.definition",
    ],
)
def test_detector_flags_ros_imports(module: str) -> None:
    """The checker itself must fail on each kind of forbidden import."""
    for src in (
        f"import {module}\n",
        f"from {module} import X\n",
        f"import importlib\nimportlib.import_module('{module}')\n",
    ):
        assert any(_is_ros(m) for _, m in _imports(ast.parse(src))), src


@pytest.mark.parametrize(
    "module",
    ["numpy", "casadi", "scipy.integrate", "yaml", "auv_dock_guidance.core.model", "dataclasses"],
)
def test_detector_allows_plain_imports(module: str) -> None:
    assert not any(_is_ros(m) for _, m in _imports(ast.parse(f"import {module}\n")))


def test_core_sources_import_no_ros() -> None:
    offenders = []
    for path in _core_sources():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        offenders += [
            f"{path.relative_to(REPO)}:{line}: {mod}"
            for line, mod in _imports(tree)
            if _is_ros(mod)
        ]
    assert not offenders, "ROS imports in core:\n" + "\n".join(offenders)


def _core_module_names() -> list[str]:
    names = []
    for d in CORE_DIRS:
        package_root = d.parent.parent
        for path in sorted(d.rglob("*.py")):
            parts = path.relative_to(package_root).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            names.append(".".join(parts))
    return names


def test_importing_core_loads_no_ros() -> None:
    """Import every core module in a fresh interpreter: rclpy and *_msgs stay out of sys.modules."""
    modules = _core_module_names()
    code = (
        "import importlib, sys\n"
        f"for name in {modules!r}:\n"
        "    importlib.import_module(name)\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] == 'rclpy'\n"
        "             or m.split('.')[0].endswith('_msgs') or m.split('.')[0].startswith('rosidl')\n"
        "             or m.split('.')[0] == 'builtin_interfaces')\n"
        "print(len(sys.modules))\n"
        "sys.exit('ROS modules loaded: ' + ', '.join(bad) if bad else 0)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=REPO
    )
    assert proc.returncode == 0, proc.stderr + proc.stdout
    assert "auv_dock_guidance.core.idvd" in modules
