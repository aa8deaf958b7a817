"""matplotlib figures (publication quality, SI units on the axes; rpm and Hz where customary)."""

from __future__ import annotations

from .._extras import require

matplotlib = require("matplotlib", "plot")
matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import _bounds as bounds  # noqa: E402

RPM = 60.0 / (2.0 * np.pi)


def _style(ax):
    ax.grid(True, alpha=0.3)
    return ax


def campbell(ds, ax=None, harmonics=(1.0,)):
    """Campbell diagram from :func:`mrrotor.linear.campbell`: forward whirl solid, backward
    dashed, the harmonic lines and the critical speeds marked."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    rpm = ds.speed.values * RPM
    for j in ds.mode.values:
        f = ds.frequency_hz.values[:, j]
        wh = ds.whirl.values[:, j]
        for kind, style in (("forward", "-"), ("backward", "--"), ("mixed", ":")):
            fk = np.where(wh == kind, f, np.nan)
            ax.plot(rpm, fk, style, color=f"C{j % 10}", lw=1.4)
    top = np.nanmax(ds.frequency_hz.values) * 1.05
    for h in harmonics:
        ax.plot(rpm, h * ds.speed.values / (2 * np.pi), "k-", lw=0.8, alpha=0.7)
        ax.annotate(f"{h:g}x", (rpm[-1], min(h * ds.speed.values[-1] / (2 * np.pi), top)))
        key = f"critical_speeds_{h:g}x"
        if key in ds:
            for wc in ds[key].values:
                ax.plot(wc * RPM, h * wc / (2 * np.pi), "ro", ms=5)
    ax.set_ylim(0, top)
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel("damped natural frequency [Hz]")
    ax.set_title("Campbell diagram (solid: forward, dashed: backward whirl)")
    _style(ax)
    return ax.figure


UM = 1e6


def _model(ds) -> dict:
    import json

    try:
        return json.loads(ds.attrs.get("model", "{}"))
    except (TypeError, ValueError):
        return {}


def _clearance(ds, node) -> float | None:
    """Radial clearance (m) of a film bearing at ``node`` of the result's model, if any."""
    for b in _model(ds).get("bearings", []):
        if b.get("node") == node and b.get("clearance"):
            return float(b["clearance"])
    return None


def _speed_text(w: float) -> str:
    return f"{w:.4g} rad/s ({w * RPM:.0f} rpm)"


def orbit(ds, node, ax=None, label=None, last_revs: float | None = None, clearance=None):
    """Orbit y(x) at ``node`` of a :func:`mrrotor.Rotor.simulate` result, in um, on equal axes.

    At a film bearing the clearance circle is drawn when the orbit fills a visible part of it
    (``clearance=True`` always, ``False`` never; default: when the journal moves more than 2 %
    of the clearance from the centre), with the bearing centre marked; otherwise the axes zoom
    on the orbit and the title gives the clearance.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 5.5), dpi=120)
    d = ds.sel(node=node)
    if last_revs is not None:
        d = d.where(d.phi >= float(d.phi[-1]) - 2 * np.pi * last_revs, drop=True)
    x, y = d.x.values, d.y.values
    ax.plot(x * UM, y * UM, lw=1.0, label=label)
    c = _clearance(ds, node)
    title = f"orbit at node {node}"
    if c is not None:
        reach = float(np.nanmax(np.hypot(x, y))) if x.size else 0.0
        show = clearance if clearance is not None else reach > 0.02 * c
        if show:
            t = np.linspace(0, 2 * np.pi, 361)
            ax.plot(c * np.cos(t) * UM, c * np.sin(t) * UM, "k-", lw=0.8, label="clearance")
            ax.plot([0], [0], "k+", ms=8)
            title += f" (bearing, clearance circle {c * UM:.4g} um)"
        else:
            title += f" (bearing, clearance {c * UM:.4g} um: orbit near the centre)"
    if "speed" in d.coords and d.speed.size:
        title += f"\n{_speed_text(float(np.mean(d.speed.values)))}"
        if last_revs is not None:
            title += f", last {last_revs:g} revolutions"
    ax.set_xlabel("x [um] (horizontal)")
    ax.set_ylabel("y [um] (vertical, up)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title, fontsize=10)
    if label is not None or c is not None and ax.get_legend_handles_labels()[1]:
        ax.legend(fontsize=8, loc="upper right")
    return _style(ax).figure


def time_trace(ds, node, var="y", ax=None):
    """Displacement against time at ``node``, in um."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5), dpi=120)
    ax.plot(ds.time, ds[var].sel(node=node) * UM, lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{var} [um]")
    ax.set_title(f"{var} at node {node}")
    return _style(ax).figure


def spectrum_plot(freqs, amp, ax=None, speed_hz=None, title="spectrum"):
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5), dpi=120)
    ax.plot(freqs, amp * UM, lw=1.0)
    if speed_hz:
        for k in (0.5, 1, 2):
            ax.axvline(k * speed_hz, color="k", ls=":", lw=0.8)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude [um]")
    ax.set_title(title)
    return _style(ax).figure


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


