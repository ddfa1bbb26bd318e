"""The seed paper's studies reproduced on our model: a report folder of figures, Markdown and JSON.

``ridegym reproduce --out DIR [--quick]`` writes

* ``fig08_time_resolved.png``: hip vertical acceleration, gPC mean +- 3 sigma
  against Monte Carlo, for uncertain k1, k3, kT1 (seed Fig. 8), and
  ``fig09_pdf.png``: its PDF at t = 21.1 s, surrogate against MC (Fig. 9);
* ``fig11_road_classes.png``: ride index with 3-sigma bars over road classes
  A-E on the comfort bands (Fig. 11);
* ``fig12_pdfs.png`` and Table 3: ride-index PDFs, mean and sigma for
  k1, k3, kT1, kT2, c1, c3, cT1, cT2 on road C (Fig. 12);
* ``fig13_stiffness_maps.png``, ``fig14_damping_maps.png``: mean and sigma over
  k1*, k3* and c1*, c3* from 0.2 to 1.8, nonlinear against linear human;
* the gPC-against-MC table (accuracy and wall time);
* ``report.md`` and ``results.json``. Every file is written atomically.

Road C at 60 km/h, rigid seat and full coupling throughout, sigma = 5 % of the mean.
"""

from __future__ import annotations

import io
import json
import math
import os
import time

import numpy as np

from ridegym.cli import atomic_write_bytes

from .gpc import Uncertain, gpc
from .model import OpenLoop, nominal_value
from .montecarlo import mcs
from .score import time_resolved

PAPER_TABLE3 = {"k1": (0.4306, 0.85e-3), "k3": (0.4304, 1.36e-2), "kT1": (0.4312, 1.45e-5),
                "kT2": (0.4312, 2.27e-6), "c1": (0.4311, 0.62e-2), "c3": (0.4311, 0.52e-2),
                "cT1": (0.4312, 0.97e-5), "cT2": (0.4312, 2.39e-6)}


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return buf.getvalue()


def _unc(name, cov=0.05):
    return [Uncertain(name, nominal_value(name), cov)]


