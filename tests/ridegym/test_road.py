"""ISO 8608 roads: spectra against the class lines, reproducibility, user profiles."""

import numpy as np
import pytest
from scipy import signal

from ridegym import road


@pytest.mark.parametrize("cls", list(road.ROAD_CLASSES))
def test_welch_psd_follows_class_line_per_octave(cls):
    dx = 0.02
    x, z = road.iso8608(cls, 12000.0, dx, seed=3)
    n, G = signal.welch(z, fs=1 / dx, nperseg=2 ** 17)
    # full octave bands inside the generated band 0.01-5 cycle/m, above the Welch resolution
    edges = 0.0125 * 2.0 ** np.arange(9)  # 0.0125 ... 3.2 cycle/m
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (n >= lo) & (n < hi)
        measured = np.trapezoid(G[sel], n[sel])
        expected = np.trapezoid(road.class_psd(cls, n[sel]), n[sel])
        assert measured == pytest.approx(expected, rel=0.20), (cls, lo, hi)


def test_seed_paper_table1_convention():
    """Phi(Omega0 = 1 rad/m) = Gd(n) / (2 pi) = 16e-6 m^3 for class C."""
    n = 1 / (2 * np.pi)
    assert road.class_psd("C", n) / (2 * np.pi) == pytest.approx(16.2e-6, rel=0.01)


def test_roads_are_reproducible_and_seeded():
    a = road.iso8608("C", 500.0, seed=7)[1]
    b = road.iso8608("C", 500.0, seed=7)[1]
    c = road.iso8608("C", 500.0, seed=8)[1]
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    g = road.iso8608("C", 500.0, seed=np.random.default_rng(7))[1]
    np.testing.assert_array_equal(a, g)
    # each class is twice the r.m.s. of the one before (PSD x 4)
    rms = [np.std(road.iso8608(k, 2000.0, seed=1)[1]) for k in "ABCD"]
    np.testing.assert_allclose(np.array(rms[1:]) / rms[:-1], 2.0, rtol=1e-9)


def test_user_profiles(tmp_path):
    b = road.bump(0.05, 0.5, 10.0, 30.0)
    assert b.z.max() == pytest.approx(0.05, rel=1e-3) and b.z[0] == 0.0
    assert road.pothole(0.03, length_m=30.0).z.min() == pytest.approx(-0.03, rel=1e-3)
    f = tmp_path / "p.csv"
    f.write_text("x,z\n0,0\n1,0.01\n2,0.0\n")
    p = road.from_csv(f)
    assert p.x0 == 0.0 and p.z.max() == pytest.approx(0.01)
    with pytest.raises(ValueError, match="strictly increasing"):
        road.from_arrays([0, 2, 1], [0, 0, 0])


def test_bad_road_input():
    with pytest.raises(ValueError, match="unknown ISO 8608 road class 'Z'"):
        road.iso8608("Z", 100.0)
    with pytest.raises(ValueError, match="dx_m"):
        road.iso8608("C", 100.0, dx_m=0.2)


def test_a_user_profile_warns_of_a_step_beyond_the_bump_range_but_not_of_a_hill():
    """A spike or step of more than 0.3 m within 2 m warns (the half-car has no bump stops); a 4 m rise over
    160 m (a 2.5 % grade) does not. The fuzz run's case: a profile on a grid finer than the 2 m window's
    length in points (a 1 nm grid) still warns (scipy's running maximum overflowed on such a window)."""
    import warnings

    for x, z, dx, warns in (([0, 100, 100.5, 101, 200], [0, 0, 1000.0, 0, 0], None, True),
                            ([0, 160], [0, 4.0], None, False),
                            ([0, 1e-7, 2e-7], [0, 3000.0, -100.0], 1e-9, True)):
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            road.from_arrays(x, z, dx_m=dx)
        assert bool([m for m in w if "rises or drops" in str(m.message)]) == warns, (x, z)
