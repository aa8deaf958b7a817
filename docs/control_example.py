"""The example of docs/control.md: a flexible rotor on two active magnetic bearings with PID
control, its closed-loop modes and the ISO 14839-3 sensitivity functions of its four channels.

    python docs/control_example.py [figure.png]

prints the numbers docs/control.md quotes and writes the sensitivity figure (default
docs/img/amb_sensitivity.png). tests/test_docs_control.py runs it."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np

import mrrotor as mr

STEEL = mr.Material(density=7800.0, youngs_modulus=2.1e11, poisson_ratio=0.3)


def rotor(damping_beta: float = 2e-6) -> mr.Rotor:
    """A 0.5 m shaft of 50 mm in 10 elements with a 5 kg disk in the middle, on two magnetic
    bearings at nodes 1 and 9: a digital PID at 10 kHz with 50 us of delay, the sensors behind
    a 50 us low-pass; the shaft's material damping as stiffness-proportional damping
    ``damping_beta`` (s)."""
    shaft = mr.Shaft(element_lengths=[0.05] * 10, outer_diameters=0.05, material=STEEL)
    disk = mr.Disk(node=5, mass=5.0, polar_inertia=0.02, diametral_inertia=0.01, unbalance=1e-5)
    pid = mr.PIDController(kp=16_000.0, ki=2.0e5, kd=18.0, derivative_time_constant=1e-4)
    amb = dict(
        air_gap=5e-4,
        bias_current=2.0,
        force_constant=2.5e-6,
        current_limit=4.0,
        sensor=mr.Sensor(filter_time_constant=5e-5),
        controller=pid,
        sampling_period=1e-4,
        delay=5e-5,
    )
    bearings = [mr.MagneticBearing(node=n, **amb) for n in (1, 9)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mr.ModelWarning)
        return mr.Rotor(shafts=[shaft], disks=[disk], bearings=bearings, damping_beta=damping_beta)


def main(figure: Path | None = None) -> list[str]:
    """The lines docs/control.md quotes; the figure written to ``figure`` (None: not drawn)."""
    r = rotor()
    lines = []
    ks, ki = r.bearings[0].linearization
    lines.append(f"ks = {ks:.4g} N/m, ki = {ki:.4g} N/A")
    modes = r.modal(0.0)
    lines.append(f"closed loop at rest: max growth rate {modes.max_growth_rate:.2f} 1/s")
    for m in modes[:4]:
        lines.append(f"mode {m.frequency_hz:.2f} Hz, damping ratio {m.damping_ratio:.4f}")
    # without material damping the loops' phase lag destabilises the first bending mode
    bare = rotor(0.0).modal(0.0)
    top = bare.eigenvalues[bare.eigenvalues.real.argmax()]
    lines.append(
        f"without material damping: growth rate {top.real:.2f} 1/s at"
        f" {abs(top.imag) / (2 * np.pi):.1f} Hz"
    )
    s = r.sensitivity(0.0)
    for j in s.channel.values:
        d = s.sel(channel=j)
        lines.append(
            f"bearing {int(d.bearing)} {d.axis.item()}: peak {float(d.peak_sensitivity):.3f}"
            f" ({float(d.peak_sensitivity_db):.2f} dB) at {float(d.peak_frequency_hz):.1f} Hz,"
            f" zone {d.zone.item()}, gain margins {float(d.gain_margin_lower_db):.2f} /"
            f" +{float(d.gain_margin_upper_db):.2f} dB, phase margin"
            f" {float(d.phase_margin_deg):.1f} deg"
        )
    if figure is not None:
        import mrrotor.plots as mp

        fig = mp.sensitivity(s, channels=[0, 2])
        fig.savefig(figure, bbox_inches="tight")
        mp.plt.close(fig)
    return lines


if __name__ == "__main__":
    out = (
        Path(sys.argv[1])
        if len(sys.argv) > 1
        else Path(__file__).parent / "img" / "amb_sensitivity.png"
    )
    print("\n".join(main(out)))
