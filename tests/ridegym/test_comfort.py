"""BS 6841 / ISO 2631-1 weightings, their digital realisation and the ride values."""

import math

import numpy as np
import pytest
from scipy import signal

from ridegym import comfort

# ISO 2631-1:1997 Tables 3 and 4, weighting factors x 1000 (0.5-80 Hz third-octave bands).
# Wd at 10 Hz is 202 in the standard (the 1/f asymptote); one public transcription has 212.
ISO_TABLES = {
    "Wk": [418, 459, 477, 482, 484, 494, 531, 631, 804, 967, 1039, 1054, 1036, 988, 902, 768, 636, 513,
           405, 314, 246, 186, 132],
    "Wd": [853, 944, 992, 1011, 1008, 968, 890, 776, 642, 512, 409, 323, 253, 202, 161, 125, 100, 80.0,
           63.2, 49.4, 38.8, 29.5, 21.1],
    "Wc": [843, 929, 972, 991, 1000, 1007, 1012, 1017, 1022, 1024, 1013, 974, 891, 776, 647, 512, 409,
           325, 256, 199, 156, 118, 84.4],
    "We": [862, 939, 941, 880, 772, 632, 512, 409, 323, 253, 202, 160, 125, 100, 80.1, 62.5, 50.0, 39.9,
           31.6, 24.7, 19.4, 14.8, 10.5],
}
BANDS = [0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0,
         25.0, 31.5, 40.0, 50.0, 63.0, 80.0]


@pytest.mark.parametrize("name", sorted(ISO_TABLES))
def test_analogue_weighting_matches_standard_table(name):
    H = np.abs(comfort.frequency_response(name, BANDS))
    table = np.array(ISO_TABLES[name]) / 1000
    np.testing.assert_allclose(H, table, rtol=0.01)  # the tables are rounded to 3 digits


def test_wb_against_its_definition():
    """Wb from the BS 6841 factors written out independently (docs/FACTS.md s. 3)."""
    f = np.logspace(-1, 2.3, 200)
    s = 2j * np.pi * f
    w = {i: 2 * np.pi * fi for i, fi in {1: 0.4, 2: 100.0, 3: 16.0, 4: 16.0, 5: 2.5, 6: 4.0}.items()}
    Q = 1 / math.sqrt(2)
    hl = 1 / (1 + w[1] / (Q * s) + (w[1] / s) ** 2) / (1 + s / (Q * w[2]) + (s / w[2]) ** 2)
    av = (1 + s / w[3]) / (1 + s / (0.55 * w[4]) + (s / w[4]) ** 2)
    st = (1 + s / (0.9 * w[5]) + (s / w[5]) ** 2) / (1 + s / (0.95 * w[6]) + (s / w[6]) ** 2) * (w[5] / w[6]) ** 2
    np.testing.assert_allclose(comfort.frequency_response("Wb", f), 1.024 * hl * av * st, rtol=1e-12)
    # BS 6841's Wb peaks near 1.05 between 5 and 8 Hz and is close to ISO's Wk
    fpk = np.linspace(2, 16, 2000)
    Wb = np.abs(comfort.frequency_response("Wb", fpk))
    assert 1.03 < Wb.max() < 1.07 and 5 < fpk[np.argmax(Wb)] < 8


@pytest.mark.parametrize("name", sorted(comfort.WEIGHTINGS))
def test_digital_weighting_tracks_analogue(name):
    f = np.logspace(np.log10(0.5), np.log10(80), 400)
    _, Hd = signal.sosfreqz(comfort.digital_sos(name, 1000.0), worN=f, fs=1000.0)
    err = np.abs(np.abs(Hd) / np.abs(comfort.frequency_response(name, f)) - 1)
    assert err[f <= 31.5].max() < 0.01
    assert err.max() < 0.05


@pytest.mark.parametrize("name,fhz", [("Wb", 1.0), ("Wb", 6.3), ("Wd", 2.0), ("Wc", 12.5), ("We", 0.8),
                                      ("Wk", 40.0)])
def test_sine_weighted_rms(name, fhz):
    fs, amp = 1000.0, 0.7
    t = np.arange(int(60 * fs)) / fs
    y = comfort.weight(amp * np.sin(2 * np.pi * fhz * t), fs, name)
    steady = y[int(20 * fs):]
    rms = math.sqrt(np.mean(steady ** 2))
    assert rms == pytest.approx(amp / math.sqrt(2) * abs(comfort.frequency_response(name, fhz)), rel=0.01)


