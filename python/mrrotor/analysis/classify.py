"""Classification of steady responses: period-n, quasi-periodic or chaotic, with the evidence.

The evidence is threefold:

* the Poincare section (one point per revolution): a period-n response revisits n distinct
  points; the smallest n with ``|p[k + n] - p[k]| < tol * scale`` for every k is its period;
* the 0-1 test for chaos (Gottwald & Melbourne 2004, 2009) on the section sequence: its
  correlation coefficient K is near 0 for regular (periodic or quasi-periodic) dynamics and near 1
  for chaotic dynamics;
* the spectrum of the response (:func:`spectrum`) with its dominant lines, in orders of the speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

REGIMES = ("periodic", "quasi-periodic", "chaotic", "failed", "undetermined")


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


def period_of(points: np.ndarray, tol: float = 1e-3, max_period: int = 32) -> int:
    """Smallest n such that the section sequence repeats after n revolutions, 0 if none.

    ``points`` is (N, d); the tolerance is relative to the spread of the points plus their
    distance from the origin (so that a fixed point far from the origin is still tested
    relatively).
    """
    p = np.asarray(points, dtype=float)
    if p.ndim == 1:
        p = p[:, None]
    n_pts = len(p)
    scale = np.max(np.abs(p)) + np.max(np.ptp(p, axis=0)) + 1e-300
    for n in range(1, min(max_period, n_pts // 2) + 1):
        if np.max(np.abs(p[n:] - p[:-n])) < tol * scale:
            return n
    return 0


def distinct_count(points: np.ndarray, tol: float = 1e-3) -> int:
    """Number of distinct points (greedy clustering at ``tol`` times the scale)."""
    p = np.asarray(points, dtype=float)
    if p.ndim == 1:
        p = p[:, None]
    scale = np.max(np.abs(p)) + np.max(np.ptp(p, axis=0)) + 1e-300
    reps = np.empty((0, p.shape[1]))
    for q in p:
        if not len(reps) or np.min(np.max(np.abs(reps - q), axis=1)) >= tol * scale:
            reps = np.vstack([reps, q])
    return len(reps)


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
) -> Classification:
    """Classify a steady response from its Poincare section points (N, d).

    Not periodic: with a ``trace`` (the response sampled several times per revolution) the
    spectrum decides (quasi-periodic when its strongest lines hold ``line_threshold`` of the
    power, else chaotic: short records make the 0-1 test unreliable); without one the 0-1 test
    on the section decides. Both statistics are kept as evidence (``k01``).
    """
    p = np.asarray(points, dtype=float)
    if p.ndim == 1:
        p = p[:, None]
    if len(p) == 0 or not np.all(np.isfinite(p)):
        return Classification("failed", 0, 0, float("nan"))
    n = period_of(p, tol)
    if n:
        return Classification("periodic", n, n, float("nan"))
    distinct = distinct_count(p, tol)
    if len(p) < 32 and trace is None:
        return Classification("undetermined", 0, distinct, float("nan"))
    k = zero_one_test(p[:, 0])
    if trace is not None and np.all(np.isfinite(trace)):
        regime = "quasi-periodic" if line_fraction(trace) >= line_threshold else "chaotic"
    else:
        regime = "chaotic" if k > chaos_threshold else "quasi-periodic"
    return Classification(regime, 0, distinct, k)


def spectrum(signal: np.ndarray, dt: float, window: str = "hann"):
    """One-sided amplitude spectrum of a real signal: (frequencies in Hz, amplitudes).

    A Hann window with amplitude correction: a sinusoid of amplitude a with an integer number of
    periods in the record (steady records span whole revolutions) shows a peak of exactly a.
    """
    x = np.asarray(signal, dtype=float)
    x = x - x.mean()
    n = len(x)
    w = np.hanning(n) if window == "hann" else np.ones(n)
    spec = np.fft.rfft(x * w)
    amp = 2.0 * np.abs(spec) / w.sum()
    return np.fft.rfftfreq(n, dt), amp


def full_spectrum(x: np.ndarray, y: np.ndarray, dt: float):
    """Full (two-sided) spectrum of the orbit z = x + i y: positive frequencies are forward
    whirl, negative backward. Returns (frequencies in Hz, sorted ascending, amplitudes)."""
    z = np.asarray(x, dtype=float) + 1j * np.asarray(y, dtype=float)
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
