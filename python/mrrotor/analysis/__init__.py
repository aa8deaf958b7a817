"""Analyses of nonlinear responses: steady state, Poincare sections, classification, spectra,
bifurcation diagrams, waterfall and run-up diagrams."""

from .classify import (
    Classification,
    classify,
    dominant_lines,
    full_spectrum,
    period_of,
    settling_drift,
    spectrum,
    zero_one_test,
)
from .contact import ContactRegime, add_contact_state, contact_regime
from .diagrams import run_up, waterfall

__all__ = [
    "ContactRegime",
    "add_contact_state",
    "contact_regime",
    "run_up",
    "waterfall",
    "Classification",
    "classify",
    "dominant_lines",
    "full_spectrum",
    "period_of",
    "settling_drift",
    "spectrum",
    "zero_one_test",
]
