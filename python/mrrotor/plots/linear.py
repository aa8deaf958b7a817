"""Figures of the linear analyses: Campbell diagrams, Bode and polar plots of the unbalance
response, mode shapes."""

from __future__ import annotations

import numpy as np

from .. import _bounds as bounds
from ._common import RPM, UM, _style, plt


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
