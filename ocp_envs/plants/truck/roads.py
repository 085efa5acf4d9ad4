"""Road profiles of the planar truck: height ``z(s)`` [m] over the travelled distance ``s`` [m].

Two kinds of road, both with the same interface (:class:`RoadProfile`): the height ``z(s)``
[m], its slope ``dz/ds`` [-], and the four wheel inputs of a truck at constant speed ``v``
[m/s] on a time grid (:meth:`RoadProfile.wheel_inputs`), the disturbance signal ``w`` of an env:

    w(t) = (z(v t), v z'(v t), z(v t - b), v z'(v t - b)),     b = wheelbase = 5.0 m,

front wheel first. The front wheel is at ``s = 0`` at ``t = 0``; the road is level (``z = 0``)
for ``s <= 0``, so the rear wheel, ``b`` behind, sees 0 until ``t = b / v``.

- :class:`CosineBump`: the canonical single bump of height ``h`` (0.05 m) and length ``L``
  (1 m) starting at ``s0`` (5 m)::

      z(s) = (h / 2) (1 - cos(2 pi (s - s0) / L))   for s0 <= s <= s0 + L,   else 0,
      z'(s) = (pi h / L) sin(2 pi (s - s0) / L)      on the bump,             else 0,

  evaluated in closed form (no sampling), any speed in (0, 40] m/s.

- :func:`iso8608_road`: a seeded random road of an ISO 8608 class, sampled on a uniform grid
  (:class:`SampledRoad`: linear interpolation of the height samples and, separately, of the
  exact slope samples), speeds 10-25 m/s. ISO 8608 describes a road by its one-sided
  displacement PSD [m^3 = m^2 / (cycles/m)]::

      G_d(n) = G_d(n0) (n / n0)^(-w),   n0 = 0.1 cycles/m,   w = 2,

  with ``G_d(n0)`` the geometric mean of the class (:data:`ISO8608_CLASSES`: A 16e-6, B 64e-6,
  C 256e-6, D 1024e-6 m^3, each class a factor 4 above the previous one, up to H).

  Method (a sum of cosines with random phases, evaluated by an inverse FFT): on a period
  ``P = N ds`` at least as long as the road, the spatial frequencies are ``n_k = k / P``; every
  ``n_k`` in the band ``[n_min, n_max]`` gets one cosine of amplitude
  ``A_k = sqrt(2 int G_d dn)`` (the integral over the bin ``n_k +- 1/(2P)``, clipped to the band,
  in closed form for ``w = 2``) and a phase drawn uniformly from ``[0, 2 pi)``::

      z_raw(s) = sum_k A_k cos(2 pi n_k s + phi_k),   z_raw'(s) = -sum_k 2 pi n_k A_k sin(...),

  so the variance of ``z_raw`` over the period is exactly ``int_band G_d dn``, and the PSD a
  Welch estimate sees is ``G_d`` smoothed over its resolution. The amplitudes are deterministic
  (only the phases are random): the standard's smooth PSD, not a Rayleigh-scattered one. The
  phases come from a ``numpy.random.Generator`` only (a seed gives ``default_rng(seed)``), so a
  seed reproduces the road bit for bit.

  Band (:data:`ISO8608_BAND`, 0.011-2.83 cycles/m, wavelengths 91 m to 0.35 m): the truck's
  band of interest is 0.7-16 Hz at 10-25 m/s, i.e. spatial frequencies ``f / v`` from
  0.7 / 25 = 0.028 to 16 / 10 = 1.6 cycles/m; the band covers that with margin (a factor 2.5 below,
  1.8 above); its edges are those of the octaves centred on 0.0156 and 2 cycles/m (edges a
  factor sqrt(2) either side). At 10-25 m/s it excites 0.11-71 Hz. Longer waves only tilt the truck
  slowly (quasi-static), shorter ones are filtered by the tyre's contact patch.

  Fade-in: the truck starts at rest on a level road: the raw profile is multiplied by the ramp
  ``r(s) = (1 - cos(pi s / s_f)) / 2`` on ``0 <= s <= s_f`` (1 beyond, ``s_f`` = 5 m by
  default), so ``z(0) = z'(0) = 0`` and the profile is continuously differentiable at ``s = 0``;
  the slope samples are those of ``r z_raw`` (``r' z_raw + r z_raw'``), exact at the grid.

  Grid: ``ds`` = 0.02 m by default (at most 0.1 m, below the 0.177 m that Nyquist allows for
  2.83 cycles/m): the shortest wave, 0.35 m, has 17 samples, so linear interpolation between the
  samples is within 1.6 % of the cosine's amplitude (``1 - cos(pi ds n_max)``).

Units: SI throughout (m, m/s, s, cycles/m for spatial frequency).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.fft

from ocp_envs.core.validation import check_int, check_number

WHEELBASE = 5.0
"""Distance between the truck's front and rear axle [m] (docs/models/truck.md)."""

