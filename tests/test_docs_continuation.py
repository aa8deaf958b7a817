"""The numbers docs/continuation.md and docs/reproduction.md quote for the Table 1 rotor come
from benches/continuation_figure.py: its forced example (2 um of radial coupling offset) run
here, every special point it prints quoted in the docs with its speed to the digits quoted, and
the unforced rotor's Hopf points (the equilibrium branch only: no limit cycles, a second)."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import pytest
from scripts import bench

import mrrotor as mr

ROOT = Path(__file__).resolve().parent.parent
DOC = (ROOT / "docs" / "continuation.md").read_text()
REPRODUCTION = (ROOT / "docs" / "reproduction.md").read_text()


def _figure_script():
    return bench("continuation_figure")


def _quoted(text: str, value: float, digits: int) -> bool:
    return f"{value:.{digits}f}" in text


@pytest.fixture(scope="module")
def forced():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mr.ModelWarning)
        _, lines = _figure_script().forced_points()
    return lines


def test_the_forced_example_reaches_the_end_of_its_range(forced):
    assert "reached the end of the parameter range" in forced[0], forced


def test_the_docs_quote_every_special_point_of_the_forced_example(forced):
    points = forced[1:]
    # the two whirl pairs of the rotor leave the unit circle: nothing else on 100-1000 rad/s
    assert [p.split(" at ")[0] for p in points] == ["neimark_sacker"] * 2, points
    for line in points:
        speed = float(re.search(r" at ([0-9.]+) rad/s", line).group(1))
        # the docs give 7 decimals in the method's text, 2 in the reproduction's summary
        assert _quoted(DOC, speed, 7), (line, "not in docs/continuation.md")
        assert _quoted(REPRODUCTION, speed, 2), (line, "not in docs/reproduction.md")
        assert "supercritical" in line
    assert "forward cylindrical" in points[0] and "forward conical" in points[1], points
    # the wrong stability limit the docs once gave
    assert "430.66" not in DOC + REPRODUCTION


def test_the_docs_quote_the_unforced_hopf_points():
    rotor = mr.examples.misaligned_rotor()
    rotor.couplings[0].radial_offset = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mr.ModelWarning)
        res = mr.continuation(rotor, "speed", 100.0, 1000.0, switch=False, progress=False)
    hopf = [s for s in res.special_points if s.kind == "hopf"]
    assert len(hopf) == 2, res
    for s in hopf:
        assert _quoted(DOC, s.parameter, 3), (s.parameter, "not in docs/continuation.md")
        assert s.criticality == "supercritical"
