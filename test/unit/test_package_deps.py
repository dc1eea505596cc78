"""package.xml declares exactly what each package imports, so that ``rosdep install --from-paths``
followed by ``colcon build`` / ``colcon test`` finds every dependency on a normal ROS 2 install.

The Python sources of each ament_python package (the package directory that gets installed) are
parsed with ``ast``; every absolute import outside the standard library
(``sys.stdlib_module_names``) and outside the package itself maps, through the one table
``IMPORT_KEYS``, to package.xml keys:

* run-time imports must be ``exec_depend`` / ``depend`` keys, or ``<export><pip_depend>`` for PyPI
  distributions that rosdep has no key for (``<pip_test_depend>`` for the tests);
* imports of the package's ``colcon test`` share (setup.cfg ``[tool:pytest]`` ``python_files`` in
  ``testpaths``, plus the ``conftest.py`` files pytest loads for them) that are not run-time keys
  must be ``test_depend`` keys;
* every declaration must be used, except the tool keys named in ``TOOL_KEYS``.

auv_dock_msgs: the packages its ``.msg`` fields name are exactly its ``<depend>`` keys and the
rosidl ``DEPENDENCIES`` (and ``find_package``) of its CMakeLists.txt.
"""

from __future__ import annotations

import ast
import configparser
import re
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import pytest

# The suite's one ast import walker (absolute imports, `from x import y` as x and x.y, and
# importlib.import_module / __import__ with a literal name).
from test_core_imports import _imports

REPO = Path(__file__).resolve().parents[2]
PYTHON_PACKAGES = ("auv_dock_guidance", "auv_dock_sim")
# test modules, importable from each other (pytest puts their directories on sys.path)
TEST_MODULES = frozenset(p.stem for p in (REPO / "test").rglob("*.py"))

# Imported module (longest dotted prefix wins) -> the package.xml keys it needs. ROS packages go by
# their package names; Python libraries by rosdep keys of ros/rosdistro rosdep/python.yaml
# (casadi-pip, mcap-ros2-support and python3-rosbags-pip are rosdep keys installing from PyPI);
# "pip:<dist>" is <export><pip_depend>dist</pip_depend>: a PyPI distribution without a rosdep key.
IMPORT_KEYS: dict[str, tuple[str, ...]] = {
    "rclpy": ("rclpy",),
    "rclpy.lifecycle": ("rclpy", "lifecycle_msgs"),  # rclpy's lifecycle node imports lifecycle_msgs
    "builtin_interfaces": ("builtin_interfaces",),
    "rcl_interfaces": ("rcl_interfaces",),
    "lifecycle_msgs": ("lifecycle_msgs",),
    "std_msgs": ("std_msgs",),
    "geometry_msgs": ("geometry_msgs",),
    "nav_msgs": ("nav_msgs",),
    "rosgraph_msgs": ("rosgraph_msgs",),
    "diagnostic_msgs": ("diagnostic_msgs",),
    "visualization_msgs": ("visualization_msgs",),
    "auv_dock_msgs": ("auv_dock_msgs",),
    "auv_dock_guidance": ("auv_dock_guidance",),
    "auv_dock_sim": ("auv_dock_sim",),
    "numpy": ("python3-numpy",),
    "scipy": ("python3-scipy",),
    "yaml": ("python3-yaml",),
    "matplotlib": ("python3-matplotlib",),
    "mpl_toolkits": ("python3-matplotlib",),  # mplot3d ships with matplotlib
    "tqdm": ("python3-tqdm",),
    "pytest": ("python3-pytest",),
    "casadi": ("casadi-pip",),
    "mcap_ros2": ("mcap-ros2-support",),
    "rosbags": ("python3-rosbags-pip",),
    "mcap": ("pip:mcap",),
    "distributed": ("pip:distributed",),
}

# Declared keys no Python import stands for: build and test tools.
TOOL_KEYS: dict[str, str] = {
    "ament_cmake": "auv_dock_msgs' build type",
    "rosidl_default_generators": "generates auv_dock_msgs' interfaces",
    "rosidl_default_runtime": "the run-time side of the generated interfaces",
    "pip:pymcap-cli": "`pymcap-cli doctor` checks MCAP files in the recording tests (a program)",
}


@dataclass(frozen=True)
class Manifest:
    """The dependency keys of one package.xml."""

    run: frozenset[str]  # depend, exec_depend, <export><pip_depend> (as "pip:<dist>")
    test: frozenset[str]  # depend, test_depend, <export><pip_test_depend> (as "pip:<dist>")
    build: frozenset[str]  # depend, build_depend, buildtool_depend, build_export_depend, ...

    @property
    def all(self) -> frozenset[str]:
        return self.run | self.test | self.build


def read_manifest(path: Path) -> Manifest:
    """Parse the dependency tags of a package.xml (format 3)."""
    root = ET.parse(path).getroot()

    def keys(*tags: str) -> set[str]:
        return {(e.text or "").strip() for tag in tags for e in root.findall(tag)}

    def pip(tag: str) -> set[str]:
        return {f"pip:{(e.text or '').strip()}" for e in root.findall(f"export/{tag}")}

    return Manifest(
        run=frozenset(keys("depend", "exec_depend") | pip("pip_depend")),
        test=frozenset(keys("depend", "test_depend") | pip("pip_test_depend")),
        build=frozenset(
            keys(
                "depend",
                "build_depend",
                "buildtool_depend",
                "build_export_depend",
                "buildtool_export_depend",
            )
        ),
    )


