"""The stubs hold: stubtest finds them equal to the extension, the package is clean under
``mypy --strict``, and typed keywords make a misspelt parameter a type error."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
pytest.importorskip("mypy")


def mypy(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mypy", "--no-incremental", *args],
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_stubtest_finds_the_stubs_equal_to_the_extension() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "quadgait._core"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stdout[-6000:] + out.stderr[-2000:]


def test_the_package_is_clean_under_mypy_strict() -> None:
    out = mypy("--strict", "-p", "quadgait")
    assert out.returncode == 0, out.stdout[-6000:] + out.stderr[-2000:]


def test_user_code_type_checks_and_mistakes_do_not() -> None:
    good = mypy("--strict", str(HERE / "typing" / "good.py"))
    assert good.returncode == 0, good.stdout
    bad_file = HERE / "typing" / "bad.py"
    bad = mypy("--strict", str(bad_file))
    marked = {
        i + 1 for i, line in enumerate(bad_file.read_text().splitlines()) if "# E:" in line
    }
    flagged = {
        int(m.group(1))
        for m in re.finditer(r"bad\.py:(\d+): error:", bad.stdout)
    }
    assert marked and flagged == marked, bad.stdout
    assert 'Unexpected keyword argument "mas" for "Params"; did you mean "mass"?' in bad.stdout
