"""The ``ridegym`` command line.

Units at this edge: speed in km/h, everything else SI (m, s, N, N/m, N s/m).
Errors are printed as one line on stderr with exit status 2, no traceback.
"""
# ruff: noqa: E402  (the project's imports follow the start's Ctrl-C handler: they are the slow part of a start)

from __future__ import annotations

import argparse
import faulthandler
import os
import signal
import sys
import threading
import warnings


def _interrupted_while_starting(signum: int, frame: object) -> None:
    """Ctrl-C before :func:`main` runs: the imports below take seconds (torch, scipy), and there is nothing to
    keep yet; one line and exit 130, as an interrupted command ends, not an import's traceback."""
    sys.stderr.write("ridegym: interrupted\n")
    sys.stderr.flush()
    os._exit(130)


if (__name__ == "__main__" or os.path.basename(sys.argv[0] or "") == "ridegym") \
        and threading.current_thread() is threading.main_thread():
    signal.signal(signal.SIGINT, _interrupted_while_starting)

from agents.rl.config import ALGOS
from agents.seats.catalogue import ACTIVE_REFERENCES

from .. import comfort, human
from .. import vehicle as vehicle_mod
from ..envs import ENV_IDS
from ..files import check_output
from ..plant import COUPLINGS
from ..progress import heartbeat
from ..seat import SEAT_KINDS
from ..simulation import HUMAN_MODELS
from .commands import (
    cmd_benchmark,
    cmd_bound,
    cmd_design,
    cmd_human,
    cmd_report,
    cmd_reproduce,
    cmd_rollout,
    cmd_simulate,
    cmd_train,
    cmd_uq,
    cmd_vehicle,
)
from .report import DEFAULT_SEATS, MODEL_SEATS


def _add_run_arguments(p, road_help: str) -> None:
    """The arguments that name one run (road, seed, speed, duration, window, vehicle, human preset)."""
    p.add_argument("--road", default="C", help=road_help)
    p.add_argument("--seed", type=int, default=0, help="road seed")
    p.add_argument("--speed", type=float, default=60.0, help="speed in km/h (default 60)")
    p.add_argument("--duration", type=float, default=50.0, help="simulated time in s (default 50)")
    p.add_argument("--window", type=float, nargs=2, default=None, metavar=("START", "END"),
                   help="analysis window in s (default: from 5 s, or a tenth of the run if less, to its end)")
    p.add_argument("--vehicle", default="sedan", choices=tuple(vehicle_mod.PRESETS), help="vehicle preset")
    p.add_argument("--human-preset", default="bae-kang", choices=human.HUMAN_PRESETS,
                   help="occupant parameter set (default bae-kang, the seed paper's; ridegym.human.HUMAN_PRESETS)")


def _add_simulate(sub) -> None:
    s = sub.add_parser("simulate", help="simulate the coupled model and print its BS 6841 ride index")
    _add_run_arguments(s, "ISO 8608 class A-H, 'flat', 'bump', 'pothole' or a CSV file of x,z in m")
    s.add_argument("--seat", default="rigid", choices=SEAT_KINDS, help="seat kind (default rigid)")
    s.add_argument("--human", default="nonlinear", choices=HUMAN_MODELS,
                   help="occupant model: the nonlinear 5-DOF human or its linearisation (default nonlinear)")
    s.add_argument("--coupling", default="full", choices=COUPLINGS,
                   help="occupant-seat coupling: full (the occupant loads the seat) or partial (default full)")
    s.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="override a parameter in SI units (k1=70000, seat.damping=800, vehicle.body_mass=1700)")
    s.add_argument("--combine", default="rss", choices=("rss", "sum"),
                   help="overall ride value: root-sum-of-squares (BS 6841) or sum (seed paper)")
    s.add_argument("--dt", type=float, default=1e-3, help="output step in s (default 0.001)")
    s.add_argument("--ride-components", default="paper", choices=tuple(comfort.RIDE_COMPONENTS),
                   help="the seed's five components, or with BS 6841's seat pitch")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--plot", metavar="FILE.png", help="write a time-history figure")
    s.set_defaults(func=cmd_simulate)