def keys_for(module: str) -> tuple[str, ...] | None:
    """package.xml keys of an imported module (longest prefix in IMPORT_KEYS), None if unknown."""
    parts = module.split(".")
    for n in range(len(parts), 0, -1):
        found = IMPORT_KEYS.get(".".join(parts[:n]))
        if found is not None:
            return found
    return None


def imported_keys(
    sources: Iterable[tuple[str, str]], own: str, local: frozenset[str] = frozenset()
) -> tuple[dict[str, list[str]], list[str]]:
    """Keys needed by ``(name, text)`` sources: ``({key: ["file:line module", ...]}, unknown)``.

    The standard library, the package ``own`` and the ``local`` modules (tests importing test
    helpers) are skipped; ``unknown`` lists imports that IMPORT_KEYS does not know (each one a
    failure: add it to the table and the package.xml).
    """
    needed: dict[str, list[str]] = {}
    unknown: list[str] = []
    for name, text in sources:
        for line, module in _imports(ast.parse(text, filename=name)):
            top = module.split(".")[0]
            if top in sys.stdlib_module_names or top == own or top in local:
                continue
            where = f"{name}:{line} {module}"
            found = keys_for(module)
            if found is None:
                unknown.append(where)
                continue
            for key in found:
                needed.setdefault(key, []).append(where)
    return needed, unknown


def dependency_problems(
    package: str,
    manifest: Manifest,
    run_sources: Iterable[tuple[str, str]],
    test_sources: Iterable[tuple[str, str]],
) -> list[str]:
    """Every mismatch between a package's imports and its manifest (empty when they agree)."""
    problems: list[str] = []
    run, run_unknown = imported_keys(run_sources, package)
    test, test_unknown = imported_keys(test_sources, package, TEST_MODULES)
    problems += [f"{package}: import not in IMPORT_KEYS: {w}" for w in run_unknown + test_unknown]
    for key, where in sorted(run.items()):
        if key not in manifest.run:
            problems.append(
                f"{package}: {key} is imported but not an exec_depend/depend/pip_depend "
                f"({where[0]})"
            )
    for key, where in sorted(test.items()):
        if key not in manifest.run and key not in manifest.test:
            hint = (
                f"; a test that needs {key} belongs in {key}/setup.cfg python_files"
                if key in PYTHON_PACKAGES
                else ""
            )
            problems.append(
                f"{package}: {key} is imported by its colcon tests but not a test_depend "
                f"({where[0]}){hint}"
            )
    for key in sorted(manifest.run - run.keys() - TOOL_KEYS.keys()):
        problems.append(f"{package}: exec dependency {key} is declared but not imported")
    for key in sorted(manifest.test - manifest.run - test.keys() - TOOL_KEYS.keys()):
        problems.append(
            f"{package}: test_depend {key} is declared but its colcon tests do not import it"
        )
    for key in sorted(manifest.build - TOOL_KEYS.keys() - manifest.run - manifest.test):
        problems.append(f"{package}: build dependency {key} is declared but is no named tool")
    return problems


def _read(paths: Iterable[Path]) -> list[tuple[str, str]]:
    return [(str(p.relative_to(REPO)), p.read_text(encoding="utf-8")) for p in sorted(set(paths))]


def run_source_files(package: str) -> list[Path]:
    """The Python files of the installed package directory (setup.py is build tooling)."""
    return sorted((REPO / package / package).rglob("*.py"))


def colcon_test_files(package: str) -> list[Path]:
    """The test files of the package's `colcon test` share (setup.cfg [tool:pytest]: the
    python_files names in the testpaths directories; each must exist, since pytest silently
    collects nothing for a name that matches no file) and the conftest.py files pytest loads for
    them (their directories up to the repository's test/)."""
    parser = configparser.ConfigParser()
    parser.read(REPO / package / "setup.cfg", encoding="utf-8")
    dirs = [
        (REPO / package / d).resolve()
        for d in parser.get("tool:pytest", "testpaths", fallback="").split()
    ]
    names = parser.get("tool:pytest", "python_files", fallback="").split()
    assert dirs and names, f"{package}/setup.cfg: no [tool:pytest] testpaths / python_files"
    files = [d / n for d in dirs for n in names if (d / n).is_file()]
    missing = sorted(set(names) - {f.name for f in files})
    assert not missing, f"{package}/setup.cfg python_files not in {dirs}: {missing}"
    conftests = {
        d / "conftest.py" for f in files for d in f.parents if d.is_relative_to(REPO / "test")
    }
    return files + sorted(c for c in conftests if c.is_file())


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_package_xml_matches_imports(package: str) -> None:
    manifest = read_manifest(REPO / package / "package.xml")
    problems = dependency_problems(
        package, manifest, _read(run_source_files(package)), _read(colcon_test_files(package))
    )
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("package", PYTHON_PACKAGES)
def test_package_xml_is_ament_python(package: str) -> None:
    root = ET.parse(REPO / package / "package.xml").getroot()
    assert root.get("format") == "3"
    assert root.findtext("name") == package
    assert root.findtext("export/build_type") == "ament_python"


