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
* ``report.md``, ``report.html`` (the same document) and ``results.json``. Every file is
  written atomically.

:func:`reproduction_study` runs the studies and returns their data;
:func:`write_reproduction` renders it; :func:`reproduce` does both.

Road C at 60 km/h, rigid seat and full coupling throughout, sigma = 5 % of the mean, on the
default vehicle (``sedan``, the large sedan like the seed's CarSim E-class) and the seed's human.

The paper names only k1, k3, c1, c3 among the translational values and calls k1 the stiffness
"related with thigh" and k3 that of the back; Appendix A gives k1 = k2, k3 = k4, c1 = c2,
c3 = c4. So each is one parameter of a pair here (:data:`PAPER_TIES`): uncertain k1 moves both
thigh springs together, k3 both backrest springs, and likewise the dampers (Table 3, Fig. 8,
11, 13 and 14). The torsional values are single springs.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from agents import OpenLoop, convergence, tied, time_resolved
from ridegym.comfort import COMFORT_BANDS
from ridegym.files import atomic_write_text, replace_folder, save_figure, write_json
from ridegym.human import STIFFNESS_DAMPING
from ridegym.simulation import nominal_value, simulate
from uq import Uncertain, gpc, mcs

from .document import Document

PAPER_TABLE3 = {"k1": (0.4306, 0.85e-3), "k3": (0.4304, 1.36e-2), "kT1": (0.4312, 1.45e-5),
                "kT2": (0.4312, 2.27e-6), "c1": (0.4311, 0.62e-2), "c3": (0.4311, 0.52e-2),
                "cT1": (0.4312, 0.97e-5), "cT2": (0.4312, 2.39e-6)}
TABLE3_GROUPS = (("k1", "k3"), ("kT1", "kT2"), ("c1", "c3"), ("cT1", "cT2"))  # the panels of Fig. 12
PAPER_TIES = {"k1": ("k2",), "k3": ("k4",), "c1": ("c2",), "c3": ("c4",)}
"""The pairs the paper varies together (module docstring)."""
FIG8_T = 21.1  # s, the instant of the seed's Fig. 9
MAP_SCALES = (0.2, 1.8)  # range of the scaled parameters k1*, k3*, c1*, c3* (Fig. 13-14)


def _unc(name, cov=0.05):
    return [Uncertain(name, nominal_value(name), cov)]


# ------------------------------------------------------------------ studies
def study_time_resolved(n_mc: int, duration_s: float = 22.0) -> dict:
    """Fig. 8-9: gPC of the hip vertical acceleration history against Monte Carlo, for k1, k3, kT1."""
    out = {}
    for name in ("k1", "k3", "kT1"):
        tr = time_resolved(_unc(name), order=2, duration_s=duration_s, tie=PAPER_TIES)
        u = _unc(name)[0]
        xi = np.random.default_rng(5).standard_normal(min(n_mc // 2, 100))  # recorded: 25 MB per run
        r = simulate(duration_s=duration_s, window_s=None, params=tied({name: u.to_physical(xi)}, PAPER_TIES),
                     record=True)
        acc = r.accelerations[:, 0, :]
        sel = (tr["t"] >= 20.0) & (tr["t"] <= 22.0)
        k = int(round(FIG8_T / 1e-3))
        out[name] = {"t": tr["t"][sel], "mean": tr["mean"][sel], "std": tr["std"][sel], "mc": acc[:, sel],
                     "pdf_samples": tr["pdf_samples"](FIG8_T, 20000), "mc_at": acc[:, k],
                     "summary": {"std_at_21_1_s_gpc": float(tr["std"][k]),
                                 "std_at_21_1_s_mc": float(np.std(acc[:, k], ddof=1)),
                                 "mean_at_21_1_s_gpc": float(tr["mean"][k]),
                                 "mean_at_21_1_s_mc": float(np.mean(acc[:, k]))}}
    return out


def study_gpc_vs_mc(n_mc: int) -> dict:
    """gPC (order 2, 3 runs) against Monte Carlo for k1, k3 and c1: moments, confidence intervals, wall time."""
    model = OpenLoop(road="C", tie=PAPER_TIES)
    out = {}
    for name in ("k1", "k3", "c1"):
        t0 = time.perf_counter()
        g = gpc(model, _unc(name), order=2)
        tg = time.perf_counter() - t0
        t0 = time.perf_counter()
        m = mcs(model, _unc(name), samples=n_mc, seed=1)
        tm = time.perf_counter() - t0
        out[name] = {"gpc_mean": g.mean, "gpc_std": g.std, "gpc_runs": g.n_runs, "gpc_wall_s": tg,
                     "mc_mean": m.mean, "mc_std": m.std, "mc_ci_mean": list(m.ci_mean),
                     "mc_ci_std": list(m.ci_std), "mc_runs": m.n_runs, "mc_wall_s": tm}
    return out


def study_convergence(quick: bool) -> dict:
    """The surrogate's moments against the order p: k1, k3, c1 together (collocation) and all 12 (regression)."""
    model = OpenLoop(road="C", tie=PAPER_TIES)
    three = [_unc(n)[0] for n in ("k1", "k3", "c1")]
    return {"k1,k3,c1 (collocation)": convergence(model, three, (1, 2, 3) if quick else (1, 2, 3, 4)),
            "all 12 (regression)": convergence(model, [_unc(n)[0] for n in STIFFNESS_DAMPING],
                                               (1,) if quick else (1, 2), method="regression")}


def study_road_classes() -> dict:
    """Fig. 11: mean and sigma of the ride index on roads A-E for k1, k3 and kT1 uncertain."""
    out = {}
    for name in ("k1", "k3", "kT1"):
        gs = [gpc(OpenLoop(road=cls, tie=PAPER_TIES), _unc(name), order=2) for cls in "ABCDE"]
        out[name] = {"mean": [g.mean for g in gs], "std": [g.std for g in gs]}
    return out


def study_table3() -> tuple[dict, dict]:
    """Table 3 and Fig. 12: one parameter uncertain at a time on road C; (table, surrogate samples)."""
    model = OpenLoop(road="C", tie=PAPER_TIES)
    table, samples = {}, {}
    for name in (n for group in TABLE3_GROUPS for n in group):
        g = gpc(model, _unc(name), order=2)
        samples[name] = g.sample(20000, seed=0)
        table[name] = {"mean": g.mean, "std": g.std, "paper_mean": PAPER_TABLE3[name][0],
                       "paper_std": PAPER_TABLE3[name][1]}
    return table, samples


def study_map(pa: str, pb: str, human: str, grid_n: int) -> dict:
    """Fig. 13-14: mean and sigma over scaled (pa*, pb*) with pa or pb uncertain at 5 %, one batch.

    1-D Hermite collocation at (-sqrt3, 0, sqrt3) per grid point: mean and sd from
    the 3 values (exact for p = 2).
    """
    scales = np.linspace(*MAP_SCALES, grid_n)
    xi = np.array([-math.sqrt(3.0), 0.0, math.sqrt(3.0)])
    params: dict[str, list[float]] = {pa: [], pb: []}
    for sa in scales:
        for sb in scales:
            for unc_name in (pa, pb):
                for x in xi:
                    params[pa].append(nominal_value(pa) * sa * (1 + 0.05 * x * (unc_name == pa)))
                    params[pb].append(nominal_value(pb) * sb * (1 + 0.05 * x * (unc_name == pb)))
    vals = OpenLoop(road="C", human=human, tie=PAPER_TIES)({k: np.array(v) for k, v in params.items()})
    vals = vals.reshape(grid_n, grid_n, 2, 3)
    w = np.array([1 / 6, 2 / 3, 1 / 6])
    mean = vals[:, :, 0] @ w
    sd = {name: np.sqrt(np.maximum(((vals[:, :, u] - (vals[:, :, u] @ w)[..., None]) ** 2) @ w, 0.0))
          for u, name in enumerate((pa, pb))}
    return {"scales": scales.tolist(), "mean": mean.tolist(), "sd_" + pa: sd[pa].tolist(),
            "sd_" + pb: sd[pb].tolist()}


def reproduction_study(quick: bool = False, progress: bool = False) -> dict:
    """Every study of the seed paper on our model; JSON-ready results, figure data under ``"data"``."""
    n_mc = 60 if quick else 500
    grid_n = 5 if quick else 9
    steps = ["Fig. 8-9", "gPC vs MC", "convergence in p", "Fig. 11", "Fig. 12 / Table 3", "Fig. 13-14"]
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(steps), desc="reproduce", leave=False)

    def tick() -> None:
        if bar is not None:
            bar.update(1)

    res: dict = {"quick": quick, "settings": {"road": "C", "speed_kmh": 60, "seat": "rigid", "cov": 0.05,
                                               "duration_s": 50, "window_s": [5, 50]}}
    fig8 = study_time_resolved(n_mc)
    res["fig8"] = {k: v["summary"] for k, v in fig8.items()}
    tick()
    res["gpc_vs_mc"] = study_gpc_vs_mc(n_mc)
    tick()
    res["convergence"] = study_convergence(quick)
    tick()
    res["fig11"] = study_road_classes()
    tick()
    res["table3"], samples = study_table3()
    tick()
    res["maps"] = {f"{pa}_{pb}": {h: study_map(pa, pb, h, grid_n) for h in ("nonlinear", "linear")}
                   for pa, pb in (("k1", "k3"), ("c1", "c3"))}
    tick()
    if bar is not None:
        bar.close()
    res["data"] = {"fig8": fig8, "table3_samples": samples}
    return res


def reproduce(out_dir: str, quick: bool = False, progress: bool = True) -> dict:
    """Run the studies and write the report folder; returns the results dictionary."""
    t_start = time.perf_counter()
    res = reproduction_study(quick, progress)
    write_reproduction(res, out_dir, t_start)
    return res


# ----------------------------------------------------------------- rendering
def write_reproduction(res: dict, out_dir: str, t_start: float | None = None) -> None:
    """Figures, report.md, report.html and results.json of :func:`reproduction_study`'s results."""
    import matplotlib

    matplotlib.use("Agg")
    data = res.pop("data")

    def build(folder: str) -> None:
        _write(res, data, folder, t_start)

    replace_folder(out_dir, build, name="reproduction")


def _write(res: dict, data: dict, out_dir: str, t_start: float | None) -> None:
    figures = {"fig08_time_resolved.png": _fig08(data["fig8"]), "fig09_pdf.png": _fig09(data["fig8"]),
               "fig11_road_classes.png": _fig11(res["fig11"]),
               "fig12_pdfs.png": _fig12(res["table3"], data["table3_samples"]),
               "fig13_stiffness_maps.png": _fig_maps(res["maps"]["k1_k3"], "k1", "k3", 13),
               "fig14_damping_maps.png": _fig_maps(res["maps"]["c1_c3"], "c1", "c3", 14)}
    for name, fig in figures.items():
        save_figure(fig, os.path.join(out_dir, name))
    res["wall_time_s"] = time.perf_counter() - t_start if t_start is not None else None
    write_json(os.path.join(out_dir, "results.json"), res)
    doc = _document(res)
    atomic_write_text(os.path.join(out_dir, "report.md"), doc.to_markdown())
    atomic_write_text(os.path.join(out_dir, "report.html"), doc.to_html(out_dir))


def _fig08(fig8: dict):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for ax, (name, d) in zip(axes, fig8.items()):
        t = d["t"]
        ax.fill_between(t, d["mean"] - 3 * d["std"], d["mean"] + 3 * d["std"], color="C0", alpha=0.35,
                        label="gPC mean +- 3 sigma (3 runs)")
        ax.plot(t, d["mc"].T, color="C1", lw=0.3, alpha=0.4)
        ax.plot(t, d["mean"], color="C0", lw=1.2)
        ax.axvline(FIG8_T, color="r", ls="--", lw=0.8)
        ax.set_ylabel(f"{name} uncertain\nhip z acc. (m/s$^2$)")
        ax.legend(loc="upper right", fontsize=7)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle("Seed Fig. 8 analogue: hip vertical acceleration, road C, 60 km/h")
    fig.tight_layout()
    return fig


def _fig09(fig8: dict):
    import matplotlib.pyplot as plt
    from scipy.stats import gaussian_kde

    fig, axes = plt.subplots(1, 3, figsize=(11, 3.4))
    for ax, (name, d) in zip(axes, fig8.items()):
        s, mc_at = d["pdf_samples"], d["mc_at"]
        span = max(np.ptp(s), 1e-9)
        xs = np.linspace(s.min() - 0.2 * span, s.max() + 0.2 * span, 200)
        if np.std(s) > 0:
            ax.plot(xs, gaussian_kde(s)(xs), color="C0", label="gPC surrogate")
        ax.hist(mc_at, bins=15, density=True, color="C1", alpha=0.5, label=f"MC ({mc_at.size})")
        ax.set_title(f"{name}: hip z acc. at t = {FIG8_T} s", fontsize=9)
        ax.set_xlabel("hip vertical acceleration (m/s$^2$)")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("probability density")
    fig.tight_layout()
    return fig


def _fig11(fig11: dict):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    colours = ("#edf8e9", "#c7e9c0", "#fff3b0", "#fdd0a2", "#fdae6b", "#fc9272")
    for (lo, hi, lab), col in zip(COMFORT_BANDS, colours):
        hi = min(hi, 2.5)
        ax.axhspan(lo, hi, color=col, alpha=0.6, zorder=0)
        ax.text(4.45, (lo + hi) / 2, lab, fontsize=7, va="center")
    for j, (name, v) in enumerate(fig11.items()):
        x = np.arange(5) + (j - 1) * 0.12
        ax.errorbar(x, v["mean"], yerr=3 * np.array(v["std"]), fmt="o", capsize=4, label=f"{name} uncertain")
    ax.set_xticks(range(5), list("ABCDE"))
    ax.set_xlabel("ISO 8608 road class")
    ax.set_ylabel("ride index (m/s$^2$), mean +- 3 sigma")
    ax.set_ylim(0, 2.5)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


def _fig12(table3: dict, samples: dict):
    import matplotlib.pyplot as plt
    from scipy.stats import gaussian_kde

    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for ax, names in zip(axes.ravel(), TABLE3_GROUPS):
        for name in names:
            s, sd = samples[name], table3[name]["std"]
            if np.std(s) > 1e-12:
                xs = np.linspace(s.min(), s.max(), 200)
                ax.plot(xs, gaussian_kde(s)(xs), label=f"{name}: sd {sd:.2e}")
            else:
                ax.axvline(table3[name]["mean"], label=f"{name}: sd {sd:.1e}")
        ax.legend(fontsize=8)
        ax.set_xlabel("ride index (m/s$^2$)")
        ax.set_ylabel("probability density")
    fig.suptitle("Seed Fig. 12 analogue: ride-index PDFs, road C, one parameter uncertain at a time")
    fig.tight_layout()
    return fig


def _fig_maps(maps: dict, pa: str, pb: str, number: int):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(12, 7))
    for row, human in enumerate(("nonlinear", "linear")):
        m = maps[human]
        panels = (("mean", m["mean"]), (f"sd, {pa} uncertain", m["sd_" + pa]), (f"sd, {pb} uncertain", m["sd_" + pb]))
        for col, (title, data) in enumerate(panels):
            ax = axes[row, col]
            im = ax.imshow(np.asarray(data).T, origin="lower", extent=MAP_SCALES * 2, aspect="auto", cmap="viridis")
            fig.colorbar(im, ax=ax, label="ride index (m/s$^2$)")
            ax.set_title(f"{human}: {title}", fontsize=9)
            ax.set_xlabel(f"{pa}* (x nominal)")
            ax.set_ylabel(f"{pb}* (x nominal)")
    fig.suptitle(f"Seed Fig. {number} analogue: ride index over {pa}*, {pb}* (road C)")
    fig.tight_layout()
    return fig


def _document(res: dict) -> Document:
    doc = Document("The seed paper's studies on ridegym's model")
    doc.para("Road C (ISO 8608), 60 km/h, the default vehicle (sedan: a large sedan like the paper's CarSim "
             "E-class), the paper's human (Appendix A), rigid seat, full coupling, 50 s with the 5-50 s window, "
             "human parameters Gaussian with sigma = 5 % of the mean, gPC of order 2 by collocation (3 runs per "
             "parameter)" + (" - quick mode: small Monte Carlo and map grids." if res["quick"] else "."))
    doc.para("Tied pairs, as the paper did it: the paper names only k1, k3, c1, c3 among the translational values, "
             "calls k1 the thigh's stiffness and k3 the back's, and its Appendix A gives k1 = k2, k3 = k4, c1 = c2, "
             "c3 = c4. So uncertain k1 moves both thigh springs together (k2 = k1), k3 both backrest springs "
             "(k4 = k3), and likewise c1 and c3, in every study below but the 12-parameter convergence row (where "
             "each value is its own). The torsional values are single springs and dampers.")
    doc.heading("gPC against Monte Carlo")
    doc.table(["parameter", "gPC mean", "gPC sd", "runs", "wall s", "MC mean (95 % CI)", "MC sd (95 % CI)", "runs",
               "wall s"],
              [[k, f"{v['gpc_mean']:.5f}", f"{v['gpc_std']:.3e}", str(v["gpc_runs"]), f"{v['gpc_wall_s']:.2f}",
                f"{v['mc_mean']:.5f} ({v['mc_ci_mean'][0]:.5f}-{v['mc_ci_mean'][1]:.5f})",
                f"{v['mc_std']:.3e} ({v['mc_ci_std'][0]:.3e}-{v['mc_ci_std'][1]:.3e})", str(v["mc_runs"]),
                f"{v['mc_wall_s']:.1f}"] for k, v in res["gpc_vs_mc"].items()])
    doc.heading("Convergence in the order p")
    doc.para("The surrogate's mean and standard deviation settle by p = 2; the leave-one-out error (relative to the "
             "variance of the runs, NaN where the runs just interpolate) falls with p.")
    doc.table(["inputs", "p", "runs", "mean", "sd", "leave-one-out error"],
              [[k, str(r["order"]), str(r["n_runs"]), f"{r['mean']:.5f}", f"{r['std']:.4e}", f"{r['loo_error']:.2e}"]
               for k, rows in res["convergence"].items() for r in rows])
    doc.heading("Table 3: one uncertain parameter at a time (ours against the paper)")
    doc.table(["parameter", "mean", "sd", "paper mean", "paper sd"],
              [[k, f"{v['mean']:.4f}", f"{v['std']:.3e}", f"{v['paper_mean']:.4f}", f"{v['paper_std']:.3e}"]
               for k, v in res["table3"].items()])
    doc.image("fig12_pdfs.png")
    doc.heading("Fig. 11: road classes")
    doc.image("fig11_road_classes.png")
    doc.table(["parameter"] + list("ABCDE"),
              [[k] + [f"{m:.3f} +- {3 * s:.3f}" for m, s in zip(v["mean"], v["std"])] for k, v in res["fig11"].items()])
    doc.heading("Fig. 8-9: time-resolved gPC")
    doc.image("fig08_time_resolved.png")
    doc.image("fig09_pdf.png")
    doc.heading("Fig. 13-14: maps, nonlinear against linear human")
    doc.image("fig13_stiffness_maps.png")
    doc.image("fig14_damping_maps.png")
    doc.heading("Where our findings agree with the paper and where they do not")
    doc.bullets([
        "Agree: gPC with 3 runs reproduces Monte Carlo's mean and standard deviation; the translational stiffness "
        "and damping dominate the spread, the torsional ones are orders of magnitude smaller; the spread grows with "
        "road roughness; stiffer cushions worsen and more damping improves comfort.",
        "Differ: our mean ride index on road C is higher (our sedan is like CarSim's E-class but not it, its "
        "12 Hz wheel hop reaches a rigid seat unfiltered where Wb weighs most, and our ride value is "
        "the BS 6841 root-sum-of-squares of five components); k1 (the thigh pair) matters more than k3 (the back "
        "pair) here (the paper has the opposite); and our nonlinear and linear humans differ by far less than the paper's, because our reference "
        "posture is an exact static equilibrium and the model's geometric nonlinearity is weak at road-C "
        "amplitudes."])
    if res.get("wall_time_s") is not None:
        doc.para(f"Total wall time {res['wall_time_s']:.0f} s.")
    return doc


__all__ = ["PAPER_TABLE3", "TABLE3_GROUPS", "PAPER_TIES", "FIG8_T", "MAP_SCALES", "study_time_resolved",
           "study_gpc_vs_mc", "study_convergence", "study_road_classes", "study_table3", "study_map",
           "reproduction_study", "reproduce", "write_reproduction"]
