"""Figures of the closed loops of magnetic bearings: the ISO 14839-3 sensitivity functions with
their zone limits."""

from __future__ import annotations

import numpy as np

from ._common import _style, plt

_ZONE_COLOURS = ("#d9f0d3", "#fff7bc", "#fdd0a2", "#fcbba1")


def sensitivity(ds, ax=None, channels=None):
    """Sensitivity magnitudes (dB) of :func:`mrrotor.linear.sensitivity` against frequency (Hz,
    log), one curve per channel (``channels``: their indices, default all), with the zone limits
    of ISO 14839-3 (A/B 9.5 dB, B/C 12 dB, C/D 14 dB) as shaded bands and each peak marked."""
    from ..linear.control import ZONE_LIMITS, ZONES

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    f = ds.frequency.values
    chans = ds.channel.values if channels is None else np.atleast_1d(channels)
    top = max(float(np.max(ds.sensitivity_db.values)) + 3.0, 20 * np.log10(ZONE_LIMITS[-1]) + 4)
    bottom = min(float(np.min(ds.sensitivity_db.values)) - 3.0, -20.0)
    edges = [bottom, *(20 * np.log10(z) for z in ZONE_LIMITS), top]
    for k, name in enumerate(ZONES):
        ax.axhspan(edges[k], edges[k + 1], color=_ZONE_COLOURS[k], alpha=0.6, lw=0)
        ax.annotate(
            f"zone {name}",
            (f[0], edges[k + 1] if k < 3 else edges[k]),
            xytext=(4, -12 if k < 3 else 4),
            textcoords="offset points",
            fontsize=8,
        )
    for j in chans:
        d = ds.sel(channel=j)
        label = (
            f"bearing {int(d.bearing)} {d.axis.item()}: peak {float(d.peak_sensitivity_db):.1f} dB"
        )
        label += f" (zone {d.zone.item()})"
        (line,) = ax.semilogx(f, d.sensitivity_db.values, lw=1.4, label=label)
        ax.plot(
            float(d.peak_frequency_hz), float(d.peak_sensitivity_db), "o", color=line.get_color()
        )
    ax.set_ylim(bottom, top)
    ax.set_xlim(f[0], f[-1])
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("sensitivity |S| [dB]")
    ax.set_title("Sensitivity functions (ISO 14839-3)")
    ax.legend(fontsize=8, loc="lower right")
    _style(ax)
    return ax.figure