_MANIFEST = Manifest(
    run=frozenset({"rclpy", "python3-numpy", "pip:mcap"}),
    test=frozenset({"python3-pytest"}),
    build=frozenset(),
)


def test_checker_fails_on_an_undeclared_or_unknown_import() -> None:
    ok = [
        (
            "pkg/a.py",
            "import os\nimport numpy as np\nfrom rclpy.node import Node\n"
            "from mcap.writer import Writer\nfrom pkg.core import x\n",
        )
    ]
    tests = [("test/t.py", "import pytest\n")]
    assert dependency_problems("pkg", _MANIFEST, ok, tests) == []
    for src in (
        "import foo\n",
        "import scipy.linalg\n",
        "from casadi import SX\n",
        "import importlib\nimportlib.import_module('yaml')\n",
        "from rclpy.lifecycle import LifecycleNode\n",
    ):
        problems = dependency_problems("pkg", _MANIFEST, ok + [("pkg/b.py", src)], tests)
        assert len(problems) == 1 and "pkg/b.py:" in problems[0], (src, problems)
    problems = dependency_problems("pkg", _MANIFEST, ok, tests + [("test/u.py", "import yaml\n")])
    assert problems == [
        "pkg: python3-yaml is imported by its colcon tests but not a test_depend (test/u.py:1 yaml)"
    ]


def test_checker_fails_on_an_unused_declaration() -> None:
    ok = [("pkg/a.py", "import numpy\nimport rclpy\nimport mcap\n")]
    tests = [("test/t.py", "import pytest\n")]
    extra = Manifest(
        run=_MANIFEST.run | {"nav_msgs"},
        test=_MANIFEST.test | {"python3-rosbags-pip"},
        build=frozenset({"ament_cmake_pytest"}),
    )
    problems = dependency_problems("pkg", extra, ok, tests)
    assert len(problems) == 3, problems
    assert "exec dependency nav_msgs is declared" in problems[0]
    assert "test_depend python3-rosbags-pip is declared" in problems[1]
    assert "build dependency ament_cmake_pytest is declared" in problems[2]


def test_every_import_key_maps_to_keys() -> None:
    assert all(keys and all(k.strip() == k and k for k in keys) for keys in IMPORT_KEYS.values())
    assert keys_for("rclpy.lifecycle.node") == ("rclpy", "lifecycle_msgs")
    assert keys_for("rclpy.node") == ("rclpy",)
    assert keys_for("mcap_ros2.writer") == ("mcap-ros2-support",)
    assert keys_for("foo") is None


_PRIMITIVES = {
    "bool",
    "byte",
    "char",
    "float32",
    "float64",
    "int8",
    "uint8",
    "int16",
    "uint16",
    "int32",
    "uint32",
    "int64",
    "uint64",
    "string",
    "wstring",
}


def msg_packages(msg_dir: Path) -> set[str]:
    """Packages named by the field types of the .msg files (``Header`` is std_msgs/Header)."""
    packages: set[str] = set()
    local = {p.stem for p in msg_dir.glob("*.msg")}
    for path in msg_dir.glob("*.msg"):
        for raw in path.read_text(encoding="utf-8").splitlines():
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            ftype = re.split(r"[\[<]", line.split()[0])[0]
            if "/" in ftype:
                packages.add(ftype.split("/")[0])
            elif ftype == "Header":
                packages.add("std_msgs")
            else:
                assert ftype in _PRIMITIVES or ftype in local, f"{path.name}: unknown type {ftype}"
    return packages


def test_msgs_dependencies_match_their_fields() -> None:
    pkg = REPO / "auv_dock_msgs"
    used = msg_packages(pkg / "msg")
    assert used, "no .msg field names another package: the checker cannot have read them"
    manifest = read_manifest(pkg / "package.xml")
    root = ET.parse(pkg / "package.xml").getroot()
    depends = {(e.text or "").strip() for e in root.findall("depend")}
    assert depends == used, f"<depend> {sorted(depends)} != packages the fields use {sorted(used)}"
    assert manifest.all - depends <= TOOL_KEYS.keys(), sorted(manifest.all - depends)
    assert root.findtext("member_of_group") == "rosidl_interface_packages"
    cmake = (pkg / "CMakeLists.txt").read_text(encoding="utf-8")
    rosidl = re.search(r"rosidl_generate_interfaces\(([^)]*)\)", cmake)
    assert rosidl is not None
    args = rosidl.group(1)
    deps = args.split("DEPENDENCIES", 1)[1].split() if "DEPENDENCIES" in args else []
    assert set(deps) == used, f"rosidl DEPENDENCIES {deps} != {sorted(used)}"
    found = set(re.findall(r"find_package\((\w+) REQUIRED\)", cmake))
    assert found == used | {"ament_cmake", "rosidl_default_generators"}, sorted(found)
