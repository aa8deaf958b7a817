"""Figures of sweeps over a parameter: bifurcation diagrams, waterfalls, run-ups."""

from __future__ import annotations

import numpy as np

from ._common import RPM, UM, _speed_text, _style, plt

REGIME_COLOURS = {
    "periodic": "k",
    "quasi-periodic": "C0",
    "chaotic": "C3",
    "not settled": "0.6",
}


def bifurcation(ds, ax=None, scale=UM, var="x", what="section"):
    """Bifurcation diagram from :func:`mrrotor.bifurcation`: the section points (or the peaks of
    x with ``what="peaks"``) against the parameter, coloured by the regime of each value
    (failed values marked on the axis)."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7.5, 4.5), dpi=120)
    vals = ds.value.values
    data = ds[var].values if what == "section" else ds.peak_x.values
    par = ds.attrs["parameter"]
    xscale, xunit = 1.0, ""
    if par == "speed":
        xscale, xunit = RPM, " [rpm]"
    elif par.endswith("offset") and np.nanmax(np.abs(vals)) < 1e-3:
        xscale, xunit = 1e6, " [um]" if "radial" in par else " [urad]"
    regimes = ds.regime.values
    for regime in np.unique(regimes):
        sel = regimes == regime
        xs = np.repeat(vals[sel], data.shape[1]) * xscale
        ys = data[sel].ravel() * scale
        ok = np.isfinite(ys)
        if regime in ("failed", "not computed"):
            if sel.any():
                ax.plot(
                    vals[sel] * xscale,
                    np.zeros(sel.sum()),
                    "rx",
                    ms=5,
                    label=regime,
                    transform=ax.get_xaxis_transform(),
                )
            continue
        ax.plot(xs[ok], ys[ok], ".", color=REGIME_COLOURS.get(regime, "C4"), ms=2, label=regime)
    ax.set_xlabel(par + xunit)
    ax.set_ylabel(f"{'section ' + var if what == 'section' else 'peaks of x'} [um]")
    speed = ds.attrs.get("speed", np.nan)
    where = f"node {ds.attrs['node']}"
    if par != "speed" and np.isfinite(speed):
        where += f", {_speed_text(float(speed))}"
    ax.set_title(f"bifurcation diagram at {where}", fontsize=10)
    if len(np.unique(regimes)) > 1 or "not settled" in regimes:
        ax.legend(fontsize=8, markerscale=4)
    return _style(ax).figure


def waterfall(wf, ax=None, max_order=3.0, dynamic_range: float = 1e3):
    """Waterfall of steady spectra: amplitude (colour, log scale over ``dynamic_range``) against
    frequency and speed, with the 0.5x, 1x and 2x lines."""
    from matplotlib.colors import LogNorm

    if ax is None:
        _, ax = plt.subplots(figsize=(7.5, 5), dpi=120)
    orders = wf.order.values
    sel = orders <= max_order
    wf = wf.sortby("speed")  # a diagram over increasing speed, whatever order it was run in
    amp = wf.amplitude.values[:, sel] * UM
    speeds = wf.speed.values
    top = np.nanmax(amp) if np.isfinite(amp).any() and np.nanmax(amp) > 0 else 1.0

    def edges(v):
        v = np.asarray(v, dtype=float)
        if v.size == 1:
            return np.array([v[0] * 0.95, v[0] * 1.05])
        mid = 0.5 * (v[1:] + v[:-1])
        return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])

    we, oe = edges(speeds), edges(orders[sel])
    oe[0] = max(oe[0], 0.0)
    fx = np.abs(we[:, None]) * oe[None, :] / (2 * np.pi)  # frequency of each cell corner, Hz
    fastest = float(np.max(np.abs(we)))
    sy = np.repeat(we[:, None] * RPM, oe.size, axis=1)
    shown = np.where(np.isfinite(amp), np.clip(amp, top / dynamic_range, None), np.nan)
    mesh = ax.pcolormesh(
        fx,
        sy,
        shown,
        norm=LogNorm(vmin=top / dynamic_range, vmax=top),
        cmap="viridis",
        shading="flat",
    )
    ax.figure.colorbar(mesh, ax=ax, label="amplitude [um]")
    for k, style in ((0.5, ":"), (1.0, "--"), (2.0, "-.")):
        ax.plot(k * np.abs(we) / (2 * np.pi), we * RPM, style, color="w", lw=1.0)
        ax.annotate(
            f"{k:g}x",
            (k * abs(we[-1]) / (2 * np.pi), we[-1] * RPM),
            xytext=(3, -10),
            textcoords="offset points",
            color="w",
            fontsize=8,
        )
    ax.set_xlim(0, max_order * fastest / (2 * np.pi))
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("speed [rpm]")
    ax.set_title(
        f"waterfall at node {wf.attrs['node']}, {wf.attrs['direction']} displacement", fontsize=10
    )
    return ax.figure


def run_up(ru, ax=None, var="amplitude_y", label=None):
    """Amplitude against speed of :func:`mrrotor.run_up`: the amplitude of each revolution (thin)
    and its running median (thick); the largest smoothed amplitude is marked as a resonance
    only when it lies inside the ramp."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7.5, 4), dpi=120)
    hz = ru.speed.values / (2 * np.pi)
    raw = ru[var].values * UM
    ax.plot(hz, raw, lw=0.5, color="0.7", label="per revolution")
    smooth_var = f"{var}_smooth"
    if smooth_var in ru:
        smooth = ru[smooth_var].values * UM
        ax.plot(
            hz,
            smooth,
            lw=1.6,
            color="C0",
            label=label or f"smoothed over {ru.attrs.get('smooth_revs', '?')} revolutions",
        )
        d = var.rsplit("_", 1)[-1]
        if smooth.size and ru.attrs.get(f"peak_interior_{d}"):
            k = int(np.nanargmax(smooth))
            ax.plot(hz[k], smooth[k], "rv", ms=7)
            ax.annotate(
                f" peak {hz[k]:.3g} Hz ({hz[k] * 60:.0f} rpm)",
                (hz[k], smooth[k]),
                fontsize=8,
                color="r",
                va="bottom",
            )
    direction = var.rsplit("_", 1)[-1]
    ax.set_xlabel("speed [Hz]")
    ax.set_ylabel(f"{direction} amplitude (half peak-to-peak) [um]")
    if hz.size:
        ramp = f"{hz[0]:.3g}-{hz[-1]:.3g} Hz in {ru.attrs.get('duration', float('nan')):g} s"
    else:
        ramp = "no whole revolution recorded"
    ax.set_title(f"run-up at node {ru.attrs['node']}, {ramp}", fontsize=10)
    if ru.attrs.get("error"):
        ax.annotate(
            "run stopped early",
            (0.02, 0.95),
            xycoords="axes fraction",
            color="r",
            fontsize=8,
            va="top",
        )
    ax.legend(fontsize=8)
    return _style(ax).figure