def _add_bound(sub) -> None:
    b = sub.add_parser("bound", help="the clairvoyant limit of one run: the best force any active seat could apply")
    _add_run_arguments(b, "ISO 8608 class A-H")
    b.add_argument("--stroke-fraction", type=float, default=0.95, help="travel limit, fraction of the stroke")
    b.add_argument("--out", metavar="FILE.csv", help="write the force history (t_s, force_n, travel_m)")
    b.add_argument("--json", action="store_true", help="print the bound's summary as one JSON object")
    b.set_defaults(func=cmd_bound)


def _add_human(sub) -> None:
    v = sub.add_parser("vehicle", help="modes of a vehicle preset (bounce, pitch, wheel hop)")
    v.add_argument("--preset", default="sedan", choices=tuple(vehicle_mod.PRESETS),
                   help="vehicle preset (default sedan)")
    v.add_argument("--json", action="store_true", help='print {"modes": [{"name", "frequency_hz", ...}]}')
    v.set_defaults(func=cmd_vehicle)

    h = sub.add_parser("human", help="posture, static preloads, modes and apparent mass of the seated human")
    h.add_argument("--preset", default="bae-kang", choices=human.HUMAN_PRESETS,
                   help="occupant parameter set (default bae-kang, the seed paper's)")
    h.add_argument("--body-mass", type=float, help="scale the human to this body mass, kg")
    h.add_argument("--stature", type=float, help="scale the human to this stature, m")
    h.add_argument("--set", action="append", metavar="NAME=VALUE", help="override a human parameter (SI)")
    h.add_argument("--json", action="store_true", help="print the posture, static forces, modes and apparent-mass peak as one JSON object")
    h.set_defaults(func=cmd_human)


def _add_rollout(sub) -> None:
    r = sub.add_parser("rollout", help="run a seat controller in the environment and report its ride index")
    r.add_argument("--env", default="ridegym/ActiveSeat-v0", choices=ENV_IDS,
                   help="environment id (default ridegym/ActiveSeat-v0)")
    r.add_argument("--controller", default="passive",
                   help="passive, skyhook, groundhook, hybrid, lqg, lqr, rl, or a policy folder / SB3 zip")
    r.add_argument("--trust-policy", action="store_true",
                   help="allow a policy that needs unpickling (legacy vecnormalize.pkl): only for files you trust")
    r.add_argument("--gain", action="append", metavar="NAME=VALUE",
                   help="controller parameter, e.g. c_sky=1400 or q_travel=1000")
    r.add_argument("--road", default="C", help="ISO 8608 class A-H or flat (default C)")
    r.add_argument("--speed", type=float, default=60.0, help="km/h")
    r.add_argument("--duration", type=float, default=50.0, help="episode length, s")
    r.add_argument("--window", type=float, nargs=2, default=None, metavar=("START", "END"),
                   help="analysis window in s, END the episode's end (default: from 5 s, or a tenth of the run if "
                        "less, to its end)")
    r.add_argument("--window-start", type=float, default=None,
                   help="the window's start in s, to the episode's end (the short form of --window)")
    r.add_argument("--episodes", type=int, default=5, help="episodes, run as one batch (default 5)")
    r.add_argument("--seed", type=int, default=0, help="seed of the first episode (episode i: seed + i)")
    r.add_argument("--human", default="nonlinear", choices=HUMAN_MODELS, help="occupant model (default nonlinear)")
    r.add_argument("--vehicle", default="sedan", choices=tuple(vehicle_mod.PRESETS), help="vehicle preset")
    r.add_argument("--randomize", action="store_true", help="draw the human's stiffness and damping at 5 %%")
    r.add_argument("--json", action="store_true", help="print the per-episode results as one JSON object")
    r.set_defaults(func=cmd_rollout)


