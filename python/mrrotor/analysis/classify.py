"""Classification of steady responses: period-n, quasi-periodic or chaotic, with the evidence.

The evidence is threefold:

* the Poincare section (one point per revolution): a period-n response revisits n distinct
  points; the smallest n with ``|p[k + n] - p[k]| < tol * size`` for every k (and between the
  two halves of the record) is its period, where ``size`` is the orbit's own size (the spread
  of the section and of the trace), not its distance from the bearing centre;
* the settling of the record: a section that still drifts or shrinks from the first half of
  the record to the second is a transient, reported as "not settled" with the drift;
* the 0-1 test for chaos (Gottwald & Melbourne 2004, 2009) on the section sequence: its
  correlation coefficient K is near 0 for regular (periodic or quasi-periodic) dynamics and near 1
  for chaotic dynamics;
* the spectrum of the response (:func:`spectrum`) with its dominant lines, in orders of the speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _bounds as bounds

MAX_SAMPLES = 10**8
"""Most samples of a signal given to a spectrum (0.8 GB of floats)."""


MIN_STEP = 1e-12
"""Shortest sample step of a spectrum, s (a picosecond; below, 1 / (n dt) overflows)."""


def _step(dt) -> float:
    return bounds.number("dt", dt, "s", low=MIN_STEP)


def _samples(name: str, signal) -> np.ndarray:
    """A signal of 3 or more finite samples (a Hann window of 2 samples is all zeros)."""
    x = bounds.values(name, signal, MAX_SAMPLES)
    if x.size < 3:
        raise bounds.bad(name, signal, "a spectrum needs 3 or more samples")
    return x


REGIMES = (
    "periodic",
    "quasi-periodic",
    "chaotic",
    "not settled",
    "failed",
    "undetermined",
    "not computed",
)

NUMERICAL_IDENTITY = 1e-8
"""Points closer than this fraction of their distance from the origin are the same point (the
integrator's Newton tolerance and rounding leave differences far below it)."""


@dataclass(frozen=True)
class Classification:
    regime: str
    """one of :data:`REGIMES`"""
    period: int
    """n of a period-n response, 0 when not periodic"""
    distinct_points: int
    """number of distinct section points (at the tolerance)"""
    k01: float
    """0-1 test statistic K (nan when not computed)"""
    drift: float = float("nan")
    """change of the section between the first and the second half of the record, relative to
    the section's own spread (:func:`settling_drift`; nan when not computed)"""


def _as_2d(a) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    return a[:, None] if a.ndim == 1 else a


def orbit_size(points: np.ndarray, trace: np.ndarray | None = None) -> float:
    """Size of the response (m): the largest peak-to-peak spread of the section points and of
    the trace, over the coordinates. Not their distance from the origin: a small orbit about an
    eccentric equilibrium is judged against its own size."""
    p = _as_2d(points)
    size = float(np.max(np.ptp(p, axis=0))) if len(p) else 0.0
    if trace is not None:
        t = _as_2d(trace)
        t = t[np.all(np.isfinite(t), axis=1)]
        if len(t):
            size = max(size, float(np.max(np.ptp(t, axis=0))))
    return size


def _tolerance(p: np.ndarray, tol: float, size: float) -> float:
    """Absolute tolerance: ``tol`` of the orbit size, never below numerical identity."""
    return max(tol * size, NUMERICAL_IDENTITY * float(np.max(np.abs(p))), 1e-300)


def period_of(
    points: np.ndarray,
    tol: float = 1e-3,
    max_period: int = 32,
    trace: np.ndarray | None = None,
) -> int:
    """Smallest n such that the section sequence repeats after n revolutions, 0 if none.

    ``points`` is (N, d). Two points are the same when they differ by less than ``tol`` times
    the orbit size (:func:`orbit_size`, with the ``trace`` when given; points that agree to
    :data:`NUMERICAL_IDENTITY` of their distance from the origin are always the same). The
    sequence must repeat from each revolution to the next n-th one and also between the first
    and the second half of the record (a lag of about N / 2, a multiple of n), so that a slow
    drift, e.g. a torus whose rotation is close to 1 / n, is not taken for a period.
    """
    p = _as_2d(points)
    n_pts = len(p)
    if n_pts < 2:
        return 0
    eps = _tolerance(p, tol, orbit_size(p, trace))
    for n in range(1, min(max_period, n_pts // 2) + 1):
        if np.max(np.abs(p[n:] - p[:-n])) >= eps:
            continue
        lag = n * max(1, (n_pts // 2) // n)
        if np.max(np.abs(p[lag:] - p[:-lag])) < eps:
            return n
    return 0


def distinct_count(points: np.ndarray, tol: float = 1e-3, trace=None) -> int:
    """Number of distinct points (greedy clustering at ``tol`` times the orbit size)."""
    p = _as_2d(points)
    if not len(p):
        return 0
    eps = _tolerance(p, tol, orbit_size(p, trace))
    reps = np.empty((0, p.shape[1]))
    for q in p:
        if not len(reps) or np.min(np.max(np.abs(reps - q), axis=1)) >= eps:
            reps = np.vstack([reps, q])
    return len(reps)


def _hann_moments(p: np.ndarray):
    """Centroid and RMS radius of points weighted by a Hann window: the weights vanish at both
    ends, so a closed curve sampled over a non-integer number of its turns gives nearly the
    same moments from any stretch of the record (the error falls as 1 / N^3, not 1 / N)."""
    w = np.hanning(len(p) + 2)[1:-1]
    w /= w.sum()
    c = w @ p
    return c, float(np.sqrt(w @ np.sum((p - c) ** 2, axis=1)))


def settling_drift(points: np.ndarray) -> float:
    """How much the section changes from the first to the second half of the record: the shift
    of the centroid plus the change of the RMS radius, relative to the RMS radius of the whole
    section (0 for a steady response, about 1 - exp(-sigma T / 2) for a transient decaying at
    the rate sigma over a record of duration T). NaN with fewer than 8 points.

    A torus whose section turns by less than about one turn per half-record (rotation close to
    0 or 1/2 per revolution) cannot be told from a drift in such a record: it needs more
    revolutions.
    """
    p = _as_2d(points)
    if len(p) < 8:
        return float("nan")
    size = float(np.sqrt(np.mean(np.sum((p - p.mean(axis=0)) ** 2, axis=1))))
    if size <= NUMERICAL_IDENTITY * float(np.max(np.abs(p))) or size == 0:
        return 0.0
    h = len(p) // 2
    ca, ra = _hann_moments(p[:h])
    cb, rb = _hann_moments(p[len(p) - h :])
    return float((np.linalg.norm(ca - cb) + abs(ra - rb)) / size)


def zero_one_test(series: np.ndarray, n_c: int = 100, seed: int = 0) -> float:
    """Gottwald-Melbourne 0-1 test (correlation method): K ~ 0 regular, K ~ 1 chaotic.

    ``series`` is a scalar sequence (e.g. the section x coordinate); it is centred first. The
    frequencies c are drawn in (pi/5, 4 pi/5) to avoid resonances; the median K is returned.
    """
    phi = np.asarray(series, dtype=float)
    phi = phi - phi.mean()
    n = len(phi)
    if n < 32 or np.ptp(phi) == 0:
        return 0.0
    rng = np.random.default_rng(seed)
    ncut = n // 10
    j = np.arange(1, n + 1)
    c = rng.uniform(np.pi / 5, 4 * np.pi / 5, n_c)[:, None]  # all c at once: (n_c, n)
    p = np.cumsum(phi * np.cos(j * c), axis=1)
    q = np.cumsum(phi * np.sin(j * c), axis=1)
    ns = np.arange(1, ncut + 1)
    m = np.stack(
        [np.mean((p[:, k:] - p[:, :-k]) ** 2 + (q[:, k:] - q[:, :-k]) ** 2, axis=1) for k in ns],
        axis=1,
    )
    # remove the oscillatory term that is bounded for regular dynamics
    m -= phi.var() * (1 - np.cos(ns[None, :] * c)) / (1 - np.cos(c))
    ms = m - m.mean(axis=1, keepdims=True)
    nc = ns - ns.mean()
    den = np.sqrt((ms**2).sum(axis=1) * (nc**2).sum())
    ks = np.where(den > 0, (ms @ nc) / np.where(den > 0, den, 1.0), 0.0)
    return float(np.median(ks))


def line_fraction(trace: np.ndarray, n_lines: int = 16, width: int = 2) -> float:
    """Fraction of the power of a signal held by its ``n_lines`` strongest spectral lines (each
    with ``width`` bins either side for the window's leakage): near 1 for periodic and
    quasi-periodic signals (discrete, possibly incommensurate lines), clearly lower for chaos
    (a broadband spectrum)."""
    x = np.asarray(trace, dtype=float)
    x = x - x.mean()
    if x.size < 16 or not np.any(x):
        return 1.0
    p = np.abs(np.fft.rfft(x * np.hanning(x.size))) ** 2
    total = p.sum()
    taken = np.zeros(p.size, bool)
    peaks = np.where((p[1:-1] >= p[:-2]) & (p[1:-1] >= p[2:]))[0] + 1
    for i in peaks[np.argsort(p[peaks])[::-1][:n_lines]]:
        taken[max(i - width, 0) : i + width + 1] = True
    taken[: width + 1] = True  # the mean's leakage
    return float(p[taken].sum() / total)


def classify(
    points: np.ndarray,
    tol: float = 1e-3,
    chaos_threshold: float = 0.5,
    trace: np.ndarray | None = None,
    line_threshold: float = 0.9,
    settle_tol: float = 0.02,
) -> Classification:
    """Classify a steady response from its Poincare section points (N, d).

    Periodic: the section repeats at ``tol`` of the orbit size (:func:`period_of`). Otherwise:
    chaotic when the spectrum of the ``trace`` (the response sampled several times per
    revolution, (M,) or (M, d)) is broadband (its strongest lines hold less than
    ``line_threshold`` of the power; without a trace, when the 0-1 test K exceeds
    ``chaos_threshold``); "not settled" when the section still changes between the two halves
    of the record by more than ``settle_tol`` of its own size (:func:`settling_drift`: a
    transient that has not died out, e.g. a slowly decaying whirl just below its threshold;
    integrate longer); else quasi-periodic. The statistics are kept as evidence (``k01``,
    ``drift``).
    """
    p = _as_2d(points)
    if len(p) == 0 or not np.all(np.isfinite(p)):
        return Classification("failed", 0, 0, float("nan"))
    if trace is not None:
        trace = _as_2d(trace)
        if not np.all(np.isfinite(trace)):
            trace = None
    n = period_of(p, tol, trace=trace)
    drift = settling_drift(p)
    if n:
        return Classification("periodic", n, n, float("nan"), drift)
    distinct = distinct_count(p, tol, trace=trace)
    if len(p) < 32 and trace is None:  # too short to tell a drift from the dynamics
        return Classification("undetermined", 0, distinct, float("nan"), drift)
    k = zero_one_test(p[:, 0])
    if trace is not None:
        chaotic = line_fraction(trace[:, 0]) < line_threshold
    else:
        chaotic = k > chaos_threshold
    if chaotic:
        regime = "chaotic"
    elif drift > settle_tol:
        regime = "not settled"
    else:
        regime = "quasi-periodic"
    return Classification(regime, 0, distinct, k, drift)


def spectrum(signal: np.ndarray, dt: float, window: str = "hann"):
    """One-sided amplitude spectrum of a real signal: (frequencies in Hz, amplitudes).

    A Hann window with amplitude correction: a sinusoid of amplitude a with an integer number of
    periods in the record (steady records span whole revolutions) shows a peak of exactly a;
    ``window="none"``: no window. ``dt``: the sample step, s.
    """
    x = _samples("signal", signal)
    dt = _step(dt)
    bounds.choice("window", window, ("hann", "none"))
    x = x - x.mean()
    n = len(x)
    w = np.hanning(n) if window == "hann" else np.ones(n)
    spec = np.fft.rfft(x * w)
    amp = 2.0 * np.abs(spec) / w.sum()
    return np.fft.rfftfreq(n, dt), amp


def full_spectrum(x: np.ndarray, y: np.ndarray, dt: float):
    """Full (two-sided) spectrum of the orbit z = x + i y: positive frequencies are forward
    whirl, negative backward. Returns (frequencies in Hz, sorted ascending, amplitudes)."""
    x, y = _samples("x", x), _samples("y", y)
    dt = _step(dt)
    if x.size != y.size:
        raise bounds.bad("y", bounds.Shown(f"<{y.size} values>"), f"x has {x.size}: one y per x")
    z = x + 1j * y
    z = z - z.mean()
    n = len(z)
    w = np.hanning(n)
    spec = np.fft.fftshift(np.fft.fft(z * w))
    freqs = np.fft.fftshift(np.fft.fftfreq(n, dt))
    return freqs, np.abs(spec) / w.sum()


def dominant_lines(freqs: np.ndarray, amp: np.ndarray, speed_hz: float, n: int = 5):
    """The ``n`` largest spectral peaks as (frequency in Hz, order of the speed, amplitude)."""
    a = np.asarray(amp)
    peaks = np.where((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]))[0] + 1
    peaks = peaks[np.argsort(a[peaks])[::-1][:n]]
    return [(float(freqs[i]), float(freqs[i] / speed_hz), float(a[i])) for i in peaks]
