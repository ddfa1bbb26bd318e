"""The plant against the real thing: vehicle modes, the floor spectrum, the occupants' apparent mass.

    python examples/plant.py [--out DIR]   (default: the current folder; docs/figures is the shipped one)

Prints the mode table of every vehicle preset and writes two figures:

* ``floor_psd_sedan.png``: PSD of the floor's vertical and fore-aft acceleration under the seat of
  the sedan on road C at 60 km/h (rigid seat, seed's human, 100 s), its peaks marked, next to the
  textbook set's;
* ``apparent_mass.png``: modulus and phase of the normalised vertical apparent mass of both human
  presets against Fairley & Griffin's mean (their one-mass fit), and of scaled occupants at 55, 75
  and 100 kg, with the fit's residual.
"""

import argparse
import os

import numpy as np
from scipy import signal

from ridegym import human, simulate, vehicle
from ridegym.files import save_figure
from ridegym.progress import heartbeat


def mode_tables() -> None:
    for name in vehicle.PRESETS:
        print(f"{name}:")
        for m in vehicle.modes(name):
            print(f"  {m.name:<16s} {m.frequency_hz:7.3f} Hz undamped, {m.damped_frequency_hz:7.3f} Hz damped, "
                  f"damping ratio {m.damping_ratio:.3f}")


def floor_psd(out: str) -> None:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for name, style in (("sedan", "-"), ("textbook", "--")):
        r = simulate(road="C", speed_kmh=60.0, duration_s=100.0, window_s=(5.0, 100.0), vehicle=name)
        fs = 1.0 / r.config["dt_s"]
        sel = r.t >= 5.0
        for ax, row, label in zip(axes, (0, 1), ("vertical", "fore-aft")):
            f, p = signal.welch(r.floor_acceleration[0, row, sel], fs=fs, nperseg=8192)
            keep = (f >= 0.3) & (f <= 30.0)
            f, p = f[keep], p[keep]
            ax.loglog(f, p, style, label=f"{name}")
            if name == "sedan":
                peaks, _ = signal.find_peaks(np.log(p), prominence=1.0, distance=20)
                for k in peaks[np.argsort(p[peaks])[-3:]]:
                    ax.annotate(f"{f[k]:.1f} Hz", (f[k], p[k]), textcoords="offset points", xytext=(4, 6),
                                fontsize=8)
                    ax.plot(f[k], p[k], "kv", ms=5)
            ax.set_title(f"floor {label} acceleration under the seat")
            ax.set_xlabel("frequency (Hz)")
            ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("PSD ((m/s$^2$)$^2$/Hz)")
    axes[0].legend()
    fig.suptitle("road C, 60 km/h, rigid seat, seed's human (Welch, 8192-point segments)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "floor_psd_sedan.png"))


def apparent_mass_figure(out: str) -> None:
    import matplotlib.pyplot as plt

    f = np.geomspace(0.5, 20.0, 300)
    target = human.fairley_griffin_1989(f)
    ff = human.FIT_FREQUENCIES_HZ
    fit = human.fit_apparent_mass(ff, human.fairley_griffin_1989(ff))
    curves = [("Fairley & Griffin 1989 mean (one-mass fit)", target, dict(color="k", lw=3, alpha=0.35))]
    curves.append(("bae-kang (seed, Appendix A)", human.normalised_apparent_mass(f, human.preset("bae-kang")),
                   dict(color="C0")))
    curves.append(("fairley-griffin (fitted)", human.normalised_apparent_mass(f, human.preset("fairley-griffin")),
                   dict(color="C1")))
    for mass, ls in ((55.0, ":"), (75.0, "-."), (100.0, "--")):
        h = human.scaled(mass, None, "fairley-griffin")
        curves.append((f"fairley-griffin scaled to {mass:g} kg", human.normalised_apparent_mass(f, h),
                       dict(color="C3", ls=ls, lw=1)))
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for label, m, kw in curves:
        a1.semilogx(f, np.abs(m), label=label, **kw)
        a2.semilogx(f, np.degrees(np.angle(m)), **kw)
    a1.set_ylabel("normalised apparent mass (-)")
    a2.set_ylabel("phase (deg)")
    a2.set_xlabel("frequency (Hz)")
    a1.set_title(f"vertical apparent mass, normalised at 0.5 Hz; fit residual: modulus r.m.s. "
                 f"{fit.residual_modulus:.4f}, phase r.m.s. {fit.residual_phase_deg:.2f} deg", fontsize=8)
    a1.legend(fontsize=7)
    for ax in (a1, a2):
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    save_figure(fig, os.path.join(out, "apparent_mass.png"))
    print(f"fairley-griffin fit: modulus r.m.s. {fit.residual_modulus:.4f}, phase r.m.s. "
          f"{fit.residual_phase_deg:.3f} deg; modes " + ", ".join(
              f"{fd:.2f} Hz (zeta {z:.2f})" for fd, z in zip(fit.modes.damped_frequencies_hz, fit.modes.damping_ratios)))


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=".", help="folder for the figures (default: the current folder; the docs' "
                                               "own are in docs/figures)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    mode_tables()
    floor_psd(args.out)
    apparent_mass_figure(args.out)


if __name__ == "__main__":
    with heartbeat("examples/plant.py"):  # a line every 10 s of silence in a log
        main()
