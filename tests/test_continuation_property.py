"""The contract of ``mr.continuation`` on random small rotors, with its defaults.

For every branch, at speeds sampled along it (its own points), the stability that continuation
reports equals the fixed-speed reference's there; every change of the reference's stability
between two samples is a reported, refined special point between them; and every reported
point lies where the reference's stability changes. The reference (tests/continuation_cases.py)
is fixed-speed shooting, ``mr.periodic_orbit``, started from the branch's state: the forced
orbit; for an unforced rotor its equilibrium as the fixed point of the one-revolution map, whose
multipliers are the Cayley transforms of the equilibrium's eigenvalues (|mu| = 1 exactly where
Re lambda = 0), computed from the integrator's tangent (on the stiff shafts below, the
eigenvalues of the first-order matrix near the axis are only good to ~1 1/s); for a whirl
cycle, the autonomous orbit. Multipliers of modes the time step does not resolve (|lambda| dt >
1 by their eigenvector) are left out of the verdict: under the trapezoidal rule they sit on or
near the unit circle and carry no physics.

The random rotors (bounds chosen to cover what users build, not what passes):

* one shaft of 2-4 Timoshenko elements, each 0.05-0.25 m, outer diameter 0.03-0.06 m; Young's
  modulus 1e11-1e15 Pa and density 1-8000 kg/m^3 (log-uniform: steel to near-rigid, heavy to
  near-massless); with probability 1/2 light journals: the two end elements' density divided by
  10-1e4;
* one disk at an interior node, 2-60 kg, polar inertia 0-0.05 kg m^2 (diametral half of it);
* short bearings at the two end nodes: radius 0.015-0.03 m, L/D 0.25-0.5, clearance 2e-3 to
  5e-3 of the radius, viscosity 0.005-0.05 Pa s (log-uniform);
* stiffness-proportional damping 1e-6 to 1e-4 s (log-uniform), gravity 9.81 m/s^2;
* unforced, or an unbalance giving a mass eccentricity of 1e-7 to 2e-6 m (log-uniform);
* the speed range [a, b] w_H around the unforced rotor's whirl threshold w_H (a coarse root of
  linear_stability), a in [0.5, 0.95], b in [1.05, 1.5]; [100, 1000] rad/s when there is no
  threshold in 50-5000 rad/s.

Each example is one continuation (0.1-1 s) and a few dozen shootings of a 12-20 DOF rotor; the
shrink phase is off (a failing example prints its rotor in full; shrinking it would take
minutes). The test suite draws the same 30 rotors every run (``derandomize``: a failure is a
change of the code, not of the draw); ``HYPOTHESIS_PROFILE=long`` draws 200 fresh ones.
"""

import os
import warnings

import continuation_cases as cc
import numpy as np
import pytest
import scipy.optimize
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import mrrotor as mr

REL = 1e-7
"""relative distance from a reported point within which a sample's verdict is not compared
(the points are refined to 1e-10; 1e-7 allows for the reference's own location)"""
SIDE = 1e-6
"""relative offset of the fixed-speed checks on both sides of a reported point"""
MAX_SAMPLES = 16
"""samples per branch (its points, evenly spread, and those next to its special points)"""


def _log(draw, lo, hi):
    return float(10 ** draw(st.floats(np.log10(lo), np.log10(hi))))


@st.composite
def rotors(draw):
    n = draw(st.integers(2, 4))
    lengths = [draw(st.floats(0.05, 0.25)) for _ in range(n)]
    d = draw(st.floats(0.03, 0.06))
    e = _log(draw, 1e11, 1e15)
    rho = _log(draw, 1.0, 8000.0)
    light = draw(st.booleans())
    rho_j = rho / _log(draw, 10.0, 1e4) if light else rho
    mass = draw(st.floats(2.0, 60.0))
    ip = draw(st.floats(0.0, 0.05))
    node = draw(st.integers(1, n - 1))
    radius = draw(st.floats(0.015, 0.03))
    ld = draw(st.floats(0.25, 0.5))
    clearance = radius * draw(st.floats(2e-3, 5e-3))
    mu = _log(draw, 0.005, 0.05)
    beta = _log(draw, 1e-6, 1e-4)
    forced = draw(st.booleans())
    unbalance = mass * _log(draw, 1e-7, 2e-6) if forced else 0.0
    a = draw(st.floats(0.5, 0.95))
    b = draw(st.floats(1.05, 1.5))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mr.ModelWarning)
        mat = mr.Material(density=rho, youngs_modulus=e, poisson_ratio=0.3)
        mat_j = mr.Material(density=rho_j, youngs_modulus=e, poisson_ratio=0.3)
        shaft = mr.Shaft(
            element_lengths=lengths,
            outer_diameters=d,
            material=[mat_j] + [mat] * (n - 2) + [mat_j],
        )
        brg = dict(radius=radius, length=2 * radius * ld, clearance=clearance, viscosity=mu)
        rotor = mr.Rotor(
            shafts=[shaft],
            disks=[
                mr.Disk(
                    node=node,
                    mass=mass,
                    polar_inertia=ip,
                    diametral_inertia=ip / 2,
                    unbalance=unbalance,
                )
            ],
            bearings=[mr.ShortBearing(node=0, **brg), mr.ShortBearing(node=n, **brg)],
            gravity=9.81,
            damping_beta=beta,
        )
    return rotor, forced, a, b


