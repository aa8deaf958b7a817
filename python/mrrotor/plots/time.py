"""Figures of time responses: orbits, time traces, spectra and full spectra."""

from __future__ import annotations

import numpy as np

from ._common import UM, _clearance, _speed_text, _style, plt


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
