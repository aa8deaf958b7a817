"""Figures of continuation results: branches against the parameter with their stability and
special points."""

from __future__ import annotations

import numpy as np

from ._common import RPM, UM, _speed_text, _style, plt

_SPECIAL_MARKERS = {
    "fold": ("o", "k", "fold"),
    "branch_point": ("D", "C5", "branch point"),
    "period_doubling": ("s", "C3", "period doubling"),
    "neimark_sacker": ("^", "C2", "Neimark-Sacker"),
    "hopf": ("*", "C1", "Hopf"),
}


def _at_special(b, s, var: str, nd) -> tuple[float, float]:
    """(parameter, ``var``) of special point ``s`` on its branch ``b``: ``var`` interpolated in
    the parameter between the branch points either side of it."""
    k = min(s.point, b.sizes["point"] - 1)
    k2 = min(k + 1, b.sizes["point"] - 1)
    p0, p1 = b.parameter.values[[k, k2]]
    v0, v1 = b[var].sel(node=nd).values[[k, k2]]
    f = 0.0 if p1 == p0 else (s.parameter - p0) / (p1 - p0)
    return float(s.parameter), float(v0 + np.clip(f, 0, 1) * (v1 - v0))


def _branch_segments(p: np.ndarray, v: np.ndarray, stable: np.ndarray, cuts: dict):
    """Polylines (p, v, stable) of equal stability. Where stability changes between points k and
    k + 1 the lines meet at ``cuts[k]`` (the located special point, (p, v)), else halfway."""
    runs: list[tuple[np.ndarray, np.ndarray, bool]] = []
    if len(p) == 0:
        return runs
    ps, vs = [p[0]], [v[0]]
    for k in range(len(p) - 1):
        if stable[k + 1] != stable[k]:
            pc, vc = cuts.get(k, (0.5 * (p[k] + p[k + 1]), 0.5 * (v[k] + v[k + 1])))
            runs.append((np.array([*ps, pc]), np.array([*vs, vc]), bool(stable[k])))
            ps, vs = [pc], [vc]
        ps.append(p[k + 1])
        vs.append(v[k + 1])
    runs.append((np.array(ps), np.array(vs), bool(stable[-1])))
    return runs


def _distinct(points):
    """The special points without repeats (the same kind at the same parameter and branch)."""
    out, keys = [], set()
    for s in points:
        key = (s.kind, s.branch, float(np.float32(s.parameter)))
        if key not in keys:
            keys.add(key)
            out.append(s)
    return out


def continuation(res, node=None, ax=None, var="x_max", scale=UM, bifurcation_ds=None):
    """Branches of :func:`mrrotor.continuation` against the parameter: ``var`` (``x_max``,
    ``x_min``, ``y_max``, ``y_min``, ``amplitude`` or ``radius_pp``, in um) of ``node`` (default:
    the first kept), stable parts solid, unstable dashed (the style changes at the located
    special point), one colour per branch, the special points marked; optionally over a
    brute-force :func:`mrrotor.bifurcation` diagram (its peaks of x)."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7.5, 4.5), dpi=120)
    par = res.parameter
    xscale, xunit = (RPM, " [rpm]") if par == "speed" else (1.0, "")
    if bifurcation_ds is not None:
        vals = bifurcation_ds.value.values
        peaks = bifurcation_ds.peak_x.values
        xs = np.repeat(vals, peaks.shape[1]) * xscale
        ys = peaks.ravel() * scale
        ok = np.isfinite(ys)
        ax.plot(xs[ok], ys[ok], ".", color="0.6", ms=2, label="transients (peaks of x)")
    special = _distinct(res.special_points)
    for i, b in enumerate(res.branches):
        if b.sizes.get("point", 0) == 0:
            continue
        nd = b.node.values[0] if node is None else node
        cuts = {}
        for s in special:
            if s.branch == i and s.point not in cuts:
                cuts[s.point] = _at_special(b, s, var, nd)
        p = b.parameter.values
        v = b[var].sel(node=nd).values
        colour = f"C{i % 10}"
        for j, (pp, vv, st) in enumerate(_branch_segments(p, v, b.stable.values, cuts)):
            label = f"branch {i} ({b.attrs['kind']})" if j == 0 else None
            ls = "-" if st else "--"
            ax.plot(pp * xscale, vv * scale, ls, color=colour, lw=1.4, label=label)
    seen = set()
    for s in special:
        b = res.branches[s.branch]
        if b.sizes.get("point", 0) == 0:
            continue
        marker, colour, name = _SPECIAL_MARKERS.get(s.kind, ("x", "k", s.kind))
        nd = b.node.values[0] if node is None else node
        ps, vs = _at_special(b, s, var, nd)
        ax.plot(
            ps * xscale,
            vs * scale,
            marker,
            color=colour,
            ms=8 if marker == "*" else 6,
            mec="k",
            mew=0.6,
            label=None if s.kind in seen else name,
            zorder=5,
        )
        seen.add(s.kind)
    ax.set_xlabel(par + xunit)
    labels = {"x_max": "max x", "x_min": "min x", "y_max": "max y", "y_min": "min y"}
    ax.set_ylabel(f"{labels.get(var, var)} [um]")
    speed = res.attrs.get("speed")
    title = "continuation (solid: stable, dashed: unstable)"
    if speed is not None and par != "speed":
        title += f", {_speed_text(float(speed))}"
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    return _style(ax).figure
