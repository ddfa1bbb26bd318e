"""Speed on a quiet and on a busy machine: the thread policy's benchmark (ridegym.threads).

    python benchmarks/bench_threads.py [--busy 4] [--baseline PATH | --baseline-ref REF] [--quick]

Measures, each in a fresh process on this tree (and on a baseline tree, for the ratios):

* ``single``: one ``gymnasium.make("ridegym/ActiveSeat-v0")``, random actions: control steps/s;
* ``vector``: ``gymnasium.make_vec(..., num_envs=256)``: env-steps/s;
* ``batch``: ``simulate`` of 500 humans x 50 s (the 12 values drawn at 5 %, rigid seat, road C): seconds;

first on a quiet machine, then with ``--busy`` background processes spinning on the cores (started and
stopped by this script: the situation of a user running one training process per core). It prints a table
of the numbers, the busy/quiet ratio of each, and, with a baseline, the ratio to it. ``--baseline PATH`` is a
checkout of the previous release; ``--baseline-ref REF`` makes one with ``git worktree`` (removed after).
Each number is the best of ``--repeat`` runs in one process. Run it on an otherwise idle machine: the
"quiet" numbers are only as quiet as the machine is.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import textwrap
import time

from ridegym.progress import heartbeat

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

WORKLOADS = {
    "single": """
        import gymnasium as gym, numpy as np, ridegym
        env = gym.make("ridegym/ActiveSeat-v0", duration_s=100.0)
        env.reset(seed=0)
        acts = np.random.default_rng(0).uniform(-1, 1, (STEPS + 200, 1)).astype(np.float32)
        for a in acts[:200]:
            env.step(a)
        best = 0.0
        for rep in range(REPEAT):
            t0 = time.perf_counter()
            for a in acts[200:]:
                env.step(a)
            best = max(best, STEPS / (time.perf_counter() - t0))
        out["value"] = best
    """,
    "vector": """
        import gymnasium as gym, numpy as np, ridegym
        venv = gym.make_vec("ridegym/ActiveSeat-v0", num_envs=256, duration_s=100.0)
        venv.reset(seed=0)
        a = np.random.default_rng(0).uniform(-1, 1, (256, 1)).astype(np.float32)
        for _ in range(10):
            venv.step(a)
        best = 0.0
        for rep in range(REPEAT):
            t0 = time.perf_counter()
            for _ in range(STEPS // 10):
                venv.step(a)
            best = max(best, (STEPS // 10) * 256 / (time.perf_counter() - t0))
        out["value"] = best
    """,
    "batch": """
        import numpy as np, ridegym
        from ridegym.human import STIFFNESS_DAMPING, HumanParams
        rng = np.random.default_rng(0)
        h = HumanParams()
        params = {n: getattr(h, n) * (1 + 0.05 * rng.standard_normal(BATCH)) for n in STIFFNESS_DAMPING}
        ridegym.simulate(params={k: v[:4] for k, v in params.items()}, duration_s=1.0, window_s=None, record=False)
        best = float("inf")
        for rep in range(REPEAT):
            t0 = time.perf_counter()
            ridegym.simulate(road="C", speed_kmh=60.0, duration_s=50.0, params=params, record=False)
            best = min(best, time.perf_counter() - t0)
        out["value"] = best
    """,
}
UNITS = {"single": "steps/s", "vector": "env-steps/s", "batch": "s (500 x 50 s)"}
HIGHER_IS_BETTER = {"single": True, "vector": True, "batch": False}
TARGETS = {"single": 30_000.0, "vector": 500_000.0, "batch": 5.0}


def measure(tree: str, workload: str, steps: int, batch: int, repeat: int = 1, env_extra: dict | None = None) -> float:
    """One workload in a fresh process on ``tree`` (its ridegym first on the path): the best of ``repeat``."""
    env = dict(os.environ, PYTHONPATH=tree + os.pathsep + os.environ.get("PYTHONPATH", ""))
    env.update(env_extra or {})
    code = (textwrap.dedent(WORKLOADS[workload]).replace("STEPS", str(steps)).replace("BATCH", str(batch))
            .replace("REPEAT", str(repeat)))
    wrapper = "import json, time\nout = {}\n" + code + "\nprint('BENCH' + json.dumps(out))\n"
    p = subprocess.run([sys.executable, "-c", wrapper], capture_output=True, text=True, env=env, cwd=tree)
    if p.returncode != 0:
        raise RuntimeError(f"{workload} on {tree} failed:\n{p.stderr[-2000:]}")
    return json.loads([ln for ln in p.stdout.splitlines() if ln.startswith("BENCH")][-1][5:])["value"]


class Busy:
    """``n`` background processes spinning on the cores while the context is open."""

    def __init__(self, n: int):
        self.n, self.procs = n, []

    def __enter__(self):
        self.procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(self.n)]
        time.sleep(0.5)
        return self

    def __exit__(self, *exc):
        for p in self.procs:
            p.kill()
        for p in self.procs:
            p.wait()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--busy", type=int, default=4, help="background processes for the busy runs (default 4)")
    ap.add_argument("--baseline", help="a checkout of the previous release, for the ratios")
    ap.add_argument("--baseline-ref", help="a git ref of this repository to check out as the baseline")
    ap.add_argument("--quick", action="store_true", help="shorter runs (100-member batch, fewer steps)")
    ap.add_argument("--workloads", default="single,vector,batch", help="comma-separated subset")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions per measurement, the best kept (default 3)")
    ap.add_argument("--json", help="also write the numbers to this file")
    args = ap.parse_args(argv)
    steps, batch = (1000, 100) if args.quick else (4000, 500)
    workloads = [w for w in args.workloads.split(",") if w]
    bad = [w for w in workloads if w not in WORKLOADS]
    if bad:
        ap.error(f"unknown workloads {bad}; choose from {', '.join(WORKLOADS)}")
    if args.busy < 0:
        ap.error(f"--busy {args.busy} must be >= 0")
    if args.repeat < 1:
        ap.error(f"--repeat {args.repeat} must be >= 1")
    trees = {"this": ROOT}
    tmp = None
    if args.baseline_ref:
        tmp = tempfile.mkdtemp(prefix="ridegym-baseline-")
        subprocess.run(["git", "-C", ROOT, "worktree", "add", "--detach", tmp, args.baseline_ref], check=True,
                       capture_output=True)
        trees["baseline"] = tmp
    elif args.baseline:
        trees["baseline"] = os.path.abspath(args.baseline)
    results: dict = {}
    try:
        for tree in trees.values():
            for w in workloads:  # first call compiles (or loads the cache): not timed
                measure(tree, w, 50, 8)
        for cond in ("quiet", f"busy x{args.busy}"):
            for name, tree in trees.items():
                for w in workloads:
                    if cond == "quiet":
                        v = measure(tree, w, steps, batch, args.repeat)
                    else:
                        with Busy(args.busy):
                            v = measure(tree, w, steps, batch, args.repeat)
                    results.setdefault(name, {}).setdefault(w, {})[cond] = v
                    print(f"  {name:8s} {w:6s} {cond:8s} {v:12,.1f} {UNITS[w]}", flush=True)
    finally:
        if tmp:
            subprocess.run(["git", "-C", ROOT, "worktree", "remove", "--force", tmp], capture_output=True)
    busy = f"busy x{args.busy}"
    print(f"\nscale: batch {batch} x 50 s; {os.cpu_count()} cores; busy = {args.busy} spinning processes")
    head = f"| workload | unit | quiet | {busy} | busy / quiet | target (quiet) |"
    if "baseline" in results:
        head += " baseline quiet | baseline busy | ratio quiet | ratio busy |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for w in workloads:
        r = results["this"][w]
        share = r[busy] / r["quiet"] if HIGHER_IS_BETTER[w] else r["quiet"] / r[busy]
        row = (f"| {w} | {UNITS[w]} | {r['quiet']:,.1f} | {r[busy]:,.1f} | {share:.2f} | "
               f"{'>=' if HIGHER_IS_BETTER[w] else '<='} {TARGETS[w]:,.0f} |")
        if "baseline" in results:
            b = results["baseline"][w]
            ratio = [(r[c] / b[c]) if HIGHER_IS_BETTER[w] else (b[c] / r[c]) for c in ("quiet", busy)]
            row += f" {b['quiet']:,.1f} | {b[busy]:,.1f} | {ratio[0]:.2f}x | {ratio[1]:.2f}x |"
        print(row)
    print("(busy / quiet: the share of its quiet speed a workload keeps; ratios: this tree's speed over the "
          "baseline's, > 1 is faster)")
    if args.json:
        sys.path.insert(0, ROOT)
        from ridegym.files import atomic_write_text

        atomic_write_text(args.json, json.dumps({"busy": args.busy, "batch": batch, "results": results}, indent=2))
    return 0


if __name__ == "__main__":
    with heartbeat("benchmarks/bench_threads.py"):  # a line every 10 s of silence in a log
        code = main()
    sys.exit(code)