def _add_uq(sub) -> None:
    u = sub.add_parser("uq", help="mean and standard deviation of the ride index under parameter uncertainty")
    u.add_argument("--method", default="gpc", choices=("gpc", "mcs", "qmc"),
                   help="polynomial chaos, Monte Carlo or quasi-Monte Carlo (default gpc)")
    u.add_argument("--uncertain", default="k1",
                   help="comma-separated parameter names (k1,k3,c1,...; body_mass in kg)")
    u.add_argument("--cov", type=float, default=0.05, help="coefficient of variation (sigma / mean)")
    u.add_argument("--dist", default="normal", choices=("normal", "uniform"),
                   help="distribution of the uncertain parameters (default normal)")
    u.add_argument("--order", type=int, default=2, help="gPC order p")
    u.add_argument("--grid", default="collocation", choices=("collocation", "sparse", "regression"),
                   help="gPC nodes: tensor Gauss collocation, a sparse grid or least-squares regression "
                        "(default collocation)")
    u.add_argument("--oversampling", type=float, default=2.0, help="regression runs per term")
    u.add_argument("--samples", type=int, default=500, help="Monte Carlo runs")
    u.add_argument("--road", default="C", help="ISO 8608 class A-H or flat (default C)")
    u.add_argument("--speed", type=float, default=60.0, help="km/h")
    u.add_argument("--duration", type=float, default=50.0, help="s")
    u.add_argument("--window", type=float, nargs=2, default=None, metavar=("START", "END"),
                   help="analysis window in s (default: from 5 s, or a tenth of the run if less, to its end; "
                        "with --controller END is the run's end)")
    u.add_argument("--seat", default="rigid", choices=("rigid", "passive"),
                   help="seat kind without --controller (default rigid)")
    u.add_argument("--vehicle", default="sedan", choices=tuple(vehicle_mod.PRESETS), help="vehicle preset")
    u.add_argument("--controller", help="run a controlled active seat in closed loop: a controller name or policy")
    u.add_argument("--trust-policy", action="store_true",
                   help="allow a policy that needs unpickling (legacy vecnormalize.pkl): only for files you trust")
    u.add_argument("--seed", type=int, default=0, help="road seed (and Monte Carlo seed)")
    u.add_argument("--batch-size", type=int, default=None, help="runs per batched simulation (default: all)")
    u.add_argument("--checkpoint", metavar="FILE.npz", help="keep finished batches here and resume from them")
    u.add_argument("--json", action="store_true", help="print the statistics as one JSON object")
    u.set_defaults(func=cmd_uq)


def _add_train(sub) -> None:
    t = sub.add_parser("train", help="train a seat controller with stable-baselines3 (domain randomisation on)")
    t.add_argument("--algo", choices=ALGOS, help="algorithm (default: ppo, or the config's)")
    t.add_argument("--config", metavar="FILE.toml", help="training configuration (default agents/configs/ALGO.toml)")
    t.add_argument("--env", choices=ENV_IDS, help="environment id (default: the config's)")
    t.add_argument("--timesteps", type=int, help="total environment steps")
    t.add_argument("--n-envs", type=int, help="batched environment copies")
    t.add_argument("--seed", type=int, help="training seed (default: the config's)")
    t.add_argument("--out", required=True, metavar="DIR", help="run folder (models, config.toml, tb/, checkpoints/)")
    t.add_argument("--resume", action="store_true", help="continue from the newest checkpoint in --out")
    t.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    t.set_defaults(func=cmd_train)


