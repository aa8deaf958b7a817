"""The paper's figures in reduced mode: each target runs and shows the qualitative result it
claims (see docs/reproduction.md for the full runs and the comparison with the paper)."""

import json

import numpy as np
import pytest

from mrrotor.cli import main
from mrrotor.plots.reproduce import reproduce


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro")
    return out, reproduce("all", out, quick=True)


def test_every_target_writes_its_figure_and_data(quick):
    out, res = quick
    for name in ("fig6", "fig7", "fig9", "fig10", "fig11", "fig12", "fig13", "fig14"):
        assert (out / f"{name}.png").stat().st_size > 5000
    assert len(list(out.glob("*.nc"))) >= 8


def test_fig6_misalignment_orbits_grow_linearly_with_the_offset(quick):
    _, res = quick
    for kind in ("radial_offset", "angular_offset"):
        rows = res["fig6"][kind]
        assert all(r["regime"] == "periodic" for r in rows)
        pp = np.array([max(r["x_pp_um"], r["y_pp_um"]) for r in rows])
        v = np.array([r["value"] for r in rows])
        assert np.all(np.diff(pp) > 0)
        # small offsets: the orbit size follows the offset (near-linear response)
        assert pp[1] / pp[0] == pytest.approx(v[1] / v[0], rel=0.3)
    # a 2x component appears (the superharmonic of misalignment)
    assert res["fig6"]["radial_offset"][-1]["y_2x_over_1x"] > 0.01


def test_fig7_500_rad_s_is_above_the_whirl_threshold(quick):
    _, res = quick
    f7 = res["fig7"]
    assert f7["whirl_threshold_rad_s"] < 500.0
    assert "periodic" not in f7["regimes"]  # whirl, not a synchronous orbit


def test_mr_current_stiffens_and_shrinks(quick):
    _, res = quick
    f13 = res["fig13"]
    assert f13["I=1A"]["y_pp_um"] < f13["I=0A"]["y_pp_um"]
    assert np.hypot(*f13["I=1A"]["centre_um"]) < np.hypot(*f13["I=0A"]["centre_um"])
    f11 = res["fig11"]
    assert 0 < f11["amplitude_after_transient_um"] < f11["peak_transient_um"]


def test_no_critical_speed_is_printed_for_a_window_edge(quick):
    # the run-ups of the Table 2 rotor show no resonance below 60 Hz: the largest amplitude is
    # the start transient at the low end of the window, which is no critical speed
    _, res = quick
    for fig in ("fig10", "fig14"):
        f = res[fig]
        assert f["critical_speed_hz"] is None
        assert any("no resonance peak inside the ramp" in c for c in f["caveats"])
    assert res["fig14"]["critical_speed_rise_percent"] is None
    assert any("+23 %" in c for c in res["fig14"]["caveats"])
    assert any("oil-whirl threshold" in c for c in res["fig7"]["caveats"])
    assert any("0.8 um" in c for c in res["fig11"]["caveats"])


def test_cli_reproduce_quick(tmp_path, capsys):
    assert main(["reproduce", "fig11", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "amplitude_after_transient_um" in out
    # the caveat of docs/reproduction.md, next to the figure it qualifies
    assert "  note: the amplitude is" in out and "docs/reproduction.md" in out
    merit = json.loads((tmp_path / "figures_of_merit.json").read_text())
    assert "fig11" in merit
