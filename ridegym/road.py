"""Road profiles: ISO 8608 random roads, flat, bump, pothole, user profiles.

ISO 8608 gives the one-sided displacement PSD ``Gd(n) = Gd(n0) (n / n0)^-2``
with ``n0 = 0.1 cycle/m`` and class geometric means ``Gd(n0)`` below (m^3).
In angular spatial frequency Omega = 2 pi n, ``Phi(Omega) = Gd(n) / (2 pi)``;
at Omega0 = 1 rad/m that is the seed paper's Table 1 (1, 4, 16, 64, 256 e-6 m^3
for A-E).

Random roads are the seed's sum of sinusoids (Eq. 5) with uniform random
phases, ``z(x) = sum_i A_i cos(Omega_i x + phi_i)``, ``A_i = sqrt(2 Phi(Omega_i)
dOmega)`` so that the variance in each band equals the PSD's integral, over
0.02 pi <= Omega <= 10 pi rad/m (0.01 to 5 cycle/m). The frequencies are the
harmonics of the profile's (padded) length, which lets the sum be evaluated
exactly on the grid by one inverse FFT instead of N sines per point.
"""

from __future__ import annotations

import io
import math
import os
import warnings
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .checks import is_number, number, numeric_array

ROAD_CLASSES: dict[str, float] = {
    "A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6,
    "E": 4096e-6, "F": 16384e-6, "G": 65536e-6, "H": 262144e-6,
}
"""ISO 8608 class geometric means of Gd(n0), m^3 (n0 = 0.1 cycle/m)."""

N0 = 0.1  # cycle/m
OMEGA_MIN = 0.02 * math.pi  # rad/m, seed section 2.2
OMEGA_MAX = 10.0 * math.pi
BUMP_MAX_M = 0.3  # documented range of bump and pothole heights (and of any user profile's relief)
MAX_CSV_BYTES = 256 * 1024 ** 2  # a road CSV larger than this is refused before it is parsed
MAX_ROAD_POINTS = 50_000_000
"""The most heights one profile may hold (400 MB; 1,000 km at 0.02 m): a longer or finer one is refused
before it is allocated, with the count it would need."""


def _points(what: str, length_m: float, dx_m: float) -> int:
    """The number of grid heights of ``length_m`` at ``dx_m`` (both checked), at most :data:`MAX_ROAD_POINTS`."""
    for name, v in (("length_m", length_m), ("dx_m", dx_m)):
        if not (is_number(v) and math.isfinite(v) and v > 0):
            raise ValueError(f"{what} {name}={v!r} must be a finite number > 0 (m)")
    n = math.ceil(length_m / dx_m) + 1
    if n > MAX_ROAD_POINTS:
        raise ValueError(f"{what}: {length_m:g} m at dx_m={dx_m:g} m is {n:.3g} heights, more than the limit of "
                         f"{MAX_ROAD_POINTS:.0e}: use a coarser dx_m (0.02-0.05 m resolves the ISO 8608 band) or "
                         f"a shorter road")
    return int(n)


def _relief_warning(name: str, z: np.ndarray, dx_m: float, window_m: float = 2.0) -> None:
    """Warn where a profile rises or drops by more than the documented bump range within ``window_m`` (a step,
    a spike or a bump the half-car, which has no bump stops, is not valid for); grades and hills pass."""
    from scipy.ndimage import maximum_filter1d, minimum_filter1d

    w = max(2, min(int(round(window_m / dx_m)) + 1, 2 * z.size + 1))  # scipy's filter overflows on a huge window
    relief = float(np.max(maximum_filter1d(z, w) - minimum_filter1d(z, w))) if z.size > 1 else 0.0
    if relief > BUMP_MAX_M:
        warnings.warn(f"road {name!r} rises or drops {relief:g} m within {window_m:g} m, beyond the documented "
                      f"range of {BUMP_MAX_M} m for steps and bumps: results there are not physical", stacklevel=3)


LEAD_IN_M = 10.0  # random roads fade in over this distance, from 1 m past the front wheel's start


