"""mr.continuation against references computed without it (tests/continuation_cases.py):
fixed-speed shooting and eigenvalues, a rigid-rotor linearization derived from the Ocvirk film,
and transients. These are checks of the method on the issue-21 cases; on main (d6b5c80) most of
them fail, which is what they are for.

Tolerances:
* located points: the method refines to ``refine_rtol`` = 1e-10 relative in the parameter on
  orbits converged to a scaled residual of 1e-9; the references are brentq roots to 1e-12 of
  multipliers of orbits converged to 1e-11 (their spread between shooting tolerances 1e-9 and
  1e-11 is 1e-11 relative). 1e-8 leaves two decades for the branch's own convergence.
* the rigid-rotor Hopf point: the derived model is exact for the rigid shaft; the stiff FE
  shafts differ from it physically by 1.18e9 / E (flexibility) and by their mass (3e-7 at
  0.25 kg/m^3, 1e-9 at 1e-3): 1e-6 against the rigid model where that difference is below
  1e-6 (E 2e15, 2e16), and 1e-8 (E 2e14) or 1e-7 (2e15, 2e16) against the Jeffcott model that
  has both (see the test).
"""

import continuation_cases as cc
import numpy as np
import pytest

import mrrotor as mr


def _points(res, branch=0, kinds=None):
    return [
        s for s in res.special_points if s.branch == branch and (kinds is None or s.kind in kinds)
    ]


def _continue(rotor, lo, hi, **kw):
    return mr.continuation(rotor, "speed", lo, hi, progress=False, **kw)


def _whirl_onset(rotor, wh, lo, hi, criticality):
    """The continuation from ``lo`` to ``hi`` and its one Hopf point, checked: refined at the
    threshold ``wh``, of ``criticality``."""
    res = _continue(rotor, lo, hi)
    hopf = _points(res, kinds=("hopf",))
    assert len(hopf) == 1, res
    h = hopf[0]
    assert h.refined and h.parameter == pytest.approx(wh, rel=1e-8)
    assert h.criticality == criticality
    return res, h


def _cycle(rotor, w):
    """The small whirl cycle fixed-speed shooting finds at w from the equilibrium displaced
    along the critical mode (the first start that does not fall back to the equilibrium)."""
    for a in (0.005, 0.02, 0.05, 0.1):
        found = cc.small_cycle(rotor, w, a)
        if found is not None and found[0] > 1e-4:
            return found
    return None


# -- the references themselves -------------------------------------------------------------------


def test_ocvirk_quadrature_is_the_core_film():
    # the derivation's film (quadrature of docs/physics.md's integral) against the core's closed
    # form: two independent implementations of one law, to rounding
    film = cc.Film()
    b = mr.ShortBearing(node=0, radius=0.025, length=0.020, clearance=1e-4, viscosity=0.02)
    for state in [(2.8e-5, -1.2e-5, 0, 0, 814.0), (1e-5, -6e-5, 1e-3, -2e-3, 500.0)]:
        f, jac = cc.ocvirk_force(film, *state, jacobian=True)
        assert np.allclose(f, b.force(*state), rtol=1e-12, atol=0)
        scale = np.abs(jac).max()
        assert np.abs(jac - b.jacobian(*state)).max() < 1e-12 * scale
    # the closed-form Ocvirk eccentricity and the quadrature force agree at the equilibrium
    q = cc.ocvirk_equilibrium(film, 98.1, 814.76)
    assert np.allclose(cc.ocvirk_force(film, *q, 0, 0, 814.76), [0, 98.1], rtol=0, atol=1e-9)
    assert np.hypot(*q) / 1e-4 == pytest.approx(0.30605, abs=1e-5)


def test_jeffcott_model_is_the_fe_model_where_that_is_well_conditioned():
    # E 2e12: the shaft 1e5 times stiffer than the films, but its local modes only 1e4 above
    # the whirl: linear_stability's eigenvalues are good to ~1e-9 there; the derived model
    # (massless journals, the shaft's mass on the disk, its compliance in series) is exact to
    # ~1e-11 (mass on the journals times the flexibility)
    r = cc.stiff_shaft_rotor(2e12, 0.25)
    ref = cc.case2_hopf(2e12, 0.25)
    assert cc.hopf_speed(r, 790, 840) == pytest.approx(ref, rel=2e-8)
    # the physical shift from the rigid rotor is the flexibility's, 1.18e9 / E
    rigid = cc.rigid_rotor_hopf(20.0 + 0.25 * np.pi * 0.05**2 / 4 * 0.2)
    assert (ref - rigid) / rigid == pytest.approx(-1.1774e9 / 2e12, rel=2e-3)


