"""Figures of one bearing: film pressure, equilibrium locus, dynamic coefficients."""

from __future__ import annotations

import numpy as np

from ._common import _style, plt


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