@dataclass(frozen=True)
class RoadProfile:
    """A road height profile on a uniform grid: ``z[k]`` at ``x0 + k dx`` (m)."""

    z: np.ndarray
    dx: float
    x0: float = 0.0
    name: str = "profile"

    def __post_init__(self) -> None:
        z = np.asarray(self.z, dtype=float)
        if z.ndim != 1 or z.size < 2:
            raise ValueError(f"road profile needs a 1-D array of >= 2 heights, got shape {z.shape}")
        if not np.all(np.isfinite(z)):
            raise ValueError("road profile heights must be finite")
        if not (math.isfinite(self.dx) and self.dx > 0):
            raise ValueError(f"road grid step dx={self.dx!r} must be > 0 m")
        object.__setattr__(self, "z", z)

    @property
    def x(self) -> np.ndarray:
        return self.x0 + self.dx * np.arange(self.z.size)

    @property
    def length(self) -> float:
        return self.dx * (self.z.size - 1)


def check_class(road: object, what: str = "road", flat: bool = True) -> str:
    """An ISO 8608 class letter, upper case (or ``"flat"`` where ``flat`` allows it); ValueError naming ``what``,
    the bad value and the classes. The one road-class rule of the environments, the studies and the CLI."""
    if isinstance(road, str) and flat and road.lower() == "flat":
        return "flat"
    key = str(road).upper() if isinstance(road, str) else None
    if key not in ROAD_CLASSES:
        raise ValueError(f"{what}={road!r} is not an ISO 8608 road class: choose one of {', '.join(ROAD_CLASSES)}"
                         + (" or 'flat'" if flat else ""))
    return key


def check_classes(roads: str | Iterable[str], what: str = "roads", flat: bool = False) -> list[str]:
    """A non-empty list of classes (each as :func:`check_class`; a string is its letters, ``"CDE"``)."""
    items = ["flat"] if flat and isinstance(roads, str) and roads.lower() == "flat" else list(roads)
    out, bad = [], []
    for r in items:
        try:
            out.append(check_class(r, what, flat))
        except ValueError:
            bad.append(r)
    if bad or not items:
        raise ValueError(f"{what} {bad or list(items)!r}: choose ISO 8608 classes from {', '.join(ROAD_CLASSES)}"
                         + (" or 'flat'" if flat else ""))
    return out


def class_psd(road_class: str, n: ArrayLike) -> np.ndarray:
    """ISO 8608 class line Gd(n) (m^3) at spatial frequencies ``n`` (cycle/m)."""
    return _gd0(road_class) * (np.asarray(n, float) / N0) ** -2.0


def _gd0(road_class: str) -> float:
    key = str(road_class).upper()
    if key not in ROAD_CLASSES:
        raise ValueError(f"unknown ISO 8608 road class {road_class!r}; choose one of "
                         f"{', '.join(ROAD_CLASSES)} (or 'flat')")
    return ROAD_CLASSES[key]


def class_bounds(road_class: str) -> tuple[float, float]:
    """The class's Gd(n0) bounds (m^3): half and twice its geometric mean (ISO 8608 Table 1; class A has
    no lower bound in the standard, here the same factor is used)."""
    g = _gd0(road_class)
    return 0.5 * g, 2.0 * g


