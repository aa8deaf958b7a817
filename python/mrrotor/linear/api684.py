"""API 684 figures of an unbalance response: peaks, half-power bandwidths, amplification
factors and separation margins."""

from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg
import scipy.optimize
import xarray as xr

from .. import _bounds as bounds
from ..provenance import carried
from .response import _FrequencyResponse, _orbit
from .speeds import RPM, _speed_array

# -- API 684: peaks, amplification factors, separation margins -------------------------------
HALF_POWER = 1.0 / np.sqrt(2.0)


def required_separation_margin(af, position: str) -> float:
    """Separation margin (%) API 617 (8th ed., 6.8.2.5) / API 684 require for a critical speed
    with amplification factor ``af`` below the minimum operating speed (``position="below"``)
    or above the maximum continuous speed (``"above"``): none for AF < 2.5,
    else min(16, 17 (1 - 1 / (AF - 1.5))) below and min(26, 10 + 17 (1 - 1 / (AF - 1.5)))
    above. Inside the operating range the margin needed is that of the nearer side."""
    bounds.choice("position", position, ("below", "above"))
    af = float(af)
    if not np.isfinite(af):
        return float("nan")
    if af < 2.5:
        return 0.0
    base = 17.0 * (1.0 - 1.0 / (af - 1.5))
    return min(16.0, base) if position == "below" else min(26.0, 10.0 + base)


def half_power(speeds, amplitude, peak_index: int, level=None, peak=None):
    """Half-power points around the peak ``amplitude[peak_index]`` of a sampled response curve:
    the speeds where the amplitude falls to ``level`` (default peak / sqrt 2) on either side,
    by linear interpolation of 1 / amplitude^2 (quadratic in the speed near a resonance).
    ``peak`` = (speed, amplitude) of a refined peak between the samples, if known. A side
    where the curve rises again (a neighbouring mode) or ends first gives NaN.

    Returns (low, high, k_low, k_high): the speeds and the indices of the first samples at or
    below ``level`` on each side (None where not found).
    """
    w = np.asarray(speeds, dtype=float)
    a = np.asarray(amplitude, dtype=float)
    i = int(peak_index)
    wp, ap = (w[i], a[i]) if peak is None else (float(peak[0]), float(peak[1]))
    lev = HALF_POWER * ap if level is None else float(level)

    def walk(step):
        j = i
        while 0 <= j + step < a.size:
            k = j + step
            if a[k] <= lev:
                # from the last sample above the level (or the refined peak, if nearer)
                use_peak = j == i and (a[i] <= lev or (w[i] - wp) * step < 0)
                w0, a0 = (wp, ap) if use_peak else (w[j], a[j])
                u0, u1 = 1.0 / max(a0, 1e-300) ** 2, 1.0 / max(a[k], 1e-300) ** 2
                t = (1.0 / lev**2 - u0) / (u1 - u0) if u1 != u0 else 0.0
                return w0 + min(max(t, 0.0), 1.0) * (w[k] - w0), k
            if a[k] > a[j]:
                return np.nan, None  # another peak before the half-power level
            j = k
        return np.nan, None

    lo, k_lo = walk(-1)
    hi, k_hi = walk(+1)
    return lo, hi, k_lo, k_hi


def _peak_parabola(w, a, i):
    """Vertex of the parabola through (w, 1 / a^2) at i - 1, i, i + 1 (exact for the
    single-mode resonance 1 / |X|^2 ~ (W - Wc)^2 + (zeta Wc)^2): speed and amplitude."""
    u = 1.0 / np.maximum(a[i - 1 : i + 2], 1e-300) ** 2
    x = w[i - 1 : i + 2]
    c2, c1, c0 = np.polyfit(x - x[1], u, 2)
    if c2 <= 0:
        return w[i], a[i]
    xv = -c1 / (2 * c2)
    if not x[0] - x[1] <= xv <= x[2] - x[1]:
        return w[i], a[i]
    uv = c0 - c1 * c1 / (4 * c2)
    return x[1] + xv, (1.0 / np.sqrt(uv) if uv > 0 else a[i])