def threshold(rotor) -> float | None:
    """A coarse whirl threshold of the unforced rotor: the first sign change of
    linear_stability's critical real part over 50-5000 rad/s, refined to 1e-4 relative (only
    the range's centre depends on it)."""
    free = rotor.model_copy(deep=True)
    free.disks[0].unbalance = 0.0
    speeds = np.geomspace(50.0, 5000.0, 25)

    def f(w):
        return free.linear_stability(w).critical.real

    vals = [f(w) for w in speeds]
    for i in range(len(speeds) - 1):
        if vals[i] < 0 <= vals[i + 1]:
            return scipy.optimize.brentq(f, speeds[i], speeds[i + 1], rtol=1e-4)
    return None


def _verdict(rotor, kind: str, w: float, state, period=None, multiple=1, rho_inf=1.0):
    """The fixed-speed reference at w started from a branch state: (unstable count of the
    resolved spectrum, its smallest margin; 0 where the verdict is ambiguous) or None if
    shooting fails. The shooting tolerance is loosened where the integrator cannot reach the
    default (its residual stagnates: stiff shafts). ``rho_inf``: the map the branch is of."""
    state = np.asarray(state, float)
    if state.size == rotor.n_dof:  # an equilibrium: (q, 0)
        state = np.concatenate([state, np.zeros(rotor.n_dof)])
    o = None
    for tol in (1e-9, 1e-7):
        try:
            if kind == "limit_cycle":
                init = (state, period)
                o = mr.periodic_orbit(
                    rotor, w, period="auto", initial=init, node=[0], tol=tol, rho_inf=rho_inf
                )
            else:
                o = mr.periodic_orbit(
                    rotor, w, period=multiple, initial=state, node=[0], tol=tol, rho_inf=rho_inf
                )
            break
        except mr.ConvergenceError:
            continue
    if o is None:
        return None
    values, _ = cc.split_stiff(rotor, o)
    m = cc.margins(values, True)
    margin = float(np.min(np.abs(m))) if m.size else np.inf
    if kind == "limit_cycle" and np.any(np.abs(values - 1) < 1e-2):
        # another multiplier near +1 besides the trivial one (a fold or branch point of cycles
        # nearby): which of the two is trivial is ambiguous, and so is the verdict
        margin = 0.0
    return int(np.sum(m > 0)), margin


def _samples(n: int, special: list[int]) -> list[int]:
    idx = set(np.linspace(0, n - 1, min(n, MAX_SAMPLES)).round().astype(int).tolist())
    for k in special:
        idx.update(j for j in (k - 1, k, k + 1, k + 2) if 0 <= j < n)
    return sorted(idx)


