"""The figures issue 4 asks for: gPC against Monte Carlo, wall-time ratio, a 12-parameter study,
and the analogue of the seed paper's Table 3 (road C, 60 km/h, rigid seat, full coupling, 50 s).

    python examples/uq_checks.py [--mc 2000]
"""

import argparse
import time

from agents import open_loop
from ridegym.apps.reproduce import PAPER_TABLE3, PAPER_TIES
from ridegym.human import STIFFNESS_DAMPING
from ridegym.progress import heartbeat
from ridegym.simulation import nominal_value
from uq import Uncertain, gpc, mcs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mc", type=int, default=2000, help="Monte Carlo samples for the validation")
    args = ap.parse_args()
    model = open_loop(road="C", speed_kmh=60.0, seat="rigid")
    model(dict(k1=[66.6e3]))  # warm-up (JIT cache load)
    print("gPC (p = 2, 3 runs) against Monte Carlo:")
    for name in ("k1", "k3", "c1"):
        unc = [Uncertain(name, nominal_value(name), 0.05)]
        t0 = time.perf_counter()
        g = gpc(model, unc, order=2)
        tg = time.perf_counter() - t0
        t0 = time.perf_counter()
        m = mcs(model, unc, samples=args.mc, seed=1)
        tm = time.perf_counter() - t0
        lo, hi = m.ci_std
        print(f"  {name}: gPC mean {g.mean:.5f} std {g.std:.4e} ({tg:.2f} s) | MC({args.mc}) mean {m.mean:.5f} "
              f"std {m.std:.4e}, 95 % CI of std [{lo:.4e}, {hi:.4e}] ({tm:.1f} s) | mean diff "
              f"{100 * (g.mean / m.mean - 1):+.3f} %, std inside CI: {lo <= g.std <= hi}")
    unc = [Uncertain("k1", nominal_value("k1"), 0.05)]
    t0 = time.perf_counter()
    gpc(model, unc, order=2)
    tg = time.perf_counter() - t0
    t0 = time.perf_counter()
    mcs(model, unc, samples=500, seed=3)
    tm = time.perf_counter() - t0
    print(f"wall time MC(500) / gPC(3), k1, one run each: {tm:.2f} s / {tg:.3f} s = {tm / tg:.0f}x")

    allp = [Uncertain(n, nominal_value(n), 0.05) for n in STIFFNESS_DAMPING]
    t0 = time.perf_counter()
    g = gpc(model, allp, order=2, method="regression", oversampling=2.0)
    t12 = time.perf_counter() - t0
    top = sorted(g.sobol_total().items(), key=lambda kv: -kv[1])[:5]
    print(f"all {len(allp)} stiffness/damping values at 5 %: p = 2 regression, {g.n_runs} runs, {t12:.1f} s; "
          f"mean {g.mean:.5f}, std {g.std:.4e}, leave-one-out error {g.loo_error:.2e}; largest total Sobol: "
          + ", ".join(f"{k} {v:.3f}" for k, v in top))

    print("Table 3 analogue (one parameter at a time, 5 %, p = 2; k1 = k2, k3 = k4, c1 = c2, c3 = c4 tied as "
          "the paper did): ours | paper")
    tied = open_loop(road="C", speed_kmh=60.0, seat="rigid", tie=PAPER_TIES)
    for name, (pm, ps) in PAPER_TABLE3.items():
        g = gpc(tied, [Uncertain(name, nominal_value(name), 0.05)], order=2)
        print(f"  {name:<4} mean {g.mean:.4f} std {g.std:.3e} | mean {pm:.4f} std {ps:.3e}")


if __name__ == "__main__":
    with heartbeat("examples/uq_checks.py"):  # a line every 10 s of silence in a log
        main()
