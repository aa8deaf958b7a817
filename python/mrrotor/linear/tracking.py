"""Modes followed over speed: the Campbell diagram (modes tracked by their shapes) and the
stability threshold (the speed at which a mode's damping ratio crosses zero)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from .. import _bounds as bounds
from ..errors import ModelError
from ..provenance import provenance
from .modes import mac, modal
from .speeds import MAX_CAMPBELL_SPEEDS, RPM, _speed_array


def _subspace_mac(refs: np.ndarray, freqs: np.ndarray, cand: np.ndarray, rel: float = 1e-6):
    """MAC of every candidate with every reference shape, where references of one repeated
    frequency (an isotropic rotor at rest: any combination of the x and y plane modes is a
    mode) are compared with the subspace they span instead of the arbitrary basis vector."""
    out = mac(refs, cand)
    i = 0
    n = len(freqs)
    while i < n:
        j = i + 1
        while j < n and abs(freqs[j] - freqs[i]) <= rel * max(abs(freqs[i]), 1e-300):
            j += 1
        if j - i > 1:
            basis, _ = np.linalg.qr(refs[i:j].T)
            proj = np.sum(np.abs(basis.conj().T @ cand.T) ** 2, axis=0)
            norm = np.sum(np.abs(cand) ** 2, axis=1)
            out[i:j] = np.where(norm > 0, proj / np.where(norm > 0, norm, 1.0), 0.0)
        i = j
    return out


@dataclass
class _Track:
    """The tracked modes at one speed: their last matched shapes (n_track, 2 n_nodes) and
    frequencies (Hz; NaN for a mode not found yet)."""

    shapes: np.ndarray
    freqs: np.ndarray


def _modal_block(rotor, speed: float, n_cand: int, cache: dict | None = None):
    if cache is not None and speed in cache:
        return cache[speed]
    m = modal(rotor, speed)[:n_cand]
    shapes = np.array([mode.shape.ravel() for mode in m]) if len(m) else np.zeros((0, 0))
    if cache is not None:
        cache[speed] = (m, shapes)
    return m, shapes


def _assign(track: _Track, shapes: np.ndarray, freqs: np.ndarray):
    """Maximum-MAC assignment of the tracked modes to the candidates (Hungarian algorithm); a
    small frequency-distance term breaks ties between shapes that look alike."""
    from scipy.optimize import linear_sum_assignment

    n_t, n_c = len(track.freqs), len(freqs)
    ok = np.isfinite(track.freqs)
    if n_c == 0 or not np.any(ok):  # nothing to match (no mode found yet, or none now)
        return np.full(n_t, -1), np.zeros(n_t)
    m = np.zeros((n_t, n_c))
    m[ok] = _subspace_mac(track.shapes[ok], track.freqs[ok], shapes)
    scale = np.maximum(np.abs(track.freqs), 1e-12)[:, None]
    dist = np.abs(freqs[None, :] - track.freqs[:, None]) / scale
    cost = -m + 1e-3 * np.where(np.isfinite(dist), np.minimum(dist, 1.0), 1.0)
    rows, cols = linear_sum_assignment(cost)
    col = np.full(n_t, -1)
    col[rows] = cols
    got = np.where(col >= 0, m[np.arange(n_t), np.maximum(col, 0)], 0.0)
    return col, got


def campbell(
    rotor,
    speeds,
    n_modes: int = 8,
    harmonics=(1.0,),
    max_damping_ratio: float = 0.2,
    *,
    tracking: str = "mac",
    include_backward: bool = False,
    rpm: bool = False,
    refine_mac: float = 0.9,
    min_mac: float = 0.3,
    max_refinements: int = 3,
) -> xr.Dataset:
    """Campbell diagram: damped frequencies (Hz) of ``n_modes`` modes over ``speeds`` (rad/s,
    or rpm with ``rpm=True``) and the critical speeds where a mode crosses each harmonic line.

    ``tracking="mac"`` (default) follows each mode across speeds by its shape: between
    neighbouring speeds the modes are matched by a maximum-MAC assignment (modal assurance
    criterion on the complex translational shapes, Hungarian algorithm), so that crossing modes
    keep their identity; mode ``j`` is the j-th mode by frequency at the first speed. When a
    match is weaker than ``refine_mac`` the speed step is bisected (at most
    ``max_refinements`` times) for the tracking only; a mode whose best match stays below
    ``min_mac`` (it became overdamped, or left the computed set) is NaN at that speed.
    ``tracking="frequency"`` sorts the modes by frequency at every speed.

    Critical speeds: crossings of a tracked curve with the line h * speed; crossings of
    backward modes are left out unless ``include_backward``, and so are those of modes damped
    above ``max_damping_ratio`` (an amplification factor 1 / (2 zeta) below 2.5 shows no
    resonance peak; API 684). Each crossing is refined on the tracked mode (regula falsi on
    modal analyses at intermediate speeds).

    Returns an ``xarray.Dataset`` over (speed, mode) with ``frequency_hz``, ``damping_ratio``,
    ``log_dec``, ``whirl``, ``mac`` (the match with the previous speed), coordinate
    ``speed_rpm``, and per harmonic ``critical_speeds_<h>x`` (rad/s) with the tracked mode of
    each in ``critical_modes_<h>x``.
    """
    speeds = _speed_array(speeds, rpm, "speeds", MAX_CAMPBELL_SPEEDS)
    if speeds.size < 2 or np.any(np.diff(speeds) <= 0):
        raise bounds.bad(
            "speeds", bounds._short(speeds), "need an increasing 1-D array of 2 or more values"
        )
    bounds.choice("tracking", tracking, ("mac", "frequency"))
    n_modes = bounds.whole("n_modes", n_modes, 1, 200)
    max_refinements = bounds.whole("max_refinements", max_refinements, 0, 8)
    max_damping_ratio = bounds.number("max_damping_ratio", max_damping_ratio)
    refine_mac = bounds.number("refine_mac", refine_mac, low=0.0, high=1.0)
    min_mac = bounds.number("min_mac", min_mac, low=0.0, high=1.0)
    include_backward = bounds.flag("include_backward", include_backward)
    harmonics = [
        bounds.number(f"harmonics[{i}]", h, low=0.0, low_open=True)
        for i, h in enumerate(np.atleast_1d(np.asarray(harmonics, dtype=object)).tolist())
    ]
    ns = speeds.size
    f = np.full((ns, n_modes), np.nan)
    z = np.full_like(f, np.nan)
    ld = np.full_like(f, np.nan)
    mc = np.full_like(f, np.nan)
    wh = np.full(f.shape, "", dtype=object)
    n_cand = n_modes + max(4, n_modes // 2)
    shapes_out: list[np.ndarray | None] = [None] * ns  # tracked shapes per speed (refinement)

    def fill(i, m, col, got):
        for j, c in enumerate(col):
            if c >= 0:
                mode = m[int(c)]
                f[i, j], z[i, j], ld[i, j] = mode.frequency_hz, mode.damping_ratio, mode.log_dec
                wh[i, j] = mode.whirl
                mc[i, j] = got[j]

    if tracking == "frequency":
        for i, w in enumerate(speeds):
            m = modal(rotor, w)[:n_modes]
            col = np.full(n_modes, -1)
            col[: len(m)] = np.arange(len(m))
            fill(i, m, col, np.full(n_modes, np.nan))
            shapes_out[i] = _shapes_of(m, n_modes, rotor.n_nodes)
    else:
        m0, _ = _modal_block(rotor, speeds[0], n_cand)
        col0 = np.full(n_modes, -1)
        col0[: min(n_modes, len(m0))] = np.arange(min(n_modes, len(m0)))
        fill(0, m0, col0, np.ones(n_modes))
        track = _Track(_shapes_of(m0, n_modes, rotor.n_nodes), f[0].copy())
        shapes_out[0] = track.shapes
        for i in range(1, ns):
            cache: dict = {}  # modal results of this step's bisection
            track, (m, col, got) = _advance(
                rotor,
                track,
                speeds[i - 1],
                speeds[i],
                n_cand,
                refine_mac,
                min_mac,
                int(max_refinements),
                cache,
            )
            fill(i, m, col, got)
            shapes_out[i] = track.shapes
    ds = xr.Dataset(
        {
            "frequency_hz": (("speed", "mode"), f),
            "damping_ratio": (("speed", "mode"), z),
            "log_dec": (("speed", "mode"), ld),
            "whirl": (("speed", "mode"), wh.astype(str)),
            "mac": (("speed", "mode"), mc),
        },
        coords={
            "speed": ("speed", speeds, {"units": "rad/s"}),
            "speed_rpm": ("speed", speeds * RPM, {"units": "rpm"}),
            "mode": np.arange(n_modes),
        },
        attrs={
            "speed_units": "rad/s",
            "frequency_units": "Hz",
            "tracking": tracking,
            **provenance(rotor, n_modes=n_modes, refine_mac=refine_mac, min_mac=min_mac),
        },
    )
    for h in harmonics:
        crit, modes_ = [], []
        line = h * speeds / (2 * np.pi)
        for j in range(n_modes):
            d = f[:, j] - line
            for i in range(ns - 1):
                if not (np.isfinite(d[i]) and np.isfinite(d[i + 1]) and d[i] * d[i + 1] <= 0):
                    continue
                if d[i] == 0 and i > 0:
                    continue  # counted with the previous interval
                if not include_backward and wh[i, j] == "backward" and wh[i + 1, j] == "backward":
                    continue
                if min(z[i, j], z[i + 1, j]) > max_damping_ratio:
                    continue
                s_i = shapes_out[i]
                ref = s_i[j] if s_i is not None else None
                crit.append(
                    _refine_crossing(
                        rotor, h, speeds[i], speeds[i + 1], d[i], d[i + 1], ref, n_cand
                    )
                )
                modes_.append(j)
        order = np.argsort(crit)
        dim = f"critical_{h:g}x"
        ds[f"critical_speeds_{h:g}x"] = (
            dim,
            np.array(crit, dtype=float)[order],
            {"units": "rad/s"},
        )
        ds[f"critical_modes_{h:g}x"] = (dim, np.array(modes_, dtype=int)[order])
    return ds


def _shapes_of(m, n_track: int, n_nodes: int) -> np.ndarray:
    out = np.zeros((n_track, 2 * n_nodes), dtype=complex)
    for j, mode in enumerate(list(m)[:n_track]):
        out[j] = mode.shape.ravel()
    return out


def _advance(rotor, track: _Track, w0, w1, n_cand, refine_mac, min_mac, depth, cache):
    """Carry the tracked modes from speed ``w0`` to ``w1``, bisecting the step while a match
    is weaker than ``refine_mac``. Returns the new track and (modal result, columns, MACs)."""
    m, shapes = _modal_block(rotor, w1, n_cand, cache)
    freqs = m.frequency_hz if len(m) else np.zeros(0)
    col, got = _assign(track, shapes, freqs)
    ok = np.isfinite(track.freqs)
    weak = ok & ((col < 0) | (got < refine_mac))
    if depth > 0 and np.any(weak):
        wm = 0.5 * (w0 + w1)
        mid, _ = _advance(rotor, track, w0, wm, n_cand, refine_mac, min_mac, depth - 1, cache)
        return _advance(rotor, mid, wm, w1, n_cand, refine_mac, min_mac, depth - 1, cache)
    lost = (col < 0) | (got < min_mac)
    col = np.where(lost, -1, col)
    new_shapes = track.shapes.copy()
    new_freqs = track.freqs.copy()
    for j, c in enumerate(col):
        if c >= 0:
            new_shapes[j] = shapes[c]
            new_freqs[j] = freqs[c]
    return _Track(new_shapes, new_freqs), (m, col, got)


def _refine_crossing(rotor, h, wa, wb, da, db, ref, n_cand, rtol=1e-7, max_iter=30) -> float:
    """Speed where the mode of shape ``ref`` crosses the line h * speed, between wa and wb
    (d = f - h w / 2 pi changes sign): Illinois regula falsi, each evaluation a modal analysis
    whose mode is picked by maximum MAC with ``ref``."""
    lin = wa + da / (da - db) * (wb - wa) if da != db else 0.5 * (wa + wb)
    if ref is None or not np.any(ref):
        return lin
    side = 0
    for _ in range(max_iter):
        w = wa + da / (da - db) * (wb - wa) if da != db else 0.5 * (wa + wb)
        if wb - wa <= rtol * max(abs(w), 1e-12):
            return w
        m, shapes = _modal_block(rotor, w, n_cand)
        if not len(m):
            return lin
        # against the span of a repeated frequency's shapes (an isotropic pair: LAPACK returns
        # any basis of it, which changes with the BLAS build), not one arbitrary vector of it
        k = int(np.argmax(_subspace_mac(shapes, m.frequency_hz, np.atleast_2d(ref))[:, 0]))
        d = m[k].frequency_hz - h * w / (2 * np.pi)
        if d == 0:
            return w
        if (d < 0) == (da < 0):
            wa, da = w, d
            if side == -1:
                db *= 0.5
            side = -1
        else:
            wb, db = w, d
            if side == 1:
                da *= 0.5
            side = 1
    return w


def stability_threshold(
    rotor, speed_range, *, n_scan: int = 40, xtol: float = 1e-3, rpm: bool = False
) -> float:
    """Onset speed of instability (rad/s): where the least-damped mode's damping ratio crosses
    zero, found by scanning ``speed_range = (low, high)`` and bisecting the first sign change.
    With ``rpm=True`` the range is given and the threshold returned in rpm.

    Raises :class:`mrrotor.ModelError` (a ``ValueError``) if the rotor is stable (or unstable)
    over the whole range.
    """
    rpm = bounds.flag("rpm", rpm)
    w = _speed_array(speed_range, rpm, "speed_range", 2)
    if rpm:
        return RPM * stability_threshold(rotor, w, n_scan=n_scan, xtol=xtol)
    n_scan = bounds.whole("n_scan", n_scan, 2, 10_000)
    xtol = bounds.number("xtol", xtol, low=1e-12, high=0.5)
    lo, hi = (float(v) for v in (w if w.size == 2 else (0.0, 0.0)))
    if not 0 <= lo < hi:
        reason = "need 0 <= low < high"
        raise ModelError(
            f"speed_range = {speed_range!r}: {reason}", field="speed_range", reason=reason
        )

    def zmin(w: float) -> float:
        m = modal(rotor, w)
        if m.max_growth_rate >= 0 and (not len(m) or np.min(m.damping_ratio) > 0):
            return -1.0  # a divergence: a real eigenvalue >= 0
        return float(np.min(m.damping_ratio)) if len(m) else np.inf

    grid = np.linspace(lo, hi, n_scan)
    vals = [zmin(w) for w in grid]
    if vals[0] <= 0:
        raise bounds.bad(
            "speed_range", (lo, hi), f"the rotor is already unstable at the low end {lo:g} rad/s"
        )
    for i in range(1, n_scan):
        if vals[i] <= 0:
            a, b = grid[i - 1], grid[i]
            while b - a > xtol * b:
                mid = 0.5 * (a + b)
                if zmin(mid) > 0:
                    a = mid
                else:
                    b = mid
            return 0.5 * (a + b)
    raise bounds.bad("speed_range", (lo, hi), "no instability found in this range (rad/s)")
