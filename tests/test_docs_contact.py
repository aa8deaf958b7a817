"""The numbers docs/contact.md quotes come from benches/contact_figure.py: its four cases run
here (each in the regime its name says) and the dry-whip closed form, every figure quoted in
the docs to the digits the script prints."""

from __future__ import annotations

from pathlib import Path

import pytest
from scripts import bench

ROOT = Path(__file__).resolve().parent.parent
DOC = (ROOT / "docs" / "contact.md").read_text()


def _script():
    return bench("contact_figure")


@pytest.fixture(scope="module")
def script():
    return _script()


@pytest.fixture(scope="module")
def runs(script):
    return script.cases()


def test_each_case_is_in_the_regime_it_is_named_for(runs):
    for name, (_, _, c) in runs.items():
        assert c.regime == name, (name, c)


def test_the_docs_quote_every_case(runs):
    for name, (_, _, c) in runs.items():
        rows = DOC.splitlines()
        row = next(r for r in rows if r.startswith(f"| {name} |") and "rad/s" in r)
        for text in (
            f"| {c.regime} |",
            f"| {100 * c.contact_fraction:.1f} % |",
            f"| {c.impacts_per_revolution:.2f} |",
            f"| {c.whirl_ratio:+.4f} |",
            f"| {c.max_normal_force:.4g} N |",
        ):
            assert text in row, (name, text, row)


def test_the_docs_quote_the_dry_whip_closed_form(script, runs):
    w = script.dry_whip()
    for text in (
        f"w_b = {w['whirl']:.2f} rad/s",
        f"a whirl ratio of {-w['whirl'] / 300:+.4f}",
        f"{w['radius'] * 1e3:.3f} mm",
        f"here {w['mu_min']:.4f}",
    ):
        assert text in DOC, text
    # the case the docs show whips above mu_min at the closed form's whirl
    _, _, c = runs["dry whip"]
    assert script.CASES["dry whip"][1]["friction"] > w["mu_min"]
    assert c.whirl_ratio == pytest.approx(-w["whirl"] / 300, rel=5e-4)


def test_the_docs_quote_the_grazing_of_the_rub_rotor(script):
    import warnings

    import mrrotor as mr

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mr.ModelWarning)
        res = mr.continuation(mr.examples.rub_rotor(), "speed", 50.0, 130.0, node=1, progress=False)
    (g,) = [s for s in res.special_points if s.kind == "grazing"]
    assert f"grazing is\nat {g.parameter:.4f} rad/s" in DOC, g.parameter
    assert "gives 79.4186 rad/s" in DOC