def test_streaming_filter_equals_offline_weighting():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(3, 5, 2000))
    sw = comfort.StreamingWeighting(1000.0, n=3)
    out = np.stack([sw.step(x[:, :, k]) for k in range(x.shape[2])], axis=-1)
    for i, c in enumerate(comfort.COMPONENTS):
        np.testing.assert_allclose(out[:, i], comfort.weight(x[:, i], 1000.0, c.weighting), rtol=1e-9,
                                   atol=1e-11)
    sw.reset([0])
    assert np.all(sw.state[0] == 0) and np.any(sw.state[1] != 0)


def test_ride_values_combination_and_labels():
    fs = 1000.0
    t = np.arange(int(20 * fs)) / fs
    a = np.zeros((5, t.size))
    a[0] = np.sin(2 * np.pi * 5 * t)
    a[3] = 2 * np.sin(2 * np.pi * 3 * t)
    rss = comfort.ride_index(a, fs, window_s=(5, 20))
    tot = comfort.ride_index(a, fs, window_s=(5, 20), combine="sum")
    c = rss.components
    assert rss.overall == pytest.approx(math.hypot(c["hip_vertical"], c["backrest_fore_aft"]), rel=1e-12)
    assert tot.overall == pytest.approx(c["hip_vertical"] + c["backrest_fore_aft"], rel=1e-12)
    # the backrest factor 0.8 and Wc's gain at 3 Hz
    expect = 0.8 * 2 / math.sqrt(2) * abs(comfort.frequency_response("Wc", 3.0))
    assert c["backrest_fore_aft"] == pytest.approx(expect, rel=0.01)
    assert rss.crest["hip_vertical"] == pytest.approx(math.sqrt(2), rel=0.01)
    # VDV of a sine: (3/8 A^4 T)^(1/4)
    Aw = abs(comfort.frequency_response("Wb", 5.0))
    assert rss.vdv["hip_vertical"] == pytest.approx((3 / 8 * Aw ** 4 * 15) ** 0.25, rel=0.01)
    assert comfort.comfort_label(0.2) == "not uncomfortable"
    assert comfort.comfort_label(0.55) == "a little uncomfortable to fairly uncomfortable"
    assert comfort.comfort_label(3.0) == "extremely uncomfortable"


def test_bad_input():
    with pytest.raises(ValueError, match="unknown weighting 'Wz'"):
        comfort.frequency_response("Wz", 1.0)
    with pytest.raises(ValueError, match="fs="):
        comfort.digital_sos("Wb", 100.0)
    with pytest.raises(ValueError, match="shape"):
        comfort.ride_index(np.zeros((3, 10)), 1000.0)
    with pytest.raises(ValueError, match="holds no sample"):
        comfort.ride_index(np.zeros((5, 100)), 1000.0, window_s=(5, 50))


def test_weighting_state_space_is_the_analogue_weighting_times_the_factor():
    Af, Bf, Cf, Df = comfort.weighting_state_space(exclude_lowpass=False)
    for f in (0.5, 5.0, 40.0):
        s = 2j * np.pi * f
        H = Cf @ np.linalg.solve(s * np.eye(Af.shape[0]) - Af, Bf) + Df
        for i, c in enumerate(comfort.COMPONENTS):
            assert H[i, i] == pytest.approx(c.factor * comfort.frequency_response(c.weighting, f), rel=1e-9)
            assert np.all(np.abs(np.delete(H[i], i)) < 1e-12)  # block diagonal: no cross-talk


def test_one_overall_rule_and_one_band_partition():
    comp = np.array([[0.3, 0.1, 0.2, 0.05, 0.02], [0.0, 0.0, 0.0, 0.0, 0.0]])
    np.testing.assert_allclose(comfort.overall_value(comp, "rss"), np.sqrt((comp ** 2).sum(1)), rtol=1e-15)
    np.testing.assert_allclose(comfort.overall_value(comp, "sum"), comp.sum(1), rtol=1e-15)
    with pytest.raises(ValueError, match="combine='max'"):
        comfort.overall_value(comp, "max")
    edges = [b[0] for b in comfort.COMFORT_BANDS]
    assert edges == [lo for lo, _, _ in comfort.COMFORT_SCALE]  # the standard's lower edges
    assert all(b[1] == n[0] for b, n in zip(comfort.COMFORT_BANDS, comfort.COMFORT_BANDS[1:]))
    p = comfort.band_probabilities([0.1, 0.4, 0.55, 0.9, 1.3, 3.0])
    assert list(p.values()) == [pytest.approx(1 / 6)] * 6