def api684(
    response: xr.Dataset,
    operating_range,
    *,
    rotor=None,
    nodes=None,
    rpm: bool = False,
) -> xr.Dataset:
    """Critical speeds, amplification factors and separation margins (API 684 / API 617) from
    an :func:`unbalance_response`.

    For every reported node, every interior peak of the major-axis amplitude is a critical
    speed Nc; its amplification factor by the half-power method is AF = Nc / (N2 - N1), with
    N1, N2 the speeds where the amplitude is the peak's 1 / sqrt 2. ``operating_range`` =
    (minimum, maximum continuous) speed, rad/s (rpm with ``rpm=True``). The margin a critical
    speed has is 100 (Nmin - Nc) / Nmin below the range and 100 (Nc - Nmc) / Nmc above it
    (negative inside); the margin required is :func:`required_separation_margin`.

    With ``rotor`` (the model that gave ``response``) each peak and half-power point is
    refined by solving the response at intermediate speeds (the unbalances are those stored
    in ``response``); without it they come from the sampled curve (parabolic peak, linear
    interpolation of 1 / amplitude^2), which needs a few samples across every resonance.

    Returns an ``xarray.Dataset`` over ``peak``: ``node``, ``critical_speed`` (rad/s) and
    ``critical_speed_rpm``, ``peak_amplitude`` (m), ``half_power_low``, ``half_power_high``
    (rad/s), ``amplification_factor`` (NaN where a half-power point is not in the sampled
    range or a neighbouring mode masks it), ``position`` ("below", "inside", "above"),
    ``margin`` and ``required_margin`` (%), ``margin_ok``, and ``resolved`` (3 or more samples
    inside the half-power band; an unrefined peak that is not resolved also warns).
    """
    rng = _speed_array(operating_range, rpm, "operating_range", 2)
    if rng.size != 2 or not rng[0] <= rng[1]:
        raise bounds.bad("operating_range", operating_range, "need (minimum, maximum) speeds")
    lo, hi = float(rng[0]), float(rng[1])
    if lo <= 0:
        raise bounds.bad("operating_range", operating_range, "the minimum speed must be > 0")
    if not isinstance(response, xr.Dataset) or "major_axis" not in response:
        raise bounds.bad("response", type(response).__name__, "expected an unbalance_response")
    w = response.speed.values
    if w.size < 3 or np.any(np.diff(w) <= 0):
        raise bounds.bad("response", f"<{w.size} speeds>", "needs 3 or more increasing speeds")
    sel = response.node.values
    if nodes is not None:
        have = [int(n) for n in response.node.values]
        sel = bounds.items("nodes", nodes)
        for i, n in enumerate(sel):
            if bounds.whole(f"nodes[{i}]", n, 0, 10**9) not in have:
                raise bounds.bad(f"nodes[{i}]", n, f"is not a node of the response ({have})")
        sel = np.array([int(n) for n in sel])
    evaluator = None
    if rotor is not None:
        ub = list(
            zip(
                response.unbalance_node.values.tolist(),
                response.unbalance_magnitude.values.tolist(),
                response.unbalance_phase.values.tolist(),
                strict=True,
            )
        )
        evaluator = (rotor, ub)
    rows = []
    for node in sel:
        a = response.major_axis.sel(node=node).values
        fr = None
        if evaluator is not None:
            dofs = [evaluator[0].dof(int(node), "x"), evaluator[0].dof(int(node), "y")]
            fr = _FrequencyResponse(evaluator[0], evaluator[1], dofs, "auto", 1)

        def major(s, fr=fr):
            q = fr(np.array([s]))[0]
            return float(_orbit(q[0:1], q[1:2])[0][0])

        for i in range(1, a.size - 1):
            if not (a[i] > a[i - 1] and a[i] >= a[i + 1]):
                continue
            if fr is not None:
                res = scipy.optimize.minimize_scalar(
                    lambda s: -major(s),
                    bounds=(w[i - 1], w[i + 1]),
                    method="bounded",
                    options={"xatol": 1e-10 * w[i]},
                )
                nc, peak = float(res.x), -float(res.fun)
                if peak < a[i]:
                    nc, peak = w[i], a[i]
            else:
                nc, peak = _peak_parabola(w, a, i)
            level = HALF_POWER * peak
            n1, n2, b1, b2 = half_power(w, a, i, level, (nc, peak))
            if fr is not None:
                f = lambda s, lev=level: major(s) - lev  # noqa: E731
                try:  # [sample at or below the level, refined peak] holds one crossing
                    if b1 is not None:
                        n1 = scipy.optimize.brentq(f, w[b1], nc, xtol=1e-12 * nc)
                    if b2 is not None:
                        n2 = scipy.optimize.brentq(f, nc, w[b2], xtol=1e-12 * nc)
                except ValueError as e:
                    raise bounds.bad(
                        "rotor",
                        bounds.Shown("<Rotor>"),
                        f"its response does not match the sampled response at node {node} "
                        "(is it the rotor that gave it?)",
                    ) from e
            af = nc / (n2 - n1) if n2 > n1 else np.nan  # NaN: a point not found
            if nc < lo:
                pos, margin = "below", 100.0 * (lo - nc) / lo
                req = required_separation_margin(af, "below")
            elif nc > hi:
                pos, margin = "above", 100.0 * (nc - hi) / hi
                req = required_separation_margin(af, "above")
            else:
                pos = "inside"
                margin = -100.0 * min((nc - lo) / lo, (hi - nc) / hi)
                req = required_separation_margin(af, "below" if nc - lo < hi - nc else "above")
            ok = bool(np.isfinite(af) and (af < 2.5 or margin >= req))
            band = np.count_nonzero((w >= n1) & (w <= n2)) if np.isfinite(af) else 0
            resolved = bool(band >= 3)
            if fr is None and np.isfinite(af) and not resolved:
                warnings.warn(
                    f"api684: the peak at {nc:.6g} rad/s (node {node}) has {band} samples in "
                    "its half-power band: sample the speeds finer or pass rotor= to refine it",
                    stacklevel=2,
                )
            rows.append((int(node), nc, peak, n1, n2, af, pos, margin, req, ok, resolved))
    cols = list(zip(*rows, strict=True)) if rows else [[]] * 11
    ds = xr.Dataset(
        {
            "node": ("peak", np.array(cols[0], dtype=int)),
            "critical_speed": ("peak", np.array(cols[1], dtype=float), {"units": "rad/s"}),
            "critical_speed_rpm": ("peak", np.array(cols[1], dtype=float) * RPM, {"units": "rpm"}),
            "peak_amplitude": ("peak", np.array(cols[2], dtype=float), {"units": "m"}),
            "half_power_low": ("peak", np.array(cols[3], dtype=float), {"units": "rad/s"}),
            "half_power_high": ("peak", np.array(cols[4], dtype=float), {"units": "rad/s"}),
            "amplification_factor": ("peak", np.array(cols[5], dtype=float)),
            "position": ("peak", np.array(cols[6], dtype=str)),
            "margin": ("peak", np.array(cols[7], dtype=float), {"units": "%"}),
            "required_margin": ("peak", np.array(cols[8], dtype=float), {"units": "%"}),
            "margin_ok": ("peak", np.array(cols[9], dtype=bool)),
            "resolved": ("peak", np.array(cols[10], dtype=bool)),
        },
        attrs={
            "operating_min": lo,
            "operating_max": hi,
            "operating_units": "rad/s",
            "refined": rotor is not None,
            **carried(response.attrs),
        },
    )
    return ds
