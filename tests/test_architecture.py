"""The layers: import-linter's contracts hold, and the import graph (imports inside functions included)
has no cycle."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_import_contracts_hold():
    exe = shutil.which("lint-imports")
    if exe is None:
        pytest.skip("import-linter is not installed (it is in the test extra)")
    p = subprocess.run([exe], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-2000:]
    assert "0 broken" in p.stdout


def test_import_graph_has_no_cycle():
    grimp = pytest.importorskip("grimp")
    sys.path.insert(0, str(ROOT / "tools"))
    from import_graph import cycles

    assert cycles(grimp) == []


def test_the_version_has_one_source():
    """ridegym.__version__ (and so every report's provenance) is pyproject.toml's version, as installed."""
    import tomllib

    import ridegym

    with open(Path(__file__).resolve().parent.parent / "pyproject.toml", "rb") as f:
        assert ridegym.__version__ == tomllib.load(f)["project"]["version"]