def _add_benchmark(sub) -> None:
    b = sub.add_parser("benchmark", help="train (or load) N seeds of a recipe and score them against the classic "
                                         "seats on held-out conditions (IQM and bootstrap CI, rliable)")
    b.add_argument("--out", required=True, metavar="DIR", help="benchmark folder (seed_K/ runs, benchmark.json)")
    b.add_argument("--config", metavar="FILE.toml", help="training recipe (default agents/configs/ppo.toml)")
    b.add_argument("--seeds", default="0,1,2", help="training seeds (default 0,1,2)")
    b.add_argument("--timesteps", type=int, help="override the recipe's total environment steps")
    b.add_argument("--no-train", action="store_true", help="score only the --policy folders")
    b.add_argument("--seats", default=",".join(ACTIVE_REFERENCES),
                   help="classic and model-based seats to compare (the passive seat is always there; default all: "
                        f"{','.join(ACTIVE_REFERENCES)})")
    b.add_argument("--policy", action="append", metavar="PATH", help="also score this policy folder")
    b.add_argument("--conditions", choices=("held-out", "mismatch"), default="held-out",
                   help="held-out (the default: roads x speeds x occupants) or mismatch (the same roads, each with "
                        "one model mismatch: an occupant the seat does not weigh, a slower actuator, noisier "
                        "sensors; agents.studies.mismatch; --speeds default 50,100)")
    b.add_argument("--mismatch", default="occupant,actuator,noise", help="with --conditions mismatch: the kinds "
                                                                        "(default all three)")
    b.add_argument("--roads", default="ABCDE", help="held-out road classes (default ABCDE)")
    b.add_argument("--speeds", help="speeds, km/h (default 40,80,110; 50,100 with --conditions mismatch)")
    b.add_argument("--masses", default="55,77.5,100", help="occupant body masses, kg (default 55,77.5,100)")
    b.add_argument("--duration", type=float, default=30.0, help="s per run (default 30; scored from 5 s)")
    b.add_argument("--reps", type=int, default=2000, help="bootstrap resamples (default 2000)")
    b.add_argument("--workers", type=int, help="local worker processes (default: run here)")
    b.add_argument("--executor", choices=("local", "dask"), default="local",
                   help="where the bounds, seats and training seeds run: local (here, or on --workers processes; "
                        "the default) or dask (the cluster at --scheduler)")
    b.add_argument("--scheduler", metavar="ADDRESS", help="the Dask scheduler for --executor dask, e.g. "
                                                         "tcp://10.0.0.5:8786; start its workers with --nthreads 1, "
                                                         "on a file system shared with --out")
    b.add_argument("--json", action="store_true", help="print the verdict as one JSON object")
    b.set_defaults(func=cmd_benchmark)


def _add_service_arguments(p, quick: bool = True) -> None:
    p.add_argument("--mass-range", metavar="LO,HI", help="occupant body mass, kg, uniform (default 55,100)")
    p.add_argument("--speed-range", metavar="LO,HI", help="speed, km/h, uniform (default 40,80)")
    p.add_argument("--road-seeds", metavar="S1,S2,...", help="road realisations, the outer sample (default 0,1,2)")
    p.add_argument("--cov", type=float, help="sigma / mean of the 12 stiffness and damping values (default 0.05)")
    p.add_argument("--order", type=int, help="gPC order (default 2" + ("; 1 with --quick)" if quick else ")"))


def _add_report(sub) -> None:
    rep = sub.add_parser("report", help="robust-seat evaluation report: seats compared under the uncertainty of "
                                        "service")
    rep.add_argument("--out", default="seat-report", help="report folder (default seat-report)")
    rep.add_argument("--seats", default=",".join(DEFAULT_SEATS),
                     help=f"comma-separated: {', '.join(DEFAULT_SEATS)} (rl: the shipped policy); also "
                          f"{', '.join(MODEL_SEATS)} (the model-based seats, minutes each)")
    rep.add_argument("--policy", action="append", metavar="PATH",
                     help="also a trained policy (run folder or model.zip), scored and checked like the shipped one")
    rep.add_argument("--label", action="append", metavar="NAME",
                     help="the name of each --policy in the report, in order (default: the name in its "
                          "TRAINED.json, else its folder's)")
    rep.add_argument("--trust-policy", action="store_true",
                     help="allow user policies that need unpickling (legacy vecnormalize.pkl): only for files you trust")
    rep.add_argument("--roads", default="ABCDE", help="ISO 8608 classes (default ABCDE)")
    rep.add_argument("--focus-road", default="C", help="road of the headline table and the checks (the robust design runs on its own road, D)")
    rep.add_argument("--speed", type=float, default=60.0, help="km/h, the nominal condition (bound, figures)")
    rep.add_argument("--vehicle", default="sedan", choices=tuple(vehicle_mod.PRESETS),
                     help="vehicle preset (the RL policy was trained on the sedan)")
    _add_service_arguments(rep)
    rep.add_argument("--duration", type=float, help="s per run (default 30; 10 with --quick)")
    rep.add_argument("--seed", type=int, default=0, help="road seed of the nominal condition")
    rep.add_argument("--tuning-seeds", metavar="S1,S2,...",
                     help="tune the classic seats on these road seeds of the focus road (default: the shipped "
                          "gains, tuned over the operating range on the sedan; --seed's road for other vehicles)")
    rep.add_argument("--no-design", action="store_true", help="leave out the passive seat's robust design")
    rep.add_argument("--calibrate", action="store_true",
                     help="also time a 500 x 50 s simulate batch (outside the report's wall time): the machine's speed")
    rep.add_argument("--quick", action="store_true", help="order 1, 2 road seeds, 10 s runs: a smoke test in seconds")
    rep.add_argument("--workers", type=int, default=1,
                     help="run the seats' service studies on this many local processes, the cores shared out "
                          "between them (default 1: here, one after the other; the numbers are the same)")
    rep.add_argument("--human", default=human.HUMAN_PRESETS[0], choices=human.HUMAN_PRESETS,
                     help="the occupant model (default bae-kang, the seed paper's); another also runs the seats "
                          "under the paper's human and ranks them under both")
    rep.set_defaults(func=cmd_report)