# -- case 1: the flagship, and range and step independence ----------------------------------------


@pytest.fixture(scope="module")
def flagship_reference():
    """The forced flagship's Neimark-Sacker points by fixed-speed shooting (brentq of the order
    statistic of the multiplier moduli)."""
    ref = cc.Reference(cc.flagship(), True)
    out = []
    for lo, hi, k in ((380.0, 385.0, 0), (445.0, 455.0, 2)):
        w = ref.root(lo, hi, k)
        v = cc.crossing_value(ref(w).values, True, k)
        assert cc.kind_of(v, True) == "neimark_sacker"
        out.append((w, v))
    # the documented values (docstring of cc.flagship)
    assert out[0][0] == pytest.approx(382.43613, abs=1e-5)
    assert out[1][0] == pytest.approx(449.03140, abs=1e-5)
    return out


@pytest.mark.parametrize("step", [0.02, 0.005])
@pytest.mark.parametrize("lo, hi", [(100.0, 1000.0), (300.0, 900.0), (350.0, 500.0)])
def test_flagship_points_do_not_depend_on_range_or_step(flagship_reference, lo, hi, step):
    res = _continue(cc.flagship(), lo, hi, step=step)
    pts = _points(res)
    got = sorted(s.parameter for s in pts)
    want = [w for w, _ in flagship_reference]
    # exactly the two pairs that leave the unit circle; nothing at 430.66 (the issue's
    # unrefined point of modulus 0.947)
    assert len(got) == 2, res
    for s, (w, v) in zip(sorted(pts, key=lambda s: s.parameter), flagship_reference, strict=True):
        assert s.kind == "neimark_sacker" and s.refined
        assert s.parameter == pytest.approx(w, rel=1e-8)
        # the critical multiplier is the crossing pair's, on the circle
        assert abs(abs(s.critical) - 1) < 1e-6
        assert abs(np.angle(s.critical)) == pytest.approx(abs(np.angle(v)), abs=1e-5)
    assert res.branches[0].parameter.values.max() == pytest.approx(hi)
    assert got == pytest.approx(want, rel=1e-8)