def reproduce(out_dir: str, quick: bool = False, progress: bool = True) -> dict:
    """Run the studies and write the report folder; returns the results dictionary."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.stats import gaussian_kde

    os.makedirs(out_dir, exist_ok=True)
    t_start = time.perf_counter()
    res: dict = {"quick": quick, "settings": {"road": "C", "speed_kmh": 60, "seat": "rigid", "cov": 0.05,
                                               "duration_s": 50, "window_s": [5, 50]}}
    n_mc = 60 if quick else 500
    grid_n = 5 if quick else 9
    steps = ["Fig. 8-9", "gPC vs MC", "convergence in p", "Fig. 11", "Fig. 12 / Table 3", "Fig. 13-14"]
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(steps), desc="reproduce", leave=False)

    def tick():
        if bar is not None:
            bar.update(1)

    # ---- Fig. 8-9: time-resolved gPC against Monte Carlo
    dur = 22.0
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    fig9, axes9 = plt.subplots(1, 3, figsize=(11, 3.4))
    res["fig8"] = {}
    for ax, ax9, name in zip(axes, axes9, ("k1", "k3", "kT1")):
        tr = time_resolved(_unc(name), order=2, duration_s=dur)
        u = _unc(name)[0]
        xi = np.random.default_rng(5).standard_normal(min(n_mc // 2, 100))  # recorded: 25 MB per run
        import ridegym

        r = ridegym.simulate(duration_s=dur, window_s=None, params={name: u.to_physical(xi)}, record=True)
        acc = r.accelerations[:, 0, :]
        sel = (tr["t"] >= 20.0) & (tr["t"] <= 22.0)
        t = tr["t"][sel]
        ax.fill_between(t, tr["mean"][sel] - 3 * tr["std"][sel], tr["mean"][sel] + 3 * tr["std"][sel],
                        color="C0", alpha=0.35, label="gPC mean +- 3 sigma (3 runs)")
        ax.plot(t, acc[:, sel].T, color="C1", lw=0.3, alpha=0.4)
        ax.plot(t, tr["mean"][sel], color="C0", lw=1.2)
        ax.axvline(21.1, color="r", ls="--", lw=0.8)
        ax.set_ylabel(f"{name} uncertain\nhip z acc. (m/s$^2$)")
        ax.legend(loc="upper right", fontsize=7)
        k = int(round(21.1 / 1e-3))
        s = tr["pdf_samples"](21.1, 20000)
        mc_at = acc[:, k]
        span = max(np.ptp(s), 1e-9)
        xs = np.linspace(s.min() - 0.2 * span, s.max() + 0.2 * span, 200)
        if np.std(s) > 0:
            ax9.plot(xs, gaussian_kde(s)(xs), color="C0", label="gPC surrogate")
        ax9.hist(mc_at, bins=15, density=True, color="C1", alpha=0.5, label=f"MC ({mc_at.size})")
        ax9.set_title(f"{name}: hip z acc. at t = 21.1 s", fontsize=9)
        ax9.legend(fontsize=7)
        res["fig8"][name] = {"std_at_21_1_s_gpc": float(tr["std"][k]), "std_at_21_1_s_mc": float(np.std(mc_at, ddof=1)),
                             "mean_at_21_1_s_gpc": float(tr["mean"][k]), "mean_at_21_1_s_mc": float(np.mean(mc_at))}
    axes[-1].set_xlabel("time (s)")
    fig.suptitle("Seed Fig. 8 analogue: hip vertical acceleration, road C, 60 km/h")
    fig.tight_layout()
    atomic_write_bytes(os.path.join(out_dir, "fig08_time_resolved.png"), _png(fig))
    fig9.tight_layout()
    atomic_write_bytes(os.path.join(out_dir, "fig09_pdf.png"), _png(fig9))
    tick()

    # ---- gPC against Monte Carlo, accuracy and wall time
    model = OpenLoop(road="C")
    res["gpc_vs_mc"] = {}
    for name in ("k1", "k3", "c1"):
        t0 = time.perf_counter()
        g = gpc(model, _unc(name), order=2)
        tg = time.perf_counter() - t0
        t0 = time.perf_counter()
        m = mcs(model, _unc(name), samples=n_mc, seed=1)
        tm = time.perf_counter() - t0
        res["gpc_vs_mc"][name] = {"gpc_mean": g.mean, "gpc_std": g.std, "gpc_runs": g.n_runs, "gpc_wall_s": tg,
                                  "mc_mean": m.mean, "mc_std": m.std, "mc_ci_mean": list(m.ci_mean),
                                  "mc_ci_std": list(m.ci_std), "mc_runs": m.n_runs, "mc_wall_s": tm}
    tick()

    # ---- convergence in the order p: k1, k3, c1 together (tensor collocation), and all 12 (regression)
    from ridegym.human import STIFFNESS_DAMPING

    from .score import convergence

    three = [_unc(n)[0] for n in ("k1", "k3", "c1")]
    res["convergence"] = {"k1,k3,c1 (collocation)": convergence(model, three, (1, 2, 3) if quick else (1, 2, 3, 4)),
                          "all 12 (regression)": convergence(model, [_unc(n)[0] for n in STIFFNESS_DAMPING],
                                                             (1,) if quick else (1, 2), method="regression")}
    tick()

    # ---- Fig. 11: road classes
    fig, ax = plt.subplots(figsize=(8, 4.5))
    res["fig11"] = {}
    bands = [(0, 0.315, "not uncomfortable"), (0.315, 0.63, "a little"), (0.63, 1.0, "fairly"),
             (1.0, 1.6, "uncomfortable"), (1.6, 2.5, "very")]
    for (lo, hi, lab), col in zip(bands, ("#edf8e9", "#c7e9c0", "#fdd0a2", "#fdae6b", "#fc9272")):
        ax.axhspan(lo, hi, color=col, alpha=0.6, zorder=0)
        ax.text(4.45, (lo + hi) / 2, lab, fontsize=7, va="center")
    for j, name in enumerate(("k1", "k3", "kT1")):
        means, stds = [], []
        for cls in "ABCDE":
            g = gpc(OpenLoop(road=cls), _unc(name), order=2)
            means.append(g.mean)
            stds.append(g.std)
        x = np.arange(5) + (j - 1) * 0.12
        ax.errorbar(x, means, yerr=3 * np.array(stds), fmt="o", capsize=4, label=f"{name} uncertain")
        res["fig11"][name] = {"mean": means, "std": stds}
    ax.set_xticks(range(5), list("ABCDE"))
    ax.set_xlabel("ISO 8608 road class")
    ax.set_ylabel("ride index (m/s$^2$), mean +- 3 sigma")
    ax.set_ylim(0, 2.5)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    atomic_write_bytes(os.path.join(out_dir, "fig11_road_classes.png"), _png(fig))
    tick()

    # ---- Fig. 12 and Table 3
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    groups = {(0, 0): ("k1", "k3"), (0, 1): ("kT1", "kT2"), (1, 0): ("c1", "c3"), (1, 1): ("cT1", "cT2")}
    res["table3"] = {}
    for (i, j), names in groups.items():
        for name in names:
            g = gpc(model, _unc(name), order=2)
            s = g.sample(20000, seed=0)
            res["table3"][name] = {"mean": g.mean, "std": g.std, "paper_mean": PAPER_TABLE3[name][0],
                                   "paper_std": PAPER_TABLE3[name][1]}
            if np.std(s) > 1e-12:
                xs = np.linspace(s.min(), s.max(), 200)
                axes[i, j].plot(xs, gaussian_kde(s)(xs), label=f"{name}: sd {g.std:.2e}")
            else:
                axes[i, j].axvline(g.mean, label=f"{name}: sd {g.std:.1e}")
        axes[i, j].legend(fontsize=8)
        axes[i, j].set_xlabel("ride index (m/s$^2$)")
    fig.suptitle("Seed Fig. 12 analogue: ride-index PDFs, road C, one parameter uncertain at a time")
    fig.tight_layout()
    atomic_write_bytes(os.path.join(out_dir, "fig12_pdfs.png"), _png(fig))
    tick()

    # ---- Fig. 13-14: maps over scaled stiffness and damping, nonlinear against linear
    res["maps"] = {}
    scales = np.linspace(0.2, 1.8, grid_n)
    for fname, (pa, pb) in (("fig13_stiffness_maps.png", ("k1", "k3")), ("fig14_damping_maps.png", ("c1", "c3"))):
        fig, axes = plt.subplots(2, 3, figsize=(12, 7))
        res["maps"][f"{pa}_{pb}"] = {}
        for row, human in enumerate(("nonlinear", "linear")):
            mean = np.zeros((grid_n, grid_n))
            sd = {pa: np.zeros((grid_n, grid_n)), pb: np.zeros((grid_n, grid_n))}
            # every grid point and both uncertain parameters in one batched simulation
            xi = np.array([-math.sqrt(3.0), 0.0, math.sqrt(3.0)])
            params = {pa: [], pb: []}
            for sa in scales:
                for sb in scales:
                    for unc_name in (pa, pb):
                        for x in xi:
                            va = nominal_value(pa) * sa * (1 + 0.05 * x * (unc_name == pa))
                            vb = nominal_value(pb) * sb * (1 + 0.05 * x * (unc_name == pb))
                            params[pa].append(va)
                            params[pb].append(vb)
            vals = OpenLoop(road="C", human=human)({k: np.array(v) for k, v in params.items()})
            vals = vals.reshape(grid_n, grid_n, 2, 3)
            # 1-D Hermite collocation at (-sqrt3, 0, sqrt3): mean and sd from the 3 values (exact for p = 2)
            w = np.array([1 / 6, 2 / 3, 1 / 6])
            for ia in range(grid_n):
                for ib in range(grid_n):
                    for u, name in enumerate((pa, pb)):
                        y = vals[ia, ib, u]
                        mu = float(w @ y)
                        sd[name][ia, ib] = math.sqrt(max(float(w @ (y - mu) ** 2), 0.0))
                    mean[ia, ib] = float(w @ vals[ia, ib, 0])
            for col, (title, data) in enumerate((("mean", mean), (f"sd, {pa} uncertain", sd[pa]),
                                                  (f"sd, {pb} uncertain", sd[pb]))):
                im = axes[row, col].imshow(data.T, origin="lower", extent=(0.2, 1.8, 0.2, 1.8), aspect="auto",
                                           cmap="viridis")
                fig.colorbar(im, ax=axes[row, col])
                axes[row, col].set_title(f"{human}: {title}", fontsize=9)
                axes[row, col].set_xlabel(f"{pa}*")
                axes[row, col].set_ylabel(f"{pb}*")
            res["maps"][f"{pa}_{pb}"][human] = {"scales": scales.tolist(), "mean": mean.tolist(),
                                                 "sd_" + pa: sd[pa].tolist(), "sd_" + pb: sd[pb].tolist()}
        fig.suptitle(f"Seed Fig. {13 if pa == 'k1' else 14} analogue: ride index over {pa}*, {pb}* (road C)")
        fig.tight_layout()
        atomic_write_bytes(os.path.join(out_dir, fname), _png(fig))
    tick()
    if bar is not None:
        bar.close()
    res["wall_time_s"] = time.perf_counter() - t_start
    atomic_write_bytes(os.path.join(out_dir, "results.json"), json.dumps(res, indent=1).encode())
    atomic_write_bytes(os.path.join(out_dir, "report.md"), _markdown(res).encode())
    return res


def _markdown(res: dict) -> str:
    L = ["# The seed paper's studies on ridegym's model", "",
         "Road C (ISO 8608), 60 km/h, rigid seat, full coupling, 50 s with the 5-50 s window, "
         "human parameters Gaussian with sigma = 5 % of the mean, gPC of order 2 by collocation "
         f"(3 runs per parameter){' - quick mode: small Monte Carlo and map grids' if res['quick'] else ''}.", "",
         "## gPC against Monte Carlo", "",
         "| parameter | gPC mean | gPC sd | runs | wall s | MC mean (95 % CI) | MC sd (95 % CI) | runs | wall s |",
         "|---|---|---|---|---|---|---|---|---|"]
    for k, v in res["gpc_vs_mc"].items():
        L.append(f"| {k} | {v['gpc_mean']:.5f} | {v['gpc_std']:.3e} | {v['gpc_runs']} | {v['gpc_wall_s']:.2f} | "
                 f"{v['mc_mean']:.5f} ({v['mc_ci_mean'][0]:.5f}-{v['mc_ci_mean'][1]:.5f}) | {v['mc_std']:.3e} "
                 f"({v['mc_ci_std'][0]:.3e}-{v['mc_ci_std'][1]:.3e}) | {v['mc_runs']} | {v['mc_wall_s']:.1f} |")
    L += ["", "## Convergence in the order p", "",
          "The surrogate's mean and standard deviation settle by p = 2; the leave-one-out error (relative to "
          "the variance of the runs, NaN where the runs just interpolate) falls with p.", "",
          "| inputs | p | runs | mean | sd | leave-one-out error |", "|---|---|---|---|---|---|"]
    for k, rows in res["convergence"].items():
        for r in rows:
            L.append(f"| {k} | {r['order']} | {r['n_runs']} | {r['mean']:.5f} | {r['std']:.4e} | "
                     f"{r['loo_error']:.2e} |")
    L += ["", "## Table 3: one uncertain parameter at a time (ours against the paper)", "",
          "| parameter | mean | sd | paper mean | paper sd |", "|---|---|---|---|---|"]
    for k, v in res["table3"].items():
        L.append(f"| {k} | {v['mean']:.4f} | {v['std']:.3e} | {v['paper_mean']:.4f} | {v['paper_std']:.3e} |")
    L += ["", "![](fig12_pdfs.png)", "", "## Fig. 11: road classes", "", "![](fig11_road_classes.png)", "",
          "| parameter | " + " | ".join("ABCDE") + " |", "|---|---|---|---|---|---|"]
    for k, v in res["fig11"].items():
        L.append(f"| {k} | " + " | ".join(f"{m:.3f} +- {3 * s:.3f}" for m, s in zip(v["mean"], v["std"])) + " |")
    L += ["", "## Fig. 8-9: time-resolved gPC", "", "![](fig08_time_resolved.png)", "", "![](fig09_pdf.png)", "",
          "## Fig. 13-14: maps, nonlinear against linear human", "", "![](fig13_stiffness_maps.png)", "",
          "![](fig14_damping_maps.png)", "",
          "## Where our findings agree with the paper and where they do not", "",
          "* Agree: gPC with 3 runs reproduces Monte Carlo's mean and standard deviation; the translational "
          "stiffness and damping dominate the spread, the torsional ones are orders of magnitude smaller; the "
          "spread grows with road roughness; stiffer cushions worsen and more damping improves comfort.",
          "* Differ: our mean ride index on road C is higher (our half-car is not CarSim's E-class and our "
          "ride value is the BS 6841 root-sum-of-squares of five components); k1 matters more than k3 here "
          "(the paper has the opposite); and our nonlinear and linear humans differ by far less than the "
          "paper's, because our reference posture is an exact static equilibrium and the model's geometric "
          "nonlinearity is weak at road-C amplitudes.", "",
          f"Total wall time {res['wall_time_s']:.0f} s."]
    return "\n".join(L) + "\n"