N0 = 0.1
"""ISO 8608 reference spatial frequency ``n0`` [cycles/m]."""

WAVINESS = 2.0
"""ISO 8608 exponent ``w`` of ``G_d(n) = G_d(n0) (n / n0)^(-w)`` [-]."""

ISO8608_CLASSES: dict[str, float] = {c: 16e-6 * 4.0**k for k, c in enumerate("ABCDEFGH")}
"""ISO 8608 road classes: the geometric mean ``G_d(n0)`` of each class [m^3] (A 16e-6, B 64e-6,
C 256e-6, D 1024e-6, E 4096e-6, F 16384e-6, G 65536e-6, H 262144e-6; class k spans a factor 4
around its mean, i.e. a factor 2 either side)."""

ISO8608_BAND = (0.011, 2.83)
"""Spatial-frequency band of the random roads [cycles/m] (module docstring: why)."""

ISO8608_SPEEDS = (10.0, 25.0)
"""Speeds the random roads are made for [m/s]: the band covers the truck's 0.7-16 Hz there."""

BUMP_SPEEDS = (0.0, 40.0)
"""Speeds allowed on the bump road [m/s], ``(0, 40]``."""

MAX_ROAD_LENGTH = 20_000.0
FADE_LENGTH = 5.0
"""[m] The random road's default fade-in from level ground (``iso8608_road``)."""
"""Longest random road [m] (20 km: 1e6 samples at 0.02 m)."""


class RoadProfile:
    """A road's height ``z(s)`` [m] and slope ``dz/ds`` [-] over the distance ``s`` [m].

    Subclasses implement :meth:`height` and :meth:`slope` (vectorised over ``s``, 0 for
    ``s <= 0``) and set :attr:`speed_range`; :meth:`wheel_inputs` is the same for every road.
    """

    speed_range: tuple[float, float] = BUMP_SPEEDS
    """Allowed speeds ``(low, high]`` [m/s] for :meth:`wheel_inputs`."""

    speed_low_open: bool = True
    """Whether ``speed_range``'s lower end is excluded (the bump: ``v > 0``)."""

    length: float = math.inf
    """Distance the profile is defined over [m] (``inf``: everywhere)."""

    def height(self, s: np.ndarray | float) -> np.ndarray:
        """Road height ``z(s)`` [m] at distances ``s`` [m] (array of the shape of ``s``)."""
        raise NotImplementedError

    def slope(self, s: np.ndarray | float) -> np.ndarray:
        """Road slope ``dz/ds(s)`` [-] at distances ``s`` [m] (array of the shape of ``s``)."""
        raise NotImplementedError

    def check_speed(self, v: object) -> float:
        """``v`` [m/s] as a float if this road allows it, else ``ValueError``."""
        low, high = self.speed_range
        return check_number("speed v [m/s]", v, low, high, low_open=self.speed_low_open)

    def wheel_inputs(
        self, v: float, dt: float, n_steps: int, wheelbase: float = WHEELBASE
    ) -> np.ndarray:
        """The road under both axles on the time grid ``t_k = k dt``, ``k = 0..n_steps``.

        Returns an array of shape ``(n_steps + 1, 4)``, columns ``(z_front [m], zd_front [m/s],
        z_rear [m], zd_rear [m/s])``: ``z(v t)``, ``v z'(v t)``, ``z(v t - wheelbase)``,
        ``v z'(v t - wheelbase)``, with the front axle at ``s = 0`` at ``t = 0`` and the road
        level before it starts (``z = 0`` for ``s <= 0``). The rear row is the front row delayed
        by exactly ``wheelbase / v`` [s] (both evaluate the same function of ``s``). Assumes a
        constant speed ``v`` [m/s]; ``dt`` [s] > 0; the front axle must stay on the road's
        defined length.
        """
        v = self.check_speed(v)
        dt = check_number("dt [s]", dt, 0.0, 10.0, low_open=True)
        n_steps = check_int("n_steps", n_steps, 0, 100_000_000)
        wheelbase = check_number("wheelbase [m]", wheelbase, 0.0, 100.0, low_open=True)
        s_front = v * dt * np.arange(n_steps + 1, dtype=np.float64)
        if s_front[-1] > self.length:
            raise ValueError(
                f"the front axle travels v * dt * n_steps = {s_front[-1]:g} m, beyond the road's "
                f"length {self.length:g} m: make a longer road"
            )
        s_rear = s_front - wheelbase
        out = np.empty((n_steps + 1, 4))
        out[:, 0] = self.height(s_front)
        out[:, 1] = v * self.slope(s_front)
        out[:, 2] = self.height(s_rear)
        out[:, 3] = v * self.slope(s_rear)
        return out


