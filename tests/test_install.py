"""The package under test is the installed wheel, complete and importable on its own."""

from __future__ import annotations

import subprocess
import sys
try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11: the backport (tomli, in the test extra)
    import tomli as tomllib
from pathlib import Path

import quadgait


def test_imported_from_the_installed_wheel_not_the_source_tree(repo: Path) -> None:
    installed = Path(quadgait.__file__).resolve()
    assert Path(sys.prefix).resolve() in installed.parents, (installed, sys.prefix)
    assert (repo / "python") not in installed.parents, installed


def test_wheel_ships_the_typing_files_and_the_extension() -> None:
    pkg = Path(quadgait.__file__).parent
    assert (pkg / "py.typed").is_file()
    assert (pkg / "_core.pyi").is_file()
    assert (pkg / "plot.py").is_file()
    assert any(p.name.startswith("_core.") and p.suffix in (".so", ".pyd") for p in pkg.iterdir())


def test_all_names_exist_and_version_matches_the_workspace(repo: Path) -> None:
    for name in quadgait.__all__:
        assert getattr(quadgait, name) is not None, name
    cargo = tomllib.loads((repo / "Cargo.toml").read_text())
    assert quadgait.__version__ == cargo["workspace"]["package"]["version"]


def test_import_does_not_need_matplotlib_or_pandas() -> None:
    code = (
        "import sys, quadgait, quadgait.plot\n"
        "sim = quadgait.Simulator()\n"
        "sim.run(0.1)\n"
        "assert 'matplotlib' not in sys.modules, 'matplotlib imported eagerly'\n"
        "assert 'pandas' not in sys.modules, 'pandas imported eagerly'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_plot_is_reachable_as_an_attribute() -> None:
    assert quadgait.plot.hip_angles is not None