def test_special_points_name_their_mode(flagship_reference):
    # the crossing pair's mode, from linear_stability's eigenvectors at the reference Hopf
    # points: the cylindrical whirl first, then the conical one, both forward. Expects the
    # fields SpecialPoint.whirl ("forward" / "backward") and SpecialPoint.mode_shape
    # ("cylindrical" / "conical"), which main does not have yet.
    free = cc.flagship(0.0)
    ref = cc.Reference(free, False)
    want = []
    for lo, hi, k in ((380.0, 385.0, 0), (445.0, 455.0, 2)):
        w = ref.root(lo, hi, k)
        want.append(cc.mode_of(free, w, k // 2))
    assert want == [("forward", "cylindrical"), ("forward", "conical")]
    # only the equilibrium branch is looked at: no limit cycles
    unforced = _points(_continue(free, 300.0, 500.0, switch=False), kinds=("hopf",))
    forced = _points(_continue(cc.flagship(), 300.0, 500.0), kinds=("neimark_sacker",))
    for pts in (unforced, forced):
        pts = sorted(pts, key=lambda s: s.parameter)
        assert len(pts) == 2
        assert [(s.whirl, s.mode_shape) for s in pts] == want


# -- case 2: conditioning independence -------------------------------------------------------------


@pytest.mark.parametrize(
    "youngs, density, tol", [(2e14, 0.25, 1e-8), (2e15, 0.01, 1e-7), (2e16, 1e-3, 1e-7)]
)
@pytest.mark.parametrize("lo, hi", [(700.0, 900.0), (100.0, 1000.0)])
def test_stiff_shaft_hopf_point_is_the_rigid_rotors(youngs, density, tol, lo, hi):
    # tol against the Jeffcott model (exact to ~1e-11 for these shafts): at 2e14 the
    # equilibrium's one-revolution map locates the point 2e-10 from it, so 1e-8; at 2e15 and
    # 2e16 the map is 1e-8 and 1e-7 off (its shooting converges to 1e-9 and 1e-7 only): 1e-7
    rigid = cc.rigid_rotor_hopf()  # 814.76032 rad/s
    model = cc.case2_hopf(youngs, density)  # with the shaft's flexibility and mass
    res = _continue(cc.stiff_shaft_rotor(youngs, density), lo, hi)
    hopf = _points(res, kinds=("hopf",))
    assert len(hopf) == 1, res
    h = hopf[0]
    assert h.refined
    assert h.parameter == pytest.approx(model, rel=tol)
    if abs(model - rigid) < 1e-6 * rigid:
        # the shaft stiff and light enough to be the rigid rotor physically (6e-7 at 2e15, 6e-8
        # at 2e16): the same point as the rigid-rotor linearization to 1e-6
        assert h.parameter == pytest.approx(rigid, rel=1e-6)
    # the whirl frequency: the model's critical eigenvalue there
    w = cc.whirl_eigenvalue(cc.case2_eigenvalues(youngs, density, model)).imag
    assert h.frequency == pytest.approx(w, rel=1e-7)
    # no fold on the equilibrium branch (the chatter between 855 and 858 rad/s)
    assert not _points(res, kinds=("fold", "branch_point")), res


# -- case 3: the pair that crosses, not a stiff one -----------------------------------------------


@pytest.fixture(scope="module")
def light_journal_reference():
    r = cc.light_journal_rotor()
    ref = cc.Reference(r, True)
    w = ref.root(695.0, 710.0, 0)
    v = cc.crossing_value(ref(w).values, True, 0)
    near = cc.modes(r, ref(w).orbit)
    return w, v, near


def test_light_journal_reference_has_stiff_multipliers_near_one(light_journal_reference):
    # what makes the case hard: unresolved journal modes whose multipliers sit just inside the
    # circle near +1, nearer to it than the whirl pair is a few percent from the crossing
    w, v, near = light_journal_reference
    assert w == pytest.approx(701.98923, abs=1e-4)
    assert cc.kind_of(v, True) == "neimark_sacker" and v.real < -0.99
    stiff = [m for m in near if m["stiff"]]
    assert len(stiff) >= 4
    assert all(m["f_dt"] > 1e3 and 0.97 < abs(m["mu"]) < 1 for m in stiff)
    whirl = [m for m in near if not m["stiff"]]
    assert whirl and whirl[0]["f_dt"] < 0.05


@pytest.mark.parametrize("span", [0.5, 0.2, 0.1])
def test_light_journal_neimark_sacker_point(light_journal_reference, span):
    w, v, _ = light_journal_reference
    res = _continue(cc.light_journal_rotor(), 702.69 * (1 - span), 702.69 * (1 + span))
    pts = _points(res)
    assert len(pts) == 1, res
    s = pts[0]
    assert s.kind == "neimark_sacker" and s.refined
    assert s.parameter == pytest.approx(w, rel=1e-8)
    assert abs(s.critical - v) < 1e-5


# -- case 4 and its counterpart: criticality against transients ----------------------------------


@pytest.fixture(scope="module")
def subcritical():
    r = cc.subcritical_rotor()
    wh = cc.hopf_speed(r, 800.0, 900.0)
    return r, wh


@pytest.fixture(scope="module")
def supercritical():
    r = cc.supercritical_rotor()
    wh = cc.hopf_speed(r, 700.0, 900.0)
    return r, wh


def test_subcritical_whirl_shows_hysteresis(subcritical):
    r, wh = subcritical
    assert wh == pytest.approx(857.91375, abs=1e-4)
    # fixed-speed shooting: small unstable cycles below the threshold, a ~ sqrt(1 - w / w_H),
    # none just above (the kick along the mode returns to the equilibrium, radius 0)
    a = [_cycle(r, wh * (1 - d)) for d in (1e-5, 1e-4)]
    assert all(x is not None and not x[1] for x in a), a
    assert a[1][0] / a[0][0] == pytest.approx(np.sqrt(10), rel=0.02)
    assert _cycle(r, wh * (1 + 1e-5)) is None
    # run down from the whirl above the threshold: the whirl survives 2 % below it; from the
    # equilibrium kicked by 1 % of the clearance the same speed is quiet
    down = cc.run_down(r, 1.03 * wh, [0.99 * wh, 0.98 * wh], revolutions=1500)
    assert all(a > 0.5 for _, a in down), down
    quiet, _ = cc.settle(r, 0.98 * wh, ("kick", 0.01), 1500)
    assert quiet < 1e-6
    # the fold of the cycles lies below, just above where a run-down falls to the equilibrium
    assert 0.95 * wh < cc.SUBCRITICAL_CYCLE_FOLD < 0.96 * wh


@pytest.mark.parametrize("span", [0.5, 0.2, 0.1])
def test_subcritical_whirl_is_labelled_subcritical(subcritical, span):
    r, wh = subcritical
    res, h = _whirl_onset(r, wh, wh * (1 - span), wh * (1 + span), "subcritical")
    assert h.child is not None
    lc = res.branches[h.child]
    # the cycles are born below the threshold (unstable, around the stable equilibrium)
    first = lc.parameter.values[: max(3, lc.sizes["point"] // 10)]
    assert np.all(first < wh)
    assert not lc.stable.values[: len(first)].any()
    # one fold of cycles, refined, where fixed-speed shooting of the cycles ends (the reference
    # to 1e-8, the fold refined to 1e-10 on cycles converged to 1e-9: 1e-7)
    folds = _points(res, branch=h.child)
    assert [s.kind for s in folds] == ["fold"], res
    assert folds[0].refined
    assert folds[0].parameter == pytest.approx(cc.SUBCRITICAL_CYCLE_FOLD, rel=1e-7)


def test_near_degenerate_whirl_is_supercritical_with_hysteresis():
    # near a Bautin point: a 4.6e-6 bubble of stable cycles above w_H, then the cycles turn
    # back, unstable, to the fold of the large ones 3.2 % below w_H
    r = cc.near_degenerate_rotor()
    wh = cc.hopf_speed(r, 800.0, 900.0)
    res, h = _whirl_onset(r, wh, 0.8 * wh, 1.2 * wh, "supercritical")
    folds = sorted(_points(res, branch=h.child), key=lambda s: -s.parameter)
    assert [s.kind for s in folds] == ["fold", "fold"], res
    bubble, large = cc.NEAR_DEGENERATE_CYCLE_FOLDS
    assert folds[0].parameter == pytest.approx(bubble, rel=1e-8)
    assert folds[1].parameter == pytest.approx(large, rel=1e-7)
    assert all(s.refined for s in folds)


def test_supercritical_whirl_grows_as_a_square_root(supercritical):
    r, wh = supercritical
    assert wh == pytest.approx(785.56739, abs=1e-4)
    # fixed-speed shooting: small STABLE cycles above the threshold, a ~ sqrt(w / w_H - 1)
    # (1e-5 -> 1e-4: sqrt(10), 2 % for the next term of the normal form), none below
    a = [_cycle(r, wh * (1 + d)) for d in (1e-5, 1e-4)]
    assert all(x is not None and x[1] for x in a), a
    assert a[1][0] / a[0][0] == pytest.approx(np.sqrt(10), rel=0.02)
    assert _cycle(r, wh * (1 - 1e-5)) is None
    # transients: the stable whirl just above the threshold grows as the square root too
    # (1.0025 -> 1.01 a factor 2; 2.15 with the next term: 10 % allowed)
    a1, _ = cc.settle(r, 1.0025 * wh, ("kick", 0.01), 3000)
    a2, _ = cc.settle(r, 1.01 * wh, ("kick", 0.01), 3000)
    assert 0.05 < a1 < 0.15
    assert a2 / a1 == pytest.approx(2.0, rel=0.1)
    # no hysteresis: the run-down from the whirl falls to the equilibrium below the threshold
    down = cc.run_down(r, 1.03 * wh, [0.995 * wh], revolutions=2000)
    assert down[-1][1] < 1e-3, down


@pytest.mark.parametrize("span", [0.5, 0.2, 0.1])
def test_supercritical_whirl_is_labelled_supercritical(supercritical, span):
    r, wh = supercritical
    res, h = _whirl_onset(r, wh, wh * (1 - span), wh * (1 + span), "supercritical")
    lc = res.branches[h.child]
    p = lc.parameter.values
    # cycles above the threshold only, stable near it, no fold below it
    assert np.all(p >= wh * (1 - 1e-9))
    near = p < 1.02 * wh
    assert near.any() and lc.stable.values[near].all()
    assert not [s for s in _points(res, branch=h.child) if s.parameter < wh]
    # the cycle's radius at a branch point 0.3-5 % above w_H against a transient's there (over
    # the clearance): the orbit sampled every step of 256 per period, the transient every
    # second of 128 per revolution (~250 per whirl period): 0.2 % apart, 1 % allowed
    i = int(np.argmin(np.abs(p - 1.015 * wh)))
    assert 1.003 * wh < p[i] < 1.05 * wh, lc
    a_tr, _ = cc.settle(r, float(p[i]), ("kick", 0.01), 2000)
    assert float(lc.amplitude.isel(node=0)[i]) / 1e-4 == pytest.approx(a_tr, rel=0.01)