def _add_design(sub) -> None:
    d = sub.add_parser("design", help="robust seat design: the passive seat's spring and damper, the skyhook's and "
                                      "the LQG's gain, minimising mean + 3 sigma under the uncertainty of service")
    d.add_argument("--seats", default="passive,skyhook,lqg",
                   help="comma-separated: passive, skyhook, lqg, mpc, mpc_preview (the MPCs' travel weight)")
    d.add_argument("--road", help="ISO 8608 class (default: each seat's, agents.studies.design.DESIGN_ROADS: D for the "
                                  "passive seat, where its stroke binds; C for the skyhook and the LQG; E for the "
                                  "MPCs)")
    d.add_argument("--out", default="robust_designs.json",
                   help="design file (default robust_designs.json in the current folder; the report reads the "
                        "shipped agents/configs/robust_designs.json, which only an explicit --out replaces)")
    d.add_argument("--p-endstop", type=float, default=0.01, help="bound on the probability of an end-stop contact")
    d.add_argument("--duration", type=float, help="s per run (default 30)")
    d.add_argument("--grid", type=int, default=4, help="the passive seat's starting grid, designs a side (default 4)")
    d.add_argument("--evaluations", type=int, default=20,
                   help="optimiser evaluations after the grid (default 20; the gains' search takes at most 8)")
    _add_service_arguments(d, quick=False)
    d.set_defaults(func=cmd_design)


def _add_reproduce(sub) -> None:
    rp = sub.add_parser("reproduce", help="the seed paper's studies on our model: a report folder")
    rp.add_argument("--out", default="reproduce-report", help="report folder")
    rp.add_argument("--quick", action="store_true", help="small Monte Carlo and map grids")
    rp.set_defaults(func=cmd_reproduce)


