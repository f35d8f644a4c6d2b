"""The core / node split: package cores import only numpy, scipy, the stdlib and sibling cores."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("atmosphere", "rib_structure", "entry_dynamics")
ALLOWED = {"numpy", "scipy", "numba", *PACKAGES}  # numba: the compiled hot path (issue 12)


def _is_ros_file(path: Path, pkg_dir: Path) -> bool:
    rel = path.relative_to(pkg_dir)
    return path.name == "node.py" or path.name.endswith("_node.py") or rel.parts[0] == "ros"


def _core_files() -> list[Path]:
    files = []
    for pkg in PACKAGES:
        pkg_dir = ROOT / "packages" / pkg / pkg
        files += [p for p in sorted(pkg_dir.rglob("*.py")) if not _is_ros_file(p, pkg_dir)]
    return files


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def test_there_are_core_files() -> None:
    assert len(_core_files()) >= 10


@pytest.mark.parametrize("path", _core_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_core_module_imports_no_ros(path: Path) -> None:
    bad = {
        name for name in _imports(path)
        if name not in ALLOWED and name not in sys.stdlib_module_names
    }
    assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)} (cores: numpy/scipy/numba/stdlib only)"


def _package_files() -> list[Path]:
    return [p for p in sorted((ROOT / "packages").rglob("*.py")) if "test" not in p.parts]


@pytest.mark.parametrize("path", _package_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_nothing_under_packages_imports_the_cli_package(path: Path) -> None:
    """Arrows point down: tools (entry_sim) -> node packages -> shared interface -> cores."""
    assert "entry_sim" not in _imports(path), f"{path.relative_to(ROOT)} imports entry_sim (the CLI's tools)"


def test_the_mission_package_imports_no_ros() -> None:
    files = sorted((ROOT / "packages" / "entry_mission" / "entry_mission").rglob("*.py"))
    assert files
    allowed = {"numpy", "scipy", "pydantic", "yaml", "entry_mission", *PACKAGES}
    for path in files:
        bad = {n for n in _imports(path) if n not in allowed and n not in sys.stdlib_module_names}
        assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}"
