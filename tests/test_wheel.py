"""The wheel holds exactly the package's files: the root's own modules, every module of the three
subpackages, the report template, and nothing else of the repository (tests, CI, a scratch script
left at the root)."""
from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
ROOT_MODULES = {"__init__.py", "__main__.py", "errors.py", "paper.py", "paths.py"}  # the package's own modules at the root
SUBPACKAGES = ("derive", "numerics", "reports")


def tracked(pattern: str) -> set[str]:
    """Files of the working tree matching ``pattern`` that git tracks or would (not ignored),
    relative to the root."""
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "--", pattern], cwd=ROOT, capture_output=True, text=True, check=True)
    return set(out.stdout.split())


@pytest.mark.slow  # builds the wheel in an isolated environment: ~20 s
def test_wheel_holds_exactly_the_package(tmp_path):
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: the package's files are read from git")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(tmp_path), str(ROOT)],
                   check=True, capture_output=True)
    (wheel,) = tmp_path.glob("nanoptera-*.whl")
    names = {n for n in zipfile.ZipFile(wheel).namelist() if ".dist-info/" not in n}
    expected = {f"nanoptera/{m}" for m in ROOT_MODULES}
    for package in SUBPACKAGES:
        expected |= {f"nanoptera/{p}" for p in tracked(f"{package}/*.py")}
    expected |= {f"nanoptera/{p}" for p in tracked("reports/templates/*.tex")}
    assert names == expected