def pressure(bearing, x, y, vx=0.0, vy=0.0, speed=0.0, ax=None):
    """Mid-plane film pressure around the bearing (MPa against the angle, degrees)."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5), dpi=120)
    th = np.linspace(0, 2 * np.pi, 721)
    p = bearing.pressure(x, y, vx, vy, speed, th)
    ax.plot(np.degrees(th), p / 1e6)
    ax.set_xlabel("angle from +x [deg]")
    ax.set_ylabel("mid-plane pressure [MPa]")
    e = np.hypot(x, y) / bearing.clearance
    ax.set_title(f"film pressure, e/c = {e:.3f}, {speed:g} rad/s")
    return _style(ax).figure


def locus(ds, ax=None):
    """Equilibrium locus of a journal (from :func:`mrrotor.analysis.bearing_maps.locus`) in the
    clearance circle, coloured by speed."""
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 5), dpi=120)
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(np.cos(t), np.sin(t), "k-", lw=0.8)
    e, a = ds.eccentricity_ratio.values, ds.attitude_angle.values
    sc = ax.scatter(e * np.sin(a), -e * np.cos(a), c=ds[ds.eccentricity_ratio.dims[0]].values, s=12)
    ax.figure.colorbar(sc, ax=ax, label=ds.eccentricity_ratio.dims[0])
    ax.set_aspect("equal")
    ax.set_xlabel("x / c")
    ax.set_ylabel("y / c")
    ax.set_title("equilibrium locus")
    return _style(ax).figure


def coefficients(ds, ax=None):
    """Linearized stiffness and damping coefficients against the eccentricity ratio."""
    if ax is None:
        _, ax = plt.subplots(1, 2, figsize=(11, 4), dpi=120)
    e = ds.eccentricity_ratio.values
    for name in ("kxx", "kxy", "kyx", "kyy"):
        ax[0].semilogy(e, np.abs(ds[name].values), label=name)
    for name in ("cxx", "cxy", "cyx", "cyy"):
        ax[1].semilogy(e, np.abs(ds[name].values), label=name)
    ax[0].set_ylabel("|k| [N/m]")
    ax[1].set_ylabel("|c| [N s/m]")
    for a in ax:
        a.set_xlabel("eccentricity ratio")
        a.legend()
        _style(a)
    return ax[0].figure


def full_spectrum(ds, node, ax=None, last_fraction: float = 0.5):
    """Full spectrum of the orbit at ``node`` of a simulation: forward whirl at positive,
    backward at negative frequencies (um), over the last ``last_fraction`` of the record."""
    from ..analysis.classify import full_spectrum as _fs

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5), dpi=120)
    d = ds.sel(node=node)
    n = len(d.time)
    k = int(n * (1 - last_fraction))
    dt = float(d.time[1] - d.time[0])
    f, a = _fs(d.x.values[k:], d.y.values[k:], dt)
    ax.plot(f, a * UM, lw=1.0)
    w = float(np.mean(d.speed.values[k:])) / (2 * np.pi)
    for h in (-1, -0.5, 0.5, 1, 2):
        ax.axvline(h * w, color="k", ls=":", lw=0.7)
    ax.set_xlabel("frequency [Hz] (negative: backward whirl)")
    ax.set_ylabel("amplitude [um]")
    ax.set_title(f"full spectrum at node {node}")
    return _style(ax).figure


# -- linear analyses: unbalance response, mode shapes, tracked Campbell diagram -------------
def _speed_axis(speeds, rpm: bool):
    return (speeds * RPM, "speed [rpm]") if rpm else (speeds, "speed [rad/s]")


def bode(resp, node, ax=None, rpm: bool = True, api=None):
    """Bode plot of :func:`mrrotor.linear.unbalance_response` at ``node``: amplitudes of x, y
    and the major semi-axis (um) and the phases of x and y (degrees, unwrapped) against
    speed. ``api``: the :func:`mrrotor.linear.api684` result, whose critical speeds, half-power
    bands and operating range are marked."""
    if ax is None:
        _, ax = plt.subplots(2, 1, figsize=(7, 6), dpi=120, sharex=True)
    d = resp.sel(node=node)
    s, label = _speed_axis(resp.speed.values, rpm)
    ax[0].plot(s, d.x_amplitude * UM, label="x")
    ax[0].plot(s, d.y_amplitude * UM, label="y")
    ax[0].plot(s, d.major_axis * UM, "k--", lw=1.0, label="major semi-axis")
    for v in ("x", "y"):
        ax[1].plot(s, np.degrees(np.unwrap(d[f"{v}_phase"].values)), label=v)
    if api is not None:
        k = 1.0 if not rpm else RPM
        lo, hi = api.attrs["operating_min"] * k, api.attrs["operating_max"] * k
        ax[0].axvspan(lo, hi, color="0.85", zorder=0, label="operating range")
        p = api.where(api.node == node, drop=True)
        for j in range(p.sizes.get("peak", 0)):
            nc = float(p.critical_speed[j]) * k
            ax[0].plot(nc, float(p.peak_amplitude[j]) * UM, "rv", ms=6)
            n1, n2 = float(p.half_power_low[j]) * k, float(p.half_power_high[j]) * k
            if np.isfinite(n1) and np.isfinite(n2):
                ax[0].hlines(float(p.peak_amplitude[j]) * UM / np.sqrt(2), n1, n2, "r", lw=1.5)
            ax[0].annotate(
                f"AF {float(p.amplification_factor[j]):.3g}",
                (nc, float(p.peak_amplitude[j]) * UM),
                textcoords="offset points",
                xytext=(4, 4),
                fontsize=8,
            )
    ax[0].set_ylabel("amplitude [um]")
    ax[0].set_yscale("log")
    ax[0].legend(fontsize=8)
    ax[1].set_ylabel("phase [deg]")
    ax[1].set_xlabel(label)
    ax[1].legend(fontsize=8)
    ax[0].set_title(f"unbalance response at node {node}")
    for a in ax:
        _style(a)
    return ax[0].figure


def polar(resp, node, direction: str = "x", ax=None, rpm: bool = True, labels: int = 6):
    """Polar plot of the unbalance response phasor of ``direction`` ("x" or "y") at ``node``:
    amplitude (um) at the phase angle, along speed, with a few speeds labelled."""
    if direction not in ("x", "y"):
        raise bounds.bad("direction", direction, "expected 'x' or 'y'")
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 5.5), dpi=120, subplot_kw={"projection": "polar"})
    d = resp.sel(node=node)
    amp = d[f"{direction}_amplitude"].values * UM
    ph = d[f"{direction}_phase"].values
    ax.plot(ph, amp, lw=1.2)
    s, label = _speed_axis(resp.speed.values, rpm)
    for i in np.linspace(0, len(s) - 1, max(labels, 2)).astype(int):
        ax.plot(ph[i], amp[i], "k.", ms=4)
        ax.annotate(f"{s[i]:.4g}", (ph[i], amp[i]), fontsize=7)
    ax.set_title(f"polar plot, {direction} at node {node} [um] (labels: {label})")
    return ax.figure


def _mode_title(shapes, mode) -> str:
    m = shapes.sel(mode=mode)
    return (
        f"mode {mode}: {float(m.frequency_hz):.4g} Hz, {m.whirl.item()} whirl, "
        f"zeta = {float(m.damping_ratio):.3g}, log dec = {float(m.log_dec):.3g} "
        f"at {shapes.attrs['speed_rpm']:.5g} rpm"
    )


def mode_shape_3d(shapes, mode: int = 0, ax=None, orbit_points: int = 60):
    """3-D view of a damped mode from :func:`mrrotor.linear.mode_shapes`: the shaft line at
    the instant of largest deflection (interpolated with the element shape functions), the
    orbit ellipse of every node with its starting point and an arrow in the whirl direction
    (forward: the sense of the spin), the undeformed axis z."""
    if ax is None:
        fig = plt.figure(figsize=(8, 5), dpi=120)
        ax = fig.add_subplot(projection="3d")
    m = shapes.sel(mode=mode)
    zl = shapes.z_line.values
    ax.plot(zl, np.zeros_like(zl), np.zeros_like(zl), "k-.", lw=0.7)
    ax.plot(zl, m.x_line.values.real, m.y_line.values.real, "C0-", lw=2.0, label="t = 0")
    t = np.linspace(0, 2 * np.pi, orbit_points)
    z = shapes.z.values
    X, Y = m.x.values, m.y.values
    colors = {"forward": "C3", "backward": "C2", "straight": "C7", "none": "C7"}
    for k in range(z.size):
        if np.hypot(abs(X[k]), abs(Y[k])) < 1e-6:
            continue
        ox = (X[k] * np.exp(1j * t)).real
        oy = (Y[k] * np.exp(1j * t)).real
        c = colors.get(str(m.node_whirl.values[k]), "C7")
        ax.plot(np.full_like(t, z[k]), ox, oy, color=c, lw=0.8)
        ax.plot([z[k]], [ox[0]], [oy[0]], "o", color=c, ms=3)
        j = max(orbit_points // 12, 1)  # a short arrow along the motion, from t = 0
        ax.quiver(z[k], ox[0], oy[0], 0, ox[j] - ox[0], oy[j] - oy[0], color=c, lw=1.0)
    for name, c in (("forward orbit", "C3"), ("backward orbit", "C2")):
        ax.plot([], [], color=c, label=name)
    ax.set_xlabel("z [m]")
    ax.set_ylabel("x")
    ax.set_zlabel("y")
    ax.set_title(_mode_title(shapes, mode), fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    return ax.figure


def mode_shape_2d(shapes, mode: int = 0, ax=None):
    """Two-plane view of a damped mode: the deflection in the x-z and y-z planes at t = 0 and
    a quarter period later (solid, dashed), with the envelope of the major semi-axis."""
    if ax is None:
        _, ax = plt.subplots(2, 1, figsize=(7, 5.5), dpi=120, sharex=True)
    m = shapes.sel(mode=mode)
    zl = shapes.z_line.values
    for a, v in zip(ax, ("x", "y"), strict=True):
        line = m[f"{v}_line"].values
        a.plot(zl, line.real, "C0-", label="t = 0")
        a.plot(zl, -line.imag, "C1--", label="quarter period later")
        env = np.abs(line)
        a.fill_between(zl, -env, env, color="0.9", zorder=0, label=f"|{v}|")
        a.plot(shapes.z.values, m[v].values.real, "k.", ms=4)
        a.axhline(0, color="k", lw=0.6)
        a.set_ylabel(f"{v} (scaled)")
        a.legend(fontsize=7)
        _style(a)
    ax[1].set_xlabel("z [m]")
    ax[0].set_title(_mode_title(shapes, mode), fontsize=9)
    return ax[0].figure


def campbell_modes(ds, ax=None, harmonics=(1.0,), rpm: bool = True):
    """Campbell diagram of :func:`mrrotor.linear.campbell` with one colour and one legend
    entry per (tracked) mode: solid where it whirls forward, dashed backward, dotted mixed;
    the harmonic lines and the critical speeds (red dots) with their mode."""
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 5), dpi=120)
    s, label = _speed_axis(ds.speed.values, rpm)
    f = ds.frequency_hz.values
    for j in ds.mode.values:
        wh = ds.whirl.values[:, j]
        kinds = [k for k in ("forward", "backward", "mixed") if np.any(wh == k)]
        main = max(kinds, key=lambda k: np.sum(wh == k)) if kinds else "?"
        # a segment takes the whirl of its left end (of its right end at the first speed,
        # where an isotropic rotor at rest has no defined whirl)
        seg = np.concatenate([wh[1:2], wh[1:-1]]) if wh.size > 1 else wh[:0]
        for kind, style in (("forward", "-"), ("backward", "--"), ("mixed", ":")):
            xs, ys = [], []
            for i in np.flatnonzero(seg == kind):
                xs += [s[i], s[i + 1], np.nan]
                ys += [f[i, j], f[i + 1, j], np.nan]
            if xs:
                ax.plot(xs, ys, style, color=f"C{j % 10}", lw=1.4)
        ax.plot([], [], "-", color=f"C{j % 10}", label=f"mode {j} ({main})")
    top = np.nanmax(f) * 1.05 if np.isfinite(f).any() else 1.0
    for h in harmonics:
        ax.plot(s, h * ds.speed.values / (2 * np.pi), "k-", lw=0.8, alpha=0.7)
        ax.annotate(f"{h:g}x", (s[-1], min(h * ds.speed.values[-1] / (2 * np.pi), top)))
        key = f"critical_speeds_{h:g}x"
        if key in ds:
            k = RPM if rpm else 1.0
            for wc in ds[key].values:
                ax.plot(wc * k, h * wc / (2 * np.pi), "ro", ms=5)
    ax.set_ylim(0, top)
    ax.set_xlabel(label)
    ax.set_ylabel("damped natural frequency [Hz]")
    ax.set_title(f"Campbell diagram ({ds.attrs.get('tracking', 'frequency')} tracking)")
    ax.legend(fontsize=7, ncol=2)
    return _style(ax).figure


# -- MR devices ----------------------------------------------------------------------------------
_CASE_LABELS = {
    "off": "0 A",
    "on": "1 A",
    "window": "1 A between the switch speeds",
    "outside": "1 A outside the switch speeds",
}


def mr_run_ups(runs: dict, merit: dict | None = None):
    """Run-ups of an MR-damped rotor at several coil currents or schedules (``{case:
    run_up dataset}``, e.g. from :func:`mrrotor.analysis.mr_demo.damper_demo`): smoothed disk
    amplitude against speed, peaks marked, and the coil current of each case below."""
    fig, (ax, axc) = plt.subplots(
        2, 1, figsize=(8, 6), dpi=120, sharex=True, gridspec_kw={"height_ratios": [3, 1]}
    )
    for j, (name, ru) in enumerate(runs.items()):
        hz = ru.speed.values / (2 * np.pi)
        amp = ru.amplitude_y_smooth.values * UM
        label = _CASE_LABELS.get(name, name)
        if merit and name in merit:
            m = merit[name]
            label += f": peak {m['peak_um']:.0f} um at {m['critical_hz']:.1f} Hz"
        ax.plot(hz, amp, lw=1.6, color=f"C{j}", label=label)
        if amp.size:
            k = int(np.argmax(amp))
            ax.plot(hz[k], amp[k], "v", color=f"C{j}", ms=7)
        if "coil_current" in ru:
            axc.plot(
                hz, np.asarray(ru.coil_current.values).reshape(hz.size, -1)[:, 0], color=f"C{j}"
            )
    sw = next((ru.attrs.get("switch_hz") for ru in runs.values()), None)
    for f in np.atleast_1d(sw if sw is not None else []):
        for a in (ax, axc):
            a.axvline(f, color="0.5", ls=":", lw=1)
    ax.set_ylabel("disk vertical amplitude [um]")
    ax.set_title("run-ups on MR squeeze-film dampers", fontsize=10)
    ax.legend(fontsize=8)
    axc.set_xlabel("speed [Hz]")
    axc.set_ylabel("coil current [A]")
    _style(ax)
    _style(axc)
    fig.tight_layout()
    return fig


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
    runs = []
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
