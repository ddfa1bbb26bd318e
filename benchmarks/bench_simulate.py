"""Speed and memory of the batched simulator against a plain solve_ivp loop.

    python benchmarks/bench_simulate.py [--batch 500] [--ref-samples 3]

Prints, for the default configuration (road C, 60 km/h, rigid seat, nonlinear
human, full coupling, 50 s at 1 kHz output):

* the first call in a fresh process (import + JIT load from the on-disk cache),
  and the same with an empty cache (cold compile);
* one warm 50 s run (best of 5) and its real-time factor;
* a batch of B x 50 s with the 12 human stiffness/damping values drawn at 5 %
  (wall time and the peak resident memory of that process);
* the plain reference: ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-6, dense
  output at 1 kHz, then the same offline BS 6841 weighting) looping over the
  same samples, timed on ``--ref-samples`` of them and scaled to B, and the
  ratio. The reference calls the same compiled right-hand side, so the ratio
  measures the batching and integration strategy, not Python-versus-numba
  arithmetic; a pure-Python right-hand side would be slower still.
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

import numpy as np

from ridegym.progress import heartbeat

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def _run_child(code: str, env_extra: dict | None = None) -> dict:
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    env.update(env_extra or {})
    wrapper = textwrap.dedent("""
        import json, resource, time
        t0 = time.perf_counter()
        out = {}
        exec(compile(CODE, "<bench>", "exec"))
        out["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print("BENCH" + json.dumps(out))
    """).replace("CODE", repr(textwrap.dedent(code)))
    p = subprocess.run([sys.executable, "-c", wrapper], capture_output=True, text=True, env=env)
    if p.returncode != 0:
        raise RuntimeError(p.stderr)
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("BENCH")][-1]
    return json.loads(line[5:])


def draw_params(B: int, seed: int = 0) -> dict:
    from ridegym.human import STIFFNESS_DAMPING, HumanParams

    rng = np.random.default_rng(seed)
    h = HumanParams()
    return {n: getattr(h, n) * (1 + 0.05 * rng.standard_normal(B)) for n in STIFFNESS_DAMPING}


def reference_ride_index(sim, b: int) -> float:
    """Plain route: solve_ivp on the same equations, dense output at 1 kHz, offline weighting."""
    from scipy.integrate import solve_ivp

    from ridegym import comfort, kernel

    p = sim.P[b]

    f = sim.rhs_function(b)

    y0 = np.zeros(kernel.NY)
    y0[5:10] = p[kernel.P_Q0:kernel.P_Q0 + 5]
    t_out = np.arange(sim.n_steps) * sim.dt
    sol = solve_ivp(f, (0.0, t_out[-1]), y0, method="RK45", rtol=1e-6, atol=1e-9, t_eval=t_out)
    acc = np.empty((5, t_out.size))
    a5 = np.empty(5)
    for k in range(t_out.size):
        y = sol.y[:, k]
        kernel.measurement_accelerations(y, f(t_out[k], y), p, False, a5)
        acc[:, k] = a5
    return float(comfort.ride_index(acc, sim.fs, window_s=(5.0, 50.0)).overall)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=500)
    ap.add_argument("--ref-samples", type=int, default=3)
    ap.add_argument("--json", metavar="FILE", help="also write the figures to a JSON file")
    args = ap.parse_args(argv)
    B = args.batch
    figures: dict = {}

    print("ridegym simulator benchmark (road C, 60 km/h, rigid seat, nonlinear human, full coupling,"
          " 50 s, 1 kHz output)")
    # 1. first call in a fresh process, warm disk cache, then a cold cache
    first = "import ridegym\nridegym.simulate()\nout['wall'] = time.perf_counter() - t0\n"
    _run_child(first)  # make sure the on-disk cache is filled
    warm = _run_child(first)
    with tempfile.TemporaryDirectory() as cache:
        cold = _run_child(first, {"NUMBA_CACHE_DIR": cache})
    figures["first_call_cached_s"] = warm["wall"]
    figures["first_call_cold_compile_s"] = cold["wall"]
    print(f"first call in a fresh process (import + cached JIT + 50 s run): {warm['wall']:.2f} s"
          f"   [empty cache, compiling: {cold['wall']:.1f} s]")

    # 2. one warm run
    import ridegym
    from ridegym.simulation import Simulator

    ridegym.simulate()
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        r = ridegym.simulate()
        times.append(time.perf_counter() - t0)
    single = min(times)
    figures["single_run_s"] = single
    print(f"one 50 s run, warm: {single:.3f} s  ({50.0 / single:.0f}x real time; ride index "
          f"{r.ride_index[0]:.4f} m/s^2; RK4 substeps per 1 ms: {Simulator.build().substeps[0]})")

    # 3. the batch, in its own process for an honest peak-memory figure
    code = f"""
        import numpy as np, sys
        sys.path.insert(0, {HERE!r})
        from bench_simulate import draw_params
        import ridegym
        ridegym.simulate(duration_s=6, window_s=(1, 6))
        params = draw_params({B})
        t1 = time.perf_counter()
        res = ridegym.simulate(params=params)
        out['wall'] = time.perf_counter() - t1
        out['mean'] = float(np.mean(res.ride_index))
        out['std'] = float(np.std(res.ride_index, ddof=1))
        out['diverged'] = int(res.diverged.sum())
    """
    batch = _run_child(code)
    figures.update(batch_wall_s=batch["wall"], batch_peak_rss_mib=batch["peak_rss_mib"], batch_size=B)
    print(f"batch of {B} x 50 s (12 human parameters at 5 %): {batch['wall']:.2f} s wall, peak memory "
          f"{batch['peak_rss_mib']:.0f} MiB; ride index {batch['mean']:.4f} +- {batch['std']:.4f} m/s^2, "
          f"{batch['diverged']} diverged")

    # 4. the plain reference on a few of the same samples
    params = draw_params(B)
    sub = {k: v[: args.ref_samples] for k, v in params.items()}
    sim = Simulator.build(params=sub)
    t0 = time.perf_counter()
    ref = [reference_ride_index(sim, b) for b in range(args.ref_samples)]
    per_ref = (time.perf_counter() - t0) / args.ref_samples
    ours = ridegym.simulate(params=sub).ride_index
    ratio = per_ref * B / batch["wall"]
    figures.update(reference_per_sample_s=per_ref, reference_batch_s_extrapolated=per_ref * B,
                   speed_ratio=ratio, reference_agreement=float(np.max(np.abs(ours / ref - 1))))
    print(f"plain solve_ivp loop (RK45, rtol 1e-6): {per_ref:.2f} s per sample -> {per_ref * B:.0f} s for "
          f"{B} (timed on {args.ref_samples}, scaled)")
    print(f"speed ratio batched / plain: {ratio:.0f}x; single run vs plain: {per_ref / single:.0f}x; "
          f"ride indices agree within {100 * figures['reference_agreement']:.3f} %")
    print("targets: single <= 0.25 s, batch of 500 <= 15 s and < 2 GiB, first call <= 15 s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(figures, fh, indent=2)
    return 0


if __name__ == "__main__":
    with heartbeat("benchmarks/bench_simulate.py"):  # a line every 10 s of silence in a log
        code = main()
    sys.exit(code)