class _Parser(argparse.ArgumentParser):
    """argparse with its errors as one line (``ridegym: error: ...``, exit status 2), like every other error."""

    def error(self, message):
        self.exit(2, f"ridegym: error: {self.prog}: {' '.join(message.split())} (see {self.prog.split()[0]} -h)\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="ridegym", description=__doc__.splitlines()[0])
    from ridegym import __version__

    p.add_argument("--version", action="version", version=f"ridegym {__version__}", help="print the version and exit")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for add in (_add_simulate, _add_human, _add_rollout, _add_uq, _add_train, _add_benchmark, _add_report,
                _add_design, _add_reproduce, _add_bound):
        add(sub)
    return p


class Terminated(BaseException):
    """SIGTERM, raised where the process is so that every ``finally`` runs (worker pools shut down)."""


def _on_sigterm(signum, frame):
    raise Terminated()


def _one_line(e: BaseException) -> str:
    return " ".join(str(e).split()) or type(e).__name__


OUTPUTS: dict[str, dict[str, bool]] = {
    "simulate": {"plot": False}, "bound": {"out": False}, "uq": {"checkpoint": False}, "train": {"out": True},
    "benchmark": {"out": True}, "report": {"out": True}, "design": {"out": False}, "reproduce": {"out": True},
}
"""Each command's output arguments (dest -> is a folder), checked by :func:`ridegym.files.check_output` before
the command starts: a target that cannot be written fails in the first second, not after the compute."""


def _signal_cause(e: BaseException) -> type | None:
    """KeyboardInterrupt or Terminated if one of them caused ``e`` (numba's dispatcher turns a KeyboardInterrupt
    raised during a compiled call into "SystemError: ... returned a result with an exception set"), else None."""
    seen = set()
    link: BaseException | None = e
    while link is not None and id(link) not in seen:
        seen.add(id(link))
        if isinstance(link, (KeyboardInterrupt, Terminated)):
            return type(link) if isinstance(link, Terminated) else KeyboardInterrupt
        link = link.__cause__ or link.__context__
    return None


def main(argv: list[str] | None = None) -> int:
    """Run one command; every error is one line on stderr and a non-zero exit status.

    2: bad input (ValueError, a file that cannot be read); 1: an internal error (set
    RIDEGYM_DEBUG=1 for the traceback); 130: interrupted (Ctrl-C); 143: terminated (SIGTERM).
    """
    if threading.current_thread() is threading.main_thread() and \
            signal.getsignal(signal.SIGINT) is _interrupted_while_starting:  # started: Ctrl-C ends the work cleanly
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if not faulthandler.is_enabled() and sys.stderr is not None and hasattr(sys.stderr, "fileno"):
        try:  # a crash in compiled code (a segfault) still leaves the Python stack on stderr for a bug report
            faulthandler.enable(file=sys.stderr)
        except (OSError, ValueError, AttributeError):  # stderr without a file descriptor (e.g. captured)
            pass
    parser = build_parser()
    args = parser.parse_args(argv)
    outputs = OUTPUTS.get(args.command, {})
    args.argv = list(sys.argv[2:] if argv is None else argv[1:])  # the command's own arguments (provenance)
    old = signal.signal(signal.SIGTERM, _on_sigterm) if threading.current_thread() is threading.main_thread() \
        else None
    show = warnings.formatwarning
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.formatwarning = lambda m, c, *a, **k: f"ridegym: warning: {_one_line(m)}\n"
            for dest, is_folder in outputs.items():  # every output target checked before any work
                if getattr(args, dest, None) is not None:
                    check_output(getattr(args, dest), f"--{dest}", folder=is_folder)
            with heartbeat(f"ridegym {args.command}", in_terminal=False):  # never 10 s silent in a log
                return args.func(args)
    except KeyboardInterrupt:
        print("ridegym: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("ridegym: terminated", file=sys.stderr)
        return 143
    except Exception as e:
        signalled = _signal_cause(e)  # Ctrl-C inside a compiled call surfaces as the SystemError it caused
        if signalled is not None:
            print(f"ridegym: {'interrupted' if signalled is KeyboardInterrupt else 'terminated'}", file=sys.stderr)
            return 130 if signalled is KeyboardInterrupt else 143
        if isinstance(e, (ValueError, OSError)):
            print(f"ridegym: error: {_one_line(e)}", file=sys.stderr)
            return 2
        if os.environ.get("RIDEGYM_DEBUG"):  # a bug: still one line, unless asked for the traceback
            raise
        print(f"ridegym: internal error: {type(e).__name__}: {_one_line(e)} (RIDEGYM_DEBUG=1 shows the "
              f"traceback)", file=sys.stderr)
        return 1
    finally:
        warnings.formatwarning = show
        if old is not None:
            signal.signal(signal.SIGTERM, old)


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["cmd_simulate", "cmd_vehicle", "cmd_bound", "cmd_human", "cmd_rollout", "cmd_uq", "cmd_reproduce",
           "cmd_train", "cmd_benchmark", "cmd_report", "cmd_design", "build_parser", "Terminated", "OUTPUTS",
           "main"]
