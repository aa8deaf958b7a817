"""Analyses of nonlinear responses: steady state, Poincare sections, classification, spectra,
bifurcation diagrams, waterfall and run-up diagrams."""

from .classify import (
    Classification,
    classify,
    dominant_lines,
    full_spectrum,
    period_of,
    spectrum,
    zero_one_test,
)

__all__ = [
    "Classification",
    "classify",
    "dominant_lines",
    "full_spectrum",
    "period_of",
    "spectrum",
    "zero_one_test",
]
