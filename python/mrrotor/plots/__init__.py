"""matplotlib figures (publication quality, SI units on the axes; rpm and Hz where customary),
by kind: :mod:`.time` (orbits, traces, spectra), :mod:`.diagrams` (bifurcation, waterfall,
run-up), :mod:`.branches` (continuation), :mod:`.linear` (Campbell, Bode, polar, mode shapes),
:mod:`.bearings` (one bearing), :mod:`.control` (sensitivity functions),
:mod:`.contact` (orbits in a contact ring, contact forces), :mod:`.mr_devices` (MR run-ups);
:mod:`.reproduce` builds the reference paper's figures."""

from ._common import RPM, UM, matplotlib, plt
from .bearings import (
    coefficients,
    locus,
    pressure,
)
from .branches import (
    continuation,
)
from .contact import (
    contact_forces,
    contact_orbit,
)
from .control import (
    sensitivity,
)
from .diagrams import (
    REGIME_COLOURS,
    bifurcation,
    run_up,
    waterfall,
)
from .linear import (
    bode,
    campbell,
    campbell_modes,
    mode_shape_2d,
    mode_shape_3d,
    polar,
)
from .mr_devices import (
    mr_run_ups,
)
from .time import (
    full_spectrum,
    orbit,
    spectrum_plot,
    time_trace,
)

__all__ = [
    "REGIME_COLOURS",
    "RPM",
    "UM",
    "bifurcation",
    "bode",
    "campbell",
    "campbell_modes",
    "coefficients",
    "contact_forces",
    "contact_orbit",
    "continuation",
    "full_spectrum",
    "locus",
    "matplotlib",
    "mode_shape_2d",
    "mode_shape_3d",
    "mr_run_ups",
    "orbit",
    "plt",
    "polar",
    "pressure",
    "run_up",
    "sensitivity",
    "spectrum_plot",
    "time_trace",
    "waterfall",
]