def iso8608(road_class: str, length_m: float, dx_m: float = 0.02, seed: int | np.random.Generator | None = None,
            omega_min: float = OMEGA_MIN, omega_max: float = OMEGA_MAX,
            gd0: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A random ISO 8608 road of class A-H: ``(x, z)`` in metres.

    ``seed``: int, None or a numpy Generator (the random phases). ``gd0``: the road's Gd(n0), m^3
    (None: the class's geometric mean, :data:`ROAD_CLASSES`; a road anywhere inside the class lies
    between half and twice it, :func:`class_bounds`); the same seed gives the same phases, so only the
    amplitude changes, as ``sqrt(gd0)``. The band
    [omega_min, omega_max] (rad/m) is the seed paper's by default; ``dx_m``
    must resolve omega_max (dx < pi / omega_max).
    """
    if gd0 is None:
        gd0 = _gd0(road_class)
    else:
        _gd0(road_class)
        if not (math.isfinite(gd0) and gd0 > 0):
            raise ValueError(f"gd0={gd0!r} must be > 0 m^3")
    if not (math.isfinite(length_m) and length_m > 0):
        raise ValueError(f"road length {length_m!r} must be > 0 m")
    if not (math.isfinite(dx_m) and 0 < dx_m < math.pi / omega_max):
        raise ValueError(f"dx_m={dx_m!r} must be in (0, {math.pi / omega_max:.4g}) m to resolve "
                         f"omega_max={omega_max:.4g} rad/m")
    if not 0 < omega_min < omega_max:
        raise ValueError(f"need 0 < omega_min < omega_max, got {omega_min}, {omega_max}")
    n_pts = _points(f"road class {road_class}", length_m, dx_m)
    rng = np.random.default_rng(seed)
    # the synthesis period must exceed the road so that the sum does not repeat
    nfft = 1 << int(math.ceil(math.log2(max(n_pts, 2.0 * math.pi / (omega_min * dx_m)))))
    k = np.arange(nfft // 2 + 1)
    omega = 2.0 * math.pi * k / (nfft * dx_m)
    d_omega = 2.0 * math.pi / (nfft * dx_m)
    band = (omega >= omega_min) & (omega <= omega_max)
    phi = gd0 * (omega[band] / (2.0 * math.pi * N0)) ** -2.0 / (2.0 * math.pi)
    amp = np.sqrt(2.0 * phi * d_omega)
    spec = np.zeros(k.size, dtype=complex)
    phases = rng.uniform(0.0, 2.0 * math.pi, size=int(band.sum()))
    spec[band] = 0.5 * nfft * amp * np.exp(1j * phases)
    z = np.fft.irfft(spec, n=nfft)[:n_pts]
    x = dx_m * np.arange(n_pts)
    return x, z


def flat(length_m: float, dx_m: float = 0.05) -> RoadProfile:
    """A perfectly flat road."""
    return RoadProfile(np.zeros(_points("flat road", length_m, dx_m)), dx_m, name="flat")


def bump(height_m: float = 0.05, width_m: float = 0.5, position_m: float = 20.0,
         length_m: float = 100.0, dx_m: float = 0.01) -> RoadProfile:
    """A single raised-cosine bump (negative ``height_m``: a pothole) on a flat road.

    Documented range: |height_m| <= 0.3 m (a speed hump is 0.05-0.1 m); beyond it a warning says
    that the vehicle model (tyres that never leave the road but for their load, no bump stops) is
    outside its validity."""
    if not (is_number(height_m) and math.isfinite(height_m)):
        raise ValueError(f"bump height_m={height_m!r} must be a finite number of metres")
    if abs(height_m) > BUMP_MAX_M:
        warnings.warn(f"bump height_m={height_m:g} m is beyond the documented range |height| <= {BUMP_MAX_M} m: "
                      f"the half-car has no bump stops, so results there are not physical", stacklevel=2)
    if not (is_number(width_m) and math.isfinite(width_m) and width_m > 0):
        raise ValueError(f"bump width_m={width_m!r} must be a finite number > 0 (m)")
    n = _points("bump", length_m, dx_m)
    if not (is_number(position_m) and 0 <= position_m <= length_m - width_m):
        raise ValueError(f"bump position_m={position_m!r} must lie in [0, {length_m - width_m:g}] m")
    x = dx_m * np.arange(n)
    u = (x - position_m) / width_m
    z = np.where((u >= 0) & (u <= 1), 0.5 * height_m * (1 - np.cos(2 * np.pi * u)), 0.0)
    return RoadProfile(z, dx_m, name="bump" if height_m >= 0 else "pothole")


def pothole(depth_m: float = 0.05, **kw) -> RoadProfile:
    """A single raised-cosine pothole of ``depth_m`` (> 0)."""
    return bump(-abs(depth_m), **kw)


def from_arrays(x: ArrayLike, z: ArrayLike, dx_m: float | None = None, name: str = "user") -> RoadProfile:
    """A user profile from increasing ``x`` (m) and heights ``z`` (m), resampled to a uniform grid."""
    x = numeric_array("road x", x)
    z = numeric_array("road z", z)
    if x.shape != z.shape or x.ndim != 1 or x.size < 2:
        raise ValueError(f"x and z must be 1-D arrays of equal length >= 2, got {x.shape}, {z.shape}")
    if np.any(np.diff(x) <= 0):
        raise ValueError("road x must be strictly increasing")
    if dx_m is None:  # the data's own finest spacing, at most 5 cm and at least 1 mm (the tyre's footprint)
        dx = min(max(float(np.min(np.diff(x))), 1e-3), 0.05)
    else:
        dx = number("dx_m", dx_m, 0, 0.05, low_open=True, unit="m (the grid step; 0.05 m at most)")
    n = _points(f"road {name!r}", float(x[-1] - x[0]), dx)
    xs = x[0] + dx * np.arange(n)
    xs = xs[xs <= x[-1] + 1e-12 * max(1.0, abs(x[-1]))]
    zs = np.interp(xs, x, z)
    _relief_warning(name, zs, dx)
    return RoadProfile(zs, dx, x0=float(x[0]), name=name)


def from_csv(path: str | os.PathLike, name: str | None = None) -> RoadProfile:
    """A user profile from a CSV file of two columns, x and z in metres (a header line is allowed)."""
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_CSV_BYTES + 1)
        if len(raw) > MAX_CSV_BYTES:
            raise ValueError(f"road CSV {path} is larger than {MAX_CSV_BYTES / 2**20:g} MiB")
        text = raw.decode("utf-8")
        if "\x00" in text:
            raise UnicodeDecodeError("utf-8", raw, 0, 1, "a NUL byte: a binary file")
        data = np.genfromtxt(io.StringIO(text), delimiter=",", comments="#")
    except OSError as e:
        raise ValueError(f"cannot read road CSV {path}: {e}") from None
    except UnicodeDecodeError as e:
        raise ValueError(f"road CSV {path} is not a UTF-8 text file of two columns x,z (m): {e.reason}") from None
    if data.ndim == 2 and np.all(np.isnan(data[0])):
        data = data[1:]
    if data.ndim != 2 or data.shape[1] < 2:
        raise ValueError(f"road CSV {path} must have two columns x,z (m)")
    return from_arrays(data[:, 0], data[:, 1], name=name or os.path.basename(str(path)))


def random_profile(road_class: str, length_m: float, seed: int | np.random.Generator | None = None,
                   dx_m: float = 0.02) -> RoadProfile:
    """:func:`iso8608` as a :class:`RoadProfile`."""
    x, z = iso8608(road_class, length_m, dx_m, seed)
    return RoadProfile(z, dx_m, name=f"ISO 8608 {str(road_class).upper()}")


def fade_in(z: ArrayLike, dx_m: float, wheelbase_m: float, lead_in_m: float = LEAD_IN_M) -> np.ndarray:
    """Heights ``z`` (m, from x = 0 at spacing ``dx_m``) faded in with a raised cosine.

    The profile is zero up to 1 m past the front wheel's start (``wheelbase_m``
    from x = 0, where the rear wheel starts) and reaches full height ``lead_in_m``
    later, so a run starts from static equilibrium. The simulator and the
    environments both fade random roads in through this function.
    """
    z = np.asarray(z, float)
    x = dx_m * np.arange(z.size)
    u = np.clip((x - wheelbase_m - 1.0) / lead_in_m, 0.0, 1.0)
    return z * 0.5 * (1 - np.cos(np.pi * u))


__all__ = ["ROAD_CLASSES", "N0", "OMEGA_MIN", "OMEGA_MAX", "BUMP_MAX_M", "MAX_CSV_BYTES", "MAX_ROAD_POINTS",
           "LEAD_IN_M", "RoadProfile", "check_class", "check_classes", "class_psd", "class_bounds", "iso8608",
           "flat", "bump", "pothole", "from_arrays", "from_csv", "random_profile", "fade_in"]
