"""Figures of MR devices: run-ups at several coil currents or schedules."""

from __future__ import annotations

import numpy as np

from ._common import UM, _style, plt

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
