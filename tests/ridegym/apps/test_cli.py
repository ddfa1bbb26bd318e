"""The command line: JSON output and one-line errors."""

import json
import os
import subprocess
import sys

import pytest

from agents import rollout
from ridegym.apps import cli
from ridegym.simulation import simulate


def test_simulate_json(capsys):
    assert cli.main(["simulate", "--road", "B", "--duration", "12", "--window", "4", "12", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"ride_index", "components", "comfort"}
    api = simulate(road="B", duration_s=12.0, window_s=(4.0, 12.0))  # the CLI reports the API's numbers
    assert out["ride_index"] == pytest.approx(float(api.ride_index[0]), rel=1e-12)
    assert out["components"] == pytest.approx({k: float(v[0]) for k, v in api.components.items()}, rel=1e-12)
    assert out["comfort"] == api.comfort[0]


def test_simulate_set_and_plot(tmp_path, capsys):
    png = tmp_path / "run.png"
    assert cli.main(["simulate", "--road", "flat", "--duration", "3", "--window", "1", "3",
                     "--set", "k1=70000", "--plot", str(png)]) == 0
    assert png.stat().st_size > 10_000
    assert "overall" in capsys.readouterr().out


def test_human_json(capsys):
    assert cli.main(["human", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["natural_frequencies_hz"]) == 5


@pytest.mark.parametrize("argv,match", [
    (["simulate", "--road", "Z"], "road class 'Z'"),
    (["simulate", "--speed", "0"], "speed_kmh"),
    (["simulate", "--set", "k1=abc"], "not a number"),
    (["simulate", "--set", "nope=1"], "unknown parameter 'nope'"),
    (["simulate", "--duration", "20", "--window", "5", "50"], "shorter than the analysis window"),
    (["report", "--roads", "CZ", "--out", "/tmp/ridegym-never"], "roads ['Z']"),
    (["report", "--seats", "rigid,magic", "--out", "/tmp/ridegym-never"], "seat 'magic'"),
    (["report", "--cov", "-1", "--out", "/tmp/ridegym-never"], "cov=-1"),
    (["train", "--config", "/nonexistent.toml", "--out", "/tmp/ridegym-never"], "does not exist"),
    (["train", "--timesteps", "0", "--out", "/tmp/ridegym-never"], "timesteps=0"),
    (["bound", "--stroke-fraction", "2"], "stroke_fraction=2"),
    (["vehicle", "--preset", "bus"], "invalid choice: 'bus'"),
])
def test_bad_input_is_one_line_and_nonzero(argv, match):
    p = subprocess.run([sys.executable, "-m", "ridegym.apps.cli", *argv], capture_output=True, text=True)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and match in lines[0] and "Traceback" not in p.stderr


def test_rollout_cli_json(capsys):
    assert cli.main(["rollout", "--controller", "skyhook", "--episodes", "2", "--duration", "8",
                     "--window-start", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    api = rollout("ridegym/ActiveSeat-v0", "skyhook", episodes=2, seed=0, window_s=(2.0, None),
                  env_kwargs=dict(road="C", speed_kmh=60.0, duration_s=8.0, randomize=False))
    assert out["ride_index"] == pytest.approx(api["ride_index"], rel=1e-12)


def test_uq_cli_json_and_errors(capsys):
    assert cli.main(["uq", "--method", "gpc", "--uncertain", "k1", "--duration", "8", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"mean", "std", "n_runs", "wall_time_s", "sobol_first", "sobol_total", "loo_error"} <= set(out)
    assert cli.main(["uq", "--method", "mcs", "--samples", "20", "--duration", "8", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["ci_mean"]) == 2 and len(out["ci_std"]) == 2
    assert cli.main(["uq", "--uncertain", "k99"]) == 2
    assert cli.main(["uq", "--cov", "0"]) == 2
    assert cli.main(["uq", "--order", "0"]) == 2
    assert cli.main(["uq", "--method", "mcs", "--samples", "1"]) == 2
    assert "error" in capsys.readouterr().err


def test_bound_cli_writes_the_force_history_and_its_replay(capsys, tmp_path):
    path = tmp_path / "force.csv"
    assert cli.main(["bound", "--road", "B", "--duration", "4", "--window", "1", "4", "--json", "--out",
                     str(path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["converged"] and out["replayed_end_stop_hits"] == 0
    assert out["replayed_ride_index"] == pytest.approx(out["ride_index"], rel=0.03)
    rows = path.read_text().splitlines()
    assert rows[0] == "t_s,force_n,travel_m" and len(rows) == 401


def test_every_option_has_help_and_the_version_is_printed(capsys):
    """``ridegym --version`` prints the installed version; every option of every command says what it does."""
    import argparse

    import ridegym

    parser = cli.build_parser()
    missing = []
    for action in parser._actions:
        subs = action.choices.items() if isinstance(action, argparse._SubParsersAction) else []
        for name, sub in subs:
            missing += [(name, a.option_strings) for a in sub._actions
                        if a.help is None and not isinstance(a, argparse._HelpAction)]
    assert missing == []
    with pytest.raises(SystemExit) as e:
        cli.main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out.strip() == f"ridegym {ridegym.__version__}"


def test_no_command_writes_into_the_repository_or_the_package_by_default(tmp_path):
    """A user's command writes where the user says (or the current folder), never into the installed package or
    the repository's tracked files: every output option's default is None or a bare file name; the plant example
    and a simulation with a plot, run from another folder, leave ``git status`` as it was (regenerating shipped
    data takes an explicit ``--shipped`` or ``--out``)."""
    import os
    from pathlib import Path

    root = Path(__file__).resolve().parents[3]
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for command, dests in cli.OUTPUTS.items():
        for action in sub.choices[command]._actions:
            if action.dest in dests and action.default is not None:
                assert os.sep not in str(action.default), (command, action.dest, action.default)

    def status():
        return subprocess.run(["git", "status", "--porcelain"], cwd=root, capture_output=True, text=True).stdout

    if not (root / ".git").exists():
        pytest.skip("not a git checkout")
    before = status()
    for argv in ([sys.executable, str(root / "examples" / "plant.py")],
                 [sys.executable, "-m", "ridegym.apps.cli", "simulate", "--duration", "2", "--plot", "run.png"]):
        subprocess.run(argv, cwd=tmp_path, check=True, capture_output=True, timeout=300)
    assert status() == before
    assert {"apparent_mass.png", "floor_psd_sedan.png", "run.png"} <= {p.name for p in tmp_path.iterdir()}


def test_every_command_and_script_speaks_in_a_log_at_least_every_10_s(capsys, monkeypatch):
    """Issue 29: every ``ridegym`` command runs in a heartbeat (a command silent past HEARTBEAT_S prints "still
    running"), and every script the docs name that runs longer than a few seconds (examples/, benchmarks/, the
    tuning and bound tools) runs its main in one."""
    import glob
    import time

    from ridegym import progress
    from ridegym.apps import cli

    monkeypatch.setattr(progress, "HEARTBEAT_S", 0.4)

    def slow(args):
        time.sleep(1.3)
        return 0

    monkeypatch.setattr(cli, "cmd_vehicle", slow)
    assert cli.main(["vehicle"]) == 0
    assert "ridegym vehicle: still running" in capsys.readouterr().err
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    scripts = sorted(glob.glob(os.path.join(root, "examples", "*.py")) + glob.glob(os.path.join(root, "benchmarks",
                     "*.py")) + [os.path.join(root, "tools", f) for f in ("tune_classic_seats.py", "solve_bounds.py")])
    assert len(scripts) >= 18
    for path in scripts:
        with open(path) as f:
            src = f.read()
        assert 'if __name__ == "__main__":\n    with heartbeat(' in src, path


def test_a_job_in_a_log_never_stays_silent_for_long(capsys):
    """In a log (stderr not a terminal) a job's :class:`ridegym.progress.Progress` (the report's) prints a line per
    stage with the time left, and a "still working" line naming the stage whenever one runs longer than its
    heartbeat without a line; a :func:`ridegym.progress.heartbeat` stays quiet while the job prints, speaks when
    it does not, and gives the streams back."""
    import sys
    import time

    from ridegym.progress import Progress, heartbeat

    with Progress("report", 2, True, heartbeat_s=0.5) as bar:
        bar.start("the rigid seat")
        time.sleep(2.2)
        bar.tick("first")
    err = capsys.readouterr().err
    assert "still working on stage 1 (the rigid seat)" in err and "[1/2] first done" in err and "left)" in err
    out, before = sys.stdout, sys.stderr
    with heartbeat("job", 0.6):
        for _ in range(8):
            print("working", flush=True)
            time.sleep(0.2)
    assert "still running" not in capsys.readouterr().err
    with heartbeat("job", 0.5):
        time.sleep(1.4)
    assert "job: still running" in capsys.readouterr().err
    with heartbeat("outer", 0.5):  # an inner heartbeat speaks for both: no doubled lines
        with heartbeat("inner", 0.5):
            time.sleep(1.6)
    err = capsys.readouterr().err
    assert "inner: still running" in err and "outer" not in err
    assert sys.stdout is out and sys.stderr is before
    with pytest.raises(ValueError, match="every_s=0"):
        with heartbeat("job", 0):
            pass