def _check_distances(s: np.ndarray | float, length: float) -> np.ndarray:
    """``s`` [m] as a float array of finite distances at most ``length``, else ``ValueError``."""
    a = np.asarray(s, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError("road distances s must be finite")
    if a.size and float(np.max(a)) > length:
        raise ValueError(
            f"road distance s = {float(np.max(a)):g} m is beyond the road's length {length:g} m"
        )
    return a


def cosine_bump_height(
    s: np.ndarray | float, h: float = 0.05, L: float = 1.0, s0: float = 5.0
) -> np.ndarray:
    """Height [m] of the cosine bump ``(h/2)(1 - cos(2 pi (s - s0)/L))`` on ``[s0, s0 + L]``, else
    0, at distances ``s`` [m]; ``h`` [m] height, ``L`` [m] length, ``s0`` [m] start."""
    h, L, s0 = _check_bump(h, L, s0)
    a = _check_distances(s, math.inf)
    on = (a >= s0) & (a <= s0 + L)
    return np.where(on, 0.5 * h * (1.0 - np.cos(2.0 * math.pi * (a - s0) / L)), 0.0)


def cosine_bump_slope(
    s: np.ndarray | float, h: float = 0.05, L: float = 1.0, s0: float = 5.0
) -> np.ndarray:
    """Slope dz/ds [-] of :func:`cosine_bump_height`: ``(pi h / L) sin(2 pi (s - s0) / L)`` on the
    bump, else 0 (continuous: 0 at both ends)."""
    h, L, s0 = _check_bump(h, L, s0)
    a = _check_distances(s, math.inf)
    on = (a >= s0) & (a <= s0 + L)
    return np.where(on, math.pi * h / L * np.sin(2.0 * math.pi * (a - s0) / L), 0.0)


def _check_bump(h: object, L: object, s0: object) -> tuple[float, float, float]:
    """The bump's ``h`` in (0, 0.5] m, ``L`` in (0, 100] m, ``s0`` in [0, 10 km], else
    ``ValueError`` (``s0 >= 0``: the front axle starts on level road at ``s = 0``)."""
    return (
        check_number("bump height h [m]", h, 0.0, 0.5, low_open=True),
        check_number("bump length L [m]", L, 0.0, 100.0, low_open=True),
        check_number("bump start s0 [m]", s0, 0.0, 10_000.0),
    )


@dataclass(frozen=True)
class CosineBump(RoadProfile):
    """The single cosine bump (module docstring), in closed form; any speed in (0, 40] m/s.

    Defaults: the canonical bump, 0.05 m high and 1 m long, starting 5 m ahead of the front axle.
    """

    h: float = 0.05
    """Bump height [m]."""
    L: float = 1.0
    """Bump length along the road [m]."""
    s0: float = 5.0
    """Distance of the bump's start from the front axle's start [m]."""

    def __post_init__(self) -> None:
        h, L, s0 = _check_bump(self.h, self.L, self.s0)
        object.__setattr__(self, "h", h)
        object.__setattr__(self, "L", L)
        object.__setattr__(self, "s0", s0)

    def height(self, s: np.ndarray | float) -> np.ndarray:
        """Bump height [m] at ``s`` [m]."""
        return cosine_bump_height(s, self.h, self.L, self.s0)

    def slope(self, s: np.ndarray | float) -> np.ndarray:
        """Bump slope [-] at ``s`` [m]."""
        return cosine_bump_slope(s, self.h, self.L, self.s0)

    @property
    def area(self) -> float:
        """``int z ds`` over the bump [m^2]: ``h L / 2``."""
        return 0.5 * self.h * self.L


class SampledRoad(RoadProfile):
    """A road given by samples on the uniform grid ``s_j = j ds``, ``j = 0..M-1``.

    :meth:`height` and :meth:`slope` interpolate the height and the slope samples linearly
    (each on its own, so ``slope`` is the interpolated exact slope, not the difference quotient
    of the interpolated height); both are 0 for ``s <= 0`` (the first samples must be 0: the
    road starts level) and refuse ``s`` beyond the last sample.
    """

    def __init__(
        self,
        ds: float,
        z: np.ndarray,
        dz: np.ndarray,
        speed_range: tuple[float, float] = ISO8608_SPEEDS,
        *,
        road_class: str | None = None,
        components: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
        fade_length: float = 0.0,
    ) -> None:
        """``ds`` [m] grid step, ``z`` [m] and ``dz`` [-] the samples (1-D, equal length >= 2,
        finite, ``z[0] = dz[0] = 0``), ``speed_range`` [m/s] the allowed speeds (closed),
        ``road_class`` / ``components`` (``n_k`` [cycles/m], ``A_k`` [m], ``phi_k`` [rad]) /
        ``fade_length`` [m]: how the road was made (for reports and checks)."""
        self.ds = check_number("grid step ds [m]", ds, 0.0, 10.0, low_open=True)
        z = np.array(z, dtype=np.float64)
        dz = np.array(dz, dtype=np.float64)
        if z.ndim != 1 or z.shape != dz.shape or z.size < 2:
            raise ValueError(
                f"height and slope samples must be 1-D of equal length >= 2, got shapes "
                f"{z.shape} and {dz.shape}"
            )
        if not (np.all(np.isfinite(z)) and np.all(np.isfinite(dz))):
            raise ValueError("road samples must be finite")
        if z[0] != 0.0 or dz[0] != 0.0:
            raise ValueError(f"the road must start level: z[0] = {z[0]!r}, dz[0] = {dz[0]!r}")
        z.setflags(write=False)
        dz.setflags(write=False)
        self.z = z
        self.dz = dz
        self.s = self.ds * np.arange(z.size, dtype=np.float64)
        self.s.setflags(write=False)
        self.length = float(self.s[-1])
        self.speed_range = (float(speed_range[0]), float(speed_range[1]))
        self.speed_low_open = False
        self.road_class = road_class
        self.components = components
        self.fade_length = float(fade_length)

    def _interp(self, s: np.ndarray | float, values: np.ndarray) -> np.ndarray:
        a = _check_distances(s, self.length)
        return np.interp(a, self.s, values, left=0.0)

    def height(self, s: np.ndarray | float) -> np.ndarray:
        """Road height [m] at ``s`` [m], linear interpolation of the samples."""
        return self._interp(s, self.z)

    def slope(self, s: np.ndarray | float) -> np.ndarray:
        """Road slope [-] at ``s`` [m], linear interpolation of the slope samples."""
        return self._interp(s, self.dz)

    def __repr__(self) -> str:
        cls = f"class {self.road_class}, " if self.road_class else ""
        return f"SampledRoad({cls}{self.length:g} m, ds = {self.ds:g} m)"


def iso8608_psd(n: np.ndarray | float, road_class: str, waviness: float = WAVINESS) -> np.ndarray:
    """ISO 8608 displacement PSD ``G_d(n) = G_d(n0) (n / n0)^(-w)`` [m^3] at spatial frequencies
    ``n`` [cycles/m] > 0 for ``road_class`` (a letter of :data:`ISO8608_CLASSES`)."""
    g0 = ISO8608_CLASSES[_check_class(road_class)]
    return g0 * (np.asarray(n, dtype=np.float64) / N0) ** (-waviness)


def iso8608_band_variance(
    road_class: str, band: tuple[float, float] = ISO8608_BAND, waviness: float = WAVINESS
) -> float:
    """``int G_d(n) dn`` over ``band`` [cycles/m]: the height variance of such a road [m^2]."""
    g0 = ISO8608_CLASSES[_check_class(road_class)]
    return float(g0 * _psd_integral(np.array([band[0]]), np.array([band[1]]), waviness)[0])


def _psd_integral(a: np.ndarray, b: np.ndarray, w: float) -> np.ndarray:
    """``int_a^b (n / n0)^(-w) dn`` [cycles/m], elementwise, in closed form."""
    if w == 1.0:
        return N0 * np.log(b / a)
    return N0**w * (b ** (1.0 - w) - a ** (1.0 - w)) / (1.0 - w)


def _check_class(road_class: object) -> str:
    """``road_class`` as an upper-case ISO 8608 class letter, else ``ValueError``."""
    if not isinstance(road_class, str) or road_class.upper() not in ISO8608_CLASSES:
        raise ValueError(
            f"road class {road_class!r} is not an ISO 8608 class; allowed: "
            + ", ".join(ISO8608_CLASSES)
        )
    return road_class.upper()


def _check_rng(seed: object) -> np.random.Generator:
    """A ``numpy.random.Generator`` from ``seed`` (an int in [0, 2^63) or a Generator)."""
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ValueError(
            f"seed = {seed!r} must be an integer in [0, 2^63) or a numpy.random.Generator"
        )
    return np.random.default_rng(check_int("seed", seed, 0, 2**63 - 1))


def iso8608_road(
    road_class: str = "C",
    length: float = 300.0,
    seed: int | np.random.Generator = 0,
    *,
    ds: float = 0.02,
    band: tuple[float, float] = ISO8608_BAND,
    fade_length: float = FADE_LENGTH,
    waviness: float = WAVINESS,
) -> SampledRoad:
    """A seeded random road of ISO 8608 class ``road_class`` (module docstring: the method).

    ``length`` [m] the road's length (the grid covers ``[0, length]``, rounded up to a whole
    step), ``seed`` an int or a ``numpy.random.Generator`` (the only source of randomness; a
    Generator is advanced), ``ds`` [m] the grid step (at most 0.1 m and below half the shortest
    wavelength), ``band`` [cycles/m] the excited spatial frequencies, ``fade_length`` [m] the
    smooth fade-in from a level start, ``waviness`` ``w``. The road allows speeds 10-25 m/s
    (:data:`ISO8608_SPEEDS`: the band is chosen for them). Returns a :class:`SampledRoad` that
    holds the components ``(n_k, A_k, phi_k)`` of its raw (un-faded) profile.
    """
    road_class = _check_class(road_class)
    length = check_number("road length [m]", length, 0.0, MAX_ROAD_LENGTH, low_open=True)
    ds = check_number("grid step ds [m]", ds, 0.0, 0.1, low_open=True)
    waviness = check_number("waviness w", waviness, 1.0, 3.0)
    if not (isinstance(band, tuple | list) and len(band) == 2):
        raise ValueError(f"band = {band!r} must be (n_min, n_max) in cycles/m")
    n_min = check_number("band n_min [cycles/m]", band[0], 0.0, 10.0, low_open=True)
    n_max = check_number("band n_max [cycles/m]", band[1], n_min, 100.0, low_open=True)
    if n_max >= 0.5 / ds:
        raise ValueError(
            f"band n_max = {n_max:g} cycles/m needs ds < 1 / (2 n_max) = {0.5 / n_max:g} m, "
            f"got ds = {ds:g} m"
        )
    fade_length = check_number("fade length [m]", fade_length, 0.0, length, low_open=True)
    rng = _check_rng(seed)

    m = math.ceil(length / ds - 1e-9) + 1  # samples covering [0, length]
    n_fft = scipy.fft.next_fast_len(max(m, math.ceil(2.0 / (n_min * ds))), real=True)
    n_fft += n_fft % 2
    period = n_fft * ds
    if n_min < 1.0 / period:  # the lowest bin must lie inside the band
        raise ValueError(f"band n_min = {n_min:g} cycles/m is below 1 / period")
    k = np.arange(n_fft // 2 + 1)
    n = k / period
    lo = np.maximum(n - 0.5 / period, n_min)
    hi = np.minimum(n + 0.5 / period, n_max)
    inside = hi > lo
    power = np.zeros(n.size)  # int over the bin of G_d [m^2]
    power[inside] = ISO8608_CLASSES[road_class] * _psd_integral(lo[inside], hi[inside], waviness)
    amplitude = np.sqrt(2.0 * power)
    n_k, a_k = n[inside], amplitude[inside]
    phi_k = rng.uniform(0.0, 2.0 * math.pi, size=n_k.size)

    spectrum = np.zeros(n.size, dtype=np.complex128)
    spectrum[inside] = 0.5 * n_fft * a_k * np.exp(1j * phi_k)
    z_raw = scipy.fft.irfft(spectrum, n=n_fft)[:m]
    dz_raw = scipy.fft.irfft(spectrum * (2j * math.pi * n), n=n_fft)[:m]

    s = ds * np.arange(m)
    x = np.clip(s / fade_length, 0.0, 1.0)
    ramp = 0.5 * (1.0 - np.cos(math.pi * x))
    ramp_slope = np.where(s < fade_length, 0.5 * math.pi / fade_length * np.sin(math.pi * x), 0.0)
    z = ramp * z_raw
    dz = ramp_slope * z_raw + ramp * dz_raw
    z[0] = dz[0] = 0.0  # exactly level at the start (the ramp gives 0 up to rounding)
    return SampledRoad(
        ds,
        z,
        dz,
        ISO8608_SPEEDS,
        road_class=road_class,
        components=(n_k, a_k, phi_k),
        fade_length=fade_length,
    )
