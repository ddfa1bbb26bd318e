"""Rerun the fit behind the ``fairley-griffin`` human preset and print what to store.

    python tools/fit_human.py

Fits the 12 stiffness and damping values of the seed's human (masses and geometry kept) to the mean
normalised apparent mass of Fairley & Griffin (1989) over ``ridegym.human.FIT_FREQUENCIES_HZ``
(scipy.optimize.least_squares on modulus and phase) and prints the values, the residual and the
fitted model's modes. ``ridegym.human.occupants._FAIRLEY_GRIFFIN_VALUES`` holds the printed values;
tests/ridegym/test_human.py checks that they still come out of the fit.
"""

from ridegym import human


def main() -> None:
    f = human.FIT_FREQUENCIES_HZ
    fit = human.fit_apparent_mass(f, human.fairley_griffin_1989(f))
    print("fitted values (SI):")
    for k, v in fit.values.items():
        base = getattr(human.HumanParams(), k)
        print(f"  {k:<4s} {v:12.5g}   ({v / base:5.2f} x the seed's {base:g})")
    print(f"residual over {f[0]:g}-{f[-1]:g} Hz ({f.size} points): modulus r.m.s. {fit.residual_modulus:.4f} "
          f"(normalised), phase r.m.s. {fit.residual_phase_deg:.3f} deg; optimiser: {fit.message}")
    m = fit.modes
    print("undamped natural frequencies (rigid seat): " + ", ".join(f"{x:.2f}" for x in m.frequencies_hz) + " Hz")
    print("underdamped modes: " + ", ".join(f"{fd:.2f} Hz (zeta {z:.2f})"
                                           for fd, z in zip(m.damped_frequencies_hz, m.damping_ratios)))


if __name__ == "__main__":
    main()
