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


def test_the_size_tool_finds_what_is_over_its_limits(tmp_path, monkeypatch):
    """tools/code_size.py (issue 24's limits): a module, a function and a signature over their limits are each
    found, keyword-only parameters and ``self`` are free, and ``--check`` fails on them."""
    sys.path.insert(0, str(ROOT / "tools"))
    import code_size

    pkg = tmp_path / "pkg"
    pkg.mkdir()
    body = "\n".join(f"    x{i} = {i}" for i in range(code_size.MAX_FUNCTION_LINES))
    wide = ", ".join(f"a{i}" for i in range(code_size.MAX_POSITIONAL + 1))
    free = ", ".join(f"a{i}" for i in range(code_size.MAX_POSITIONAL)) + ", *, " + ", ".join(
        f"k{i}" for i in range(5))
    (pkg / "m.py").write_text(f"def long():\n{body}\n\n\ndef wide({wide}):\n    pass\n\n\n"
                              f"class C:\n    def fine(self, {free}):\n        pass\n"
                              + "\n" * code_size.MAX_MODULE_LINES)
    monkeypatch.setattr(code_size, "ROOT", str(tmp_path))
    m = code_size.measure(str(pkg / "m.py"))
    sizes = {f["name"]: f for f in m["functions"]}
    assert sizes["long"]["lines"] == code_size.MAX_FUNCTION_LINES + 1
    assert sizes["wide"]["positional"] == code_size.MAX_POSITIONAL + 1
    assert sizes["C.fine"]["positional"] == code_size.MAX_POSITIONAL
    assert m["lines"] > code_size.MAX_MODULE_LINES
    assert code_size.main(["--check", "pkg"]) == 1
    assert code_size.main(["pkg"]) == 0


def test_the_code_meets_its_size_limits(capsys):
    """Issue 24's limits hold on ridegym, agents and uq (600-line modules, 80-line functions, 10 positional
    parameters), the exemptions named with their reasons; and an exempt name that no longer exists is not
    silently kept (a stale exemption would hide a new item under its name)."""
    sys.path.insert(0, str(ROOT / "tools"))
    import code_size

    assert code_size.main(["--check"]) == 0, capsys.readouterr().out
    out = capsys.readouterr().out
    for rel in code_size.EXEMPT_MODULES:
        assert (ROOT / rel).is_file() and f"exempt from the module limit: {rel}" in out
    for name in code_size.EXEMPT_SIGNATURES:
        rel, fn = name.split(":")
        assert f"def {fn}(" in (ROOT / rel).read_text()


def test_the_0_7_module_names_still_import_the_same_objects():
    """Issue 24 moved agents/ into domain packages; 0.7's module paths re-export the public names of their new
    homes, the very same objects (a user's ``from agents.controllers import LQG`` keeps working)."""
    import importlib

    moved = {"controllers": "agents.control", "evaluation": "agents.seats.rollout", "tuning": "agents.seats.tuning",
             "config": "agents.rl.config", "algorithms": "agents.rl.algorithms", "residual": "agents.rl.residual",
             "policy": "agents.rl.policy", "vec_env": "agents.training.envs",
             "validation": "agents.training.validation", "scoring": "agents.studies.uncertainty",
             "service": "agents.studies.service", "design": "agents.studies.design",
             "benchmark": "agents.studies.benchmark", "seats": "agents.seats.catalogue",
             "training": "agents.training.loop"}
    for old, new in moved.items():
        shim, home = importlib.import_module(f"agents.{old}"), importlib.import_module(new)
        names = [n for n in getattr(shim, "__all__", ()) if hasattr(home, n)]
        assert names, old
        for n in names:
            assert getattr(shim, n) is getattr(home, n), (old, n)
    from agents.controllers import LQG, MPC, make_controller
    from agents.training import TrainConfig, train

    assert LQG.__module__ == "agents.control.lq" and MPC.__module__ == "agents.control.mpc"
    assert callable(make_controller) and callable(train) and TrainConfig.__module__ == "agents.rl.config"