def check_branch(rotor, res, bi: int, problems: list[str]):
    b = res.branches[bi]
    kind, multiple = b.attrs["kind"], max(int(b.attrs["multiple"]), 1)
    rho = float(res.attrs.get("rho_inf", 1.0))
    p = b.parameter.values
    if p.size == 0:  # a branch that could not start says why (attrs["end"]): nothing to sample
        return
    state, period = b.state.values, b.period.values
    stable = b.stable.values
    sps = [s for s in res.special_points if s.branch == bi]
    idx = _samples(p.size, [s.point for s in sps])
    ref = {}
    for i in idx:
        ref[i] = _verdict(rotor, kind, float(p[i]), state[i], period[i], multiple, rho)
    near_sp = [s.parameter for s in sps]
    # 1. the stability at the samples
    for i in idx:
        v = ref[i]
        if v is None or v[1] < 1e-9:  # no reference, or the sample sits on the boundary
            continue
        if any(abs(p[i] - q) <= REL * abs(q) for q in near_sp):
            continue
        if bool(stable[i]) != (v[0] == 0):
            problems.append(
                f"branch {bi} ({kind}) at {p[i]:.10g}: stable {bool(stable[i])}, the "
                f"fixed-speed reference has {v[0]} unstable"
            )
    # 2. every change between consecutive samples is a reported, refined point between them
    for i, j in zip(idx[:-1], idx[1:], strict=True):
        if ref[i] is None or ref[j] is None or ref[i][0] == ref[j][0]:
            continue
        if min(ref[i][1], ref[j][1]) < 1e-9:  # a sample on the boundary or ambiguous
            continue
        lo, hi = sorted((p[i], p[j]))
        inside = [s for s in sps if i <= s.point < j or lo - 1e-9 * hi <= s.parameter <= hi]
        if not inside:
            problems.append(
                f"branch {bi} ({kind}): the reference's unstable count goes {ref[i][0]} -> "
                f"{ref[j][0]} between {p[i]:.10g} and {p[j]:.10g}, no special point there"
            )
        elif not all(s.refined for s in inside):
            problems.append(
                f"branch {bi} ({kind}): between {p[i]:.10g} and {p[j]:.10g} a point is not "
                f"refined: " + ", ".join(f"{s.kind} {s.parameter:.10g}" for s in inside)
            )
    # 3. every reported point lies where the reference's stability changes
    for s in sps:
        k = s.point
        if k + 1 >= p.size:
            problems.append(f"branch {bi}: {s.kind} at {s.parameter:.10g} after the last point")
            continue
        turn = (p[k] - s.parameter) * (p[k + 1] - s.parameter) > 0
        if s.kind == "fold" and turn:
            # the branch turns: its two neighbours are on one side, at different stability
            va, vb = ref.get(k), ref.get(k + 1)
        else:
            # shot from the special point's own state (a start only: the reference converges
            # its own orbit), else from the branch's neighbours
            below, above = s.parameter * (1 - SIDE), s.parameter * (1 + SIDE)
            first, second = (k, k + 1) if p[k] <= p[k + 1] else (k + 1, k)
            va = vb = None
            if np.size(s.state) == state.shape[1]:
                va = _verdict(rotor, kind, below, s.state, s.period, multiple, rho)
                vb = _verdict(rotor, kind, above, s.state, s.period, multiple, rho)
            if va is None:
                va = _verdict(rotor, kind, below, state[first], period[first], multiple, rho)
            if vb is None:
                vb = _verdict(rotor, kind, above, state[second], period[second], multiple, rho)
        if va is None or vb is None:
            problems.append(
                f"branch {bi}: {s.kind} at {s.parameter:.10g}: no fixed-speed reference beside it"
            )
        elif min(va[1], vb[1]) < 1e-9:  # ambiguous (a second multiplier near +1 on a cycle)
            continue
        elif va[0] == vb[0]:
            problems.append(
                f"branch {bi}: {s.kind} at {s.parameter:.10g} (refined {s.refined}, critical "
                f"{s.critical:.5f}): the reference has {va[0]} unstable on both sides"
            )


def check(rotor, lo: float, hi: float) -> list[str]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mr.ModelWarning)
        res = mr.continuation(rotor, "speed", lo, hi, progress=False)
    problems: list[str] = []
    b0 = res.branches[0]
    p0 = b0.parameter.values
    if p0.size == 0 or abs(p0.max() - hi) > 1e-9 * hi or abs(p0.min() - lo) > 1e-9 * hi:
        # the first branch is a family of fixed-speed solutions over the whole range (the
        # equilibria; the forced orbits of these small unbalances): it must reach both ends
        problems.append(
            f"branch 0 covers {p0.min() if p0.size else np.nan:.6g}..."
            f"{p0.max() if p0.size else np.nan:.6g} of {lo:.6g}...{hi:.6g}: {b0.attrs['end']}"
        )
    for bi in range(len(res.branches)):
        check_branch(rotor, res, bi, problems)
    return problems


LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"


@settings(
    max_examples=200 if LONG else 30,
    derandomize=not LONG,
    database=None if not LONG else settings.default.database,
    deadline=None,
    phases=[Phase.explicit, Phase.reuse, Phase.generate],
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    print_blob=True,
)
@given(rotors())
def test_continuation_agrees_with_fixed_speed_references(example):
    rotor, forced, a, b = example
    wh = threshold(rotor)
    lo, hi = (a * wh, b * wh) if wh is not None else (100.0, 1000.0)
    problems = check(rotor, lo, hi)
    assert not problems, (
        f"range {lo:.6g}-{hi:.6g} rad/s (threshold {wh}), forced {forced}:\n  "
        + "\n  ".join(problems)
        + f"\nrotor: {rotor.model_dump_json()}"
    )


@pytest.mark.parametrize("name", ["flagship", "light_journals"])
def test_the_contract_on_the_issue_rotors(name):
    # the same checks on two of the issue's rotors, deterministic
    if name == "flagship":
        rotor, lo, hi = cc.flagship(), 100.0, 1000.0
    else:
        rotor, lo, hi = cc.light_journal_rotor(), 351.345, 1054.035
    problems = check(rotor, lo, hi)
    assert not problems, "\n  ".join(problems)
