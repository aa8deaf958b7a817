"""matplotlib figures (publication quality, SI units on the axes; rpm and Hz where customary)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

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
