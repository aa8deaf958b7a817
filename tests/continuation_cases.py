"""Reference rotors for the checks of ``mr.continuation``, and their reference values computed
without it.

Every builder returns a fresh :class:`mrrotor.Rotor` and states in its docstring the physics and
the reference values with the method that gave them. The reference methods are independent of
``mr.continuation``:

* equilibria: the eigenvalues of ``rotor.linear_stability(w)`` at fixed speeds; a stability
  change is the root (``scipy.optimize.brentq``, xtol 1e-12 relative) of the k-th largest real
  part, k the number of unstable eigenvalues on the stable side (an order statistic of
  continuous functions is continuous, so the root is that of the eigenvalue that crosses, not of
  whichever is largest);
* forced orbits: fixed-speed shooting, ``mr.periodic_orbit(rotor, w)``, and the root of the k-th
  largest multiplier modulus minus 1, the same way; the kind of a change is read from the
  crossing value (angle 0: fold or branch point, pi: period doubling, else Neimark-Sacker);
* the rigid rotor of case 2: a linearization derived here from the short-bearing (Ocvirk,
  pi-film) law of docs/physics.md, integrated with ``scipy.integrate.quad`` (not the core's
  closed form), the journals massless, the disk a rigid body on two bearings;
* criticality: transients (``rotor.simulate``) started from a large whirl and from the
  equilibrium, run down in speed.

Numerically stiff multipliers (modes that 256 steps per revolution do not resolve, which the
trapezoidal rule maps onto or near the unit circle) are identified by the frequency estimate of
their eigenvector, ``||v|| / ||q||`` in length-scaled coordinates (rotations times the rotor's
length): for the trapezoidal rule the eigenvectors of the map are those of the continuous modes,
so this is ``|lambda|`` of the continuous mode; ``|lambda| dt > 1`` marks it as unresolved.
"""

from __future__ import annotations

import warnings
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
import scipy.integrate
import scipy.optimize

import mrrotor as mr
from mrrotor.analysis.continuation import PeriodicOrbit

GRAVITY = 9.81
XTOL = 1e-12
"""relative xtol of every reference root (brentq)"""
STIFF = 1.0
"""|lambda| dt above which a mode is not resolved by the time step"""


@contextmanager
def _quiet():
    """The builders' models are plausible on purpose (L/D > 0.5 of the paper's bearings,
    extreme moduli): their ModelWarnings are not news."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mr.ModelWarning)
        yield


# -- reference rotors --------------------------------------------------------------------------


def flagship(offset: float = 2e-6) -> mr.Rotor:
    """The paper's Table 1 rotor (``mr.examples.misaligned_rotor()``, 28 DOF, four short
    bearings, gravity) with ``couplings[0].radial_offset = offset`` (m).

    Unforced (offset 0): Hopf points at 382.429450464 rad/s (cylindrical whirl, Im lambda
    199.762 rad/s) and 449.027683609 rad/s (conical whirl, 234.314 rad/s), the roots of the
    ordered real parts of ``linear_stability`` (brentq, xtol 1e-12 relative); ``rotor.modal``
    and the equilibrium's one-revolution map (:class:`Reference`) give the same to 1e-12.
    Forced (offset 2e-6 m), fixed-speed shooting (256 steps per revolution, the roots of the
    ordered multiplier moduli): the 1T orbit loses stability at a Neimark-Sacker point at
    382.436133249 rad/s (the cylindrical whirl pair through -0.99017 +- 0.13990j) and a second
    pair leaves at 449.031404368 rad/s (-0.99062 +- 0.13662j); shooting tolerances 1e-9 and 1e-11
    give the same to 1e-11 relative. No multiplier is numerically stiff. The issue's
    "Neimark-Sacker point" at 430.66 rad/s is no stability change: two pairs are already
    outside there, the crossed one at |mu| 1.125, and a stable one at 0.947 is nearer the circle.
    """
    with _quiet():
        r = mr.examples.misaligned_rotor()
    r.couplings[0].radial_offset = offset
    return r


STIFF_SHAFT_STEPS = (
    (2e11, 7800.0),
    (2e12, 0.25),
    (2e13, 0.25),
    (2e14, 0.25),
    (2e15, 0.01),
    (2e16, 1e-3),
)
"""(Young's modulus Pa, density kg/m^3) from a steel shaft to the issue's near-rigid one"""


def stiff_shaft_rotor(
    youngs_modulus: float = 2e16,
    density: float = 1e-3,
    *,
    disk_mass: float = 20.0,
    unbalance: float = 0.0,
    viscosity: float = 0.02,
    gravity: float = GRAVITY,
) -> mr.Rotor:
    """Issue 21 case 2: a rigid rotor modelled as users do, with a very stiff, nearly massless
    shaft: two 0.1 m elements of 0.05 m diameter (E, density as given; the issue's 2e16 Pa and
    1e-3 kg/m^3, and 2e14 / 0.25), a 20 kg disk (no inertia) at node 1, short bearings R 0.025,
    L 0.020, c 1e-4, mu 0.02 Pa s at nodes 0 and 2, gravity.

    Physics: the journals carry a few 1e-7 kg on films of ~1e4 N s/m: local modes of
    |lambda| ~ 1e10-1e11 1/s, eight orders above the whirl (423 rad/s); the first-order matrix
    is ill-conditioned and its eigenvalues near the axis carry an absolute error of ~1 1/s.

    Reference (derived: :func:`rigid_rotor_hopf`, the disk a rigid body on the two films, each
    carrying half the weight, the 8 coefficients from the Ocvirk film by quadrature): Hopf at
    814.760319388 rad/s, Im lambda 423.577 rad/s, eccentricity 0.306, for the rigid shaft. With
    the shaft's flexibility and mass (:func:`case2_hopf`: the shaft a massless Timoshenko beam in
    series with the films, its mass on the disk) the Hopf point is 814.76032 (1 - 1.177e9 / E)
    (1 - 1.24e-6 density) rad/s: 814.760270408 at E 2e16 / 1e-3 (6.0e-8 below the rigid rotor),
    814.759829589 at 2e15 / 0.01, 814.755271808 at 2e14 / 0.25, 814.712091621 at 2e13 / 0.25,
    814.280667947 at 2e12 / 0.25. The FE model agrees where it is well conditioned: at 2e12 the
    linear_stability root is 2.3e-9 off, modal's 1.0e-8, the one-revolution map's 2.3e-9; at
    2e13 and 2e14 the map is 2e-10 off while the linear_stability roots move with the bracket
    (-2e-7..+6e-7 at 2e14) and modal's are 2e-8..6e-8 off; at 2e15 linear_stability is 2.3e-5
    off, modal 2.9e-6, the map 1.1e-8 (shooting converges to 1e-9 only); at 2e16 the real parts
    of linear_stability and modal scatter by +-1 1/s from speed to speed (slope 0.22 1/s per
    rad/s), their roots lie anywhere in 802-819 rad/s depending on the bracket (815.81 and
    814.38 from 790-840), and the map is within 1e-7 (shooting converges to 1e-7 only).
    """
    with _quiet():
        mat = mr.Material(density=density, youngs_modulus=youngs_modulus, poisson_ratio=0.3)
        shaft = mr.Shaft(element_lengths=[0.1, 0.1], outer_diameters=0.05, material=mat)
        brg = dict(radius=0.025, length=0.020, clearance=1e-4, viscosity=viscosity)
        return mr.Rotor(
            shafts=[shaft],
            disks=[mr.Disk(node=1, mass=disk_mass, unbalance=unbalance)],
            bearings=[mr.ShortBearing(node=0, **brg), mr.ShortBearing(node=2, **brg)],
            gravity=gravity,
        )


def light_journal_rotor(unbalance: float = 2e-5, journal_density: float = 1.0) -> mr.Rotor:
    """Issue 21 case 3: a flexible steel rotor whose bearing nodes are light.

    A 0.56 m shaft of 40 mm diameter in four elements [0.03, 0.25, 0.25, 0.03] m; the two
    0.03 m end elements (the journals) of density ``journal_density`` (1 kg/m^3: 2e-5 kg per
    journal node), the middle ones steel; a 10 kg disk (Ip 0.05, Id 0.025 kg m^2) with
    ``unbalance`` (kg m) at node 2; short bearings R 0.02, L 0.015, c 1e-4, mu 0.02 at nodes 0
    and 4; damping_beta 1e-5 s; gravity.

    Physics: the light journals on their films (and the short stiff journal elements) give
    local modes with |lambda| dt of 5e3-3e5 at 256 steps per revolution: under the trapezoidal
    rule their multipliers sit at 0.979-0.9975, inside but near the unit circle, in degenerate
    pairs; they carry no physics. The whirl pair (|lambda| dt 0.013) crosses the circle near
    -0.997 + 0.082j.

    Reference: unforced, Hopf at 702.84482 rad/s (linear_stability root; modal 702.84478, the
    one-revolution map 702.84476: the light journals cost these 5e-8); forced (unbalance
    2e-5 kg m), fixed-speed shooting: Neimark-Sacker at 701.989231812 rad/s, the whirl pair
    through -0.99663 +- 0.08203j, with six stiff multipliers at 0.9848-0.9975 (|lambda| dt
    5e3-3e5) nearer the circle than the whirl pair a few percent away from the point.
    """
    with _quiet():
        steel = mr.Material(density=7800.0, youngs_modulus=2.07e11, poisson_ratio=0.3)
        light = mr.Material(density=journal_density, youngs_modulus=2.07e11, poisson_ratio=0.3)
        shaft = mr.Shaft(
            element_lengths=[0.03, 0.25, 0.25, 0.03],
            outer_diameters=0.04,
            material=[light, steel, steel, light],
        )
        disk = mr.Disk(
            node=2, mass=10.0, polar_inertia=0.05, diametral_inertia=0.025, unbalance=unbalance
        )
        brg = dict(radius=0.02, length=0.015, clearance=1e-4, viscosity=0.02)
        return mr.Rotor(
            shafts=[shaft],
            disks=[disk],
            bearings=[mr.ShortBearing(node=0, **brg), mr.ShortBearing(node=4, **brg)],
            gravity=GRAVITY,
            damping_beta=1e-5,
        )


def _jeffcott_steel(disk_mass: float) -> mr.Rotor:
    return stiff_shaft_rotor(2.07e11, 7800.0, disk_mass=disk_mass)


def subcritical_rotor() -> mr.Rotor:
    """A whirl that is SUBCRITICAL (issue 21 case 4). The case-2 geometry with a real steel
    shaft (E 2.07e11, 7800 kg/m^3: 3.06 kg of shaft, journals of 0.77 kg, no stiff modes) and a
    light disk of 2.5 kg: the static eccentricity at the threshold is 0.099 (a lightly loaded
    short bearing, where Myers 1984 and Deepak & Noah 1998 report subcritical whirl).

    Reference values: Hopf at 857.913752239 rad/s (the root of linear_stability's critical real
    part; modal agrees to 1e-12), Im lambda 431.428 rad/s. Fixed-speed shooting
    (:func:`small_cycle`) finds small UNSTABLE cycles below the threshold, radius 0.0102,
    0.0324, 0.102 of the clearance at 1 - 1e-5, 1e-4, 1e-3 of w_H (a = 3.2 sqrt(1 - w / w_H)),
    and none above: the first Lyapunov coefficient is positive, the Hopf point subcritical.
    Their branch turns at a fold of cycles at 815.15917 rad/s (:data:`SUBCRITICAL_CYCLE_FOLD`).
    Transients (:func:`run_down`, 2000 revolutions a speed): from the whirl at 1.03 w_H (radius
    0.844 c) the whirl holds at 0.815 c at w_H, 0.786 at 0.98 w_H, 0.741 at 0.96 w_H (823.60
    rad/s) and falls to the equilibrium at 0.95 w_H (815.02, just below the fold); from the
    equilibrium kicked by 0.01 c every speed below w_H decays (to 1e-11 c), and just above it
    jumps to the large whirl (0.817 c at 1.0025 w_H): hysteresis.
    """
    return _jeffcott_steel(2.5)


SUBCRITICAL_CYCLE_FOLD = 815.15917
"""rad/s, the fold of the whirl cycles of :func:`subcritical_rotor`, +-1.5e-5: fixed-speed
shooting of the cycle (converged on Newton's step, 1e-10 of the clearance) converges at
815.15918 rad/s from three guesses near the fold (residual 3e-13 after 8-13 updates, the
critical multiplier 0.99987) and at no speed from 815.15915 down. Stepping shooting down with a
test on the residual alone (:func:`cycle_fold_speed`) reports cycles to 815.159017: beside a
fold the shooting Jacobian is nearly singular, so a small residual there is no solution."""


def near_degenerate_rotor() -> mr.Rotor:
    """A whirl near a generalized Hopf (Bautin) point, where the first Lyapunov coefficient
    changes sign: the steel rotor of :func:`subcritical_rotor` with a 5 kg disk (eccentricity
    0.141 at the threshold; between 4.5 kg, still subcritical, and 5 kg the coefficient
    crosses zero).

    Reference values: Hopf at 850.576519156 rad/s (linear_stability root, modal to 1e-12).
    Fixed-speed shooting: no small cycles below w_H (at 1 - 1e-5 only the unstable 0.105 c one);
    at 1 + 1e-6 a small STABLE cycle of 0.021 c beside an unstable 0.086 c one, none at
    1 + 1e-5: the Hopf point is (weakly) SUPERCRITICAL, its cycles fold back at 850.5804272 rad/s
    (4.6e-6 above w_H, radius ~0.06 c) and run down, unstable, to a fold of large cycles at
    823.18955 rad/s (:data:`NEAR_DEGENERATE_CYCLE_FOLDS`). Transients: a run-down from the
    whirl at 1.03 w_H keeps a whirl of 0.80 c at w_H and 0.73 c at 0.97 w_H (825.06 rad/s)
    and falls to the equilibrium at 0.96 w_H (816.55); from the equilibrium kicked by 0.01 c
    every speed below w_H decays, and 0.25 % above it the whirl jumps to 0.81 c. So there is
    hysteresis over 3 % of the speed although the label is "supercritical": what a transient
    shows is the large fold, not the sign of the coefficient.
    """
    return _jeffcott_steel(5.0)


NEAR_DEGENERATE_CYCLE_FOLDS = (850.5804272, 823.18930)
"""rad/s, the folds of the whirl cycles of :func:`near_degenerate_rotor`: the bubble's by
:func:`cycle_fold_speed`, up from the small stable cycle at 1 + 1e-6 of w_H (steps halved to
1e-5, 1e-6, 1e-7 rad/s: 850.58042709, 850.58042718, 850.58042719; +-1e-7); the large cycles' is
below 823.1893004 rad/s, where fixed-speed shooting confirms a cycle (residual 7e-13 from a
guess 3e-7 c away, 1 Newton update), and above 823.1892 (+-1e-4). Stepping shooting down from the
transient at 1.03 w_H (:func:`cycle_fold_speed`) loses the branch at 823.18955, 2.5e-4 rad/s
early: Newton's basin shrinks as sqrt(w - w_fold) at a fold, so that stepping stops short."""


def supercritical_rotor() -> mr.Rotor:
    """A whirl that is SUPERCRITICAL: the same steel rotor with a 40 kg disk (eccentricity 0.477
    at the threshold).

    Reference values: Hopf at 785.567393366 rad/s (linear_stability root; modal to 1e-12), Im
    lambda 407.377 rad/s. Fixed-speed shooting (:func:`small_cycle`): small STABLE cycles above
    the threshold, radius 0.0019, 0.0061, 0.0194 c at 1 + 1e-6, 1e-5, 1e-4 of w_H (a = 1.94
    sqrt(w / w_H - 1)), none below. Transients from the equilibrium kicked by 0.01 c (3000
    revolutions): radius 0.0995, 0.1443, 0.2142, 0.3322 c at 1.0025, 1.005, 1.01, 1.02 w_H
    (a / sqrt(w / w_H - 1) = 1.99, 2.04, 2.14, 2.35: the square root, with the next term of the
    normal form); a run-down from the whirl at 1.03 w_H (0.430 c) is at 0.031 c after 2000
    revolutions at w_H and at the equilibrium at 0.99 w_H: no hysteresis.
    """
    return _jeffcott_steel(40.0)


FORCING = {
    "misaligned_rotor": ("couplings[0].radial_offset", 2e-6),
    "mr_rotor": ("disks[0].unbalance", 0.005),
    "overhung_rotor": ("disks[0].unbalance", 1e-4),
    "mr_damper_rotor": ("disks[0].unbalance", 2e-4),
}
"""the forcing of each built-in in its forced variant (the issue's survey)"""


def builtin(name: str, forced: bool) -> mr.Rotor:
    """A built-in rotor (``mr.examples.load(name)``) with the forcing of :data:`FORCING` (forced)
    or without any unbalance and misalignment (unforced)."""
    with _quiet():
        r = mr.examples.load(name)
    for d in r.disks:
        d.unbalance = 0.0
    for c in r.couplings:
        c.radial_offset = 0.0
        c.angular_offset = 0.0
    if forced:
        path, value = FORCING[name]
        with _quiet():
            r = mr.analysis.params.with_parameter(r, path, value)
    return r


@dataclass
class Case:
    """A survey case: a rotor, whether its steady motions are forced orbits, and the speed
    ranges (rad/s) to continue over."""

    name: str
    build: object
    forced: bool
    ranges: list[tuple[float, float]]
    exact: object = None
    """a function returning the derived stability changes [(kind, speed)] where the fixed-speed
    eigenvalues are not accurate enough to be the reference (the stiff shafts of case 2)"""
    criticality: str | None = None
    """of the first Hopf point, as the transients show it"""
    cycle_folds: tuple = ()
    """the folds of the whirl cycles born at the first Hopf point (:func:`cycle_fold_speed`),
    rad/s"""


def _around(w: float, spans=(0.5, 0.2, 0.1)) -> list[tuple[float, float]]:
    return [(w * (1 - s), w * (1 + s)) for s in spans]


def survey_cases(quick: bool = False) -> list[Case]:
    """The survey's cases: the issue's four cases and variants of the built-ins and of the
    rigid-ish rotors, each over 0.5-1.5x, 0.8-1.2x and 0.9-1.1x of its whirl threshold and over a
    wide range. Thresholds from linear_stability at fixed speeds (see the builders)."""
    cases = [
        Case("flagship forced 2um", flagship, True, _around(382.43) + [(100, 1000), (90, 900)]),
        Case("flagship unforced", lambda: flagship(0.0), False, _around(382.43) + [(100, 900)]),
        Case(
            "stiff shaft E2e16 (case 2)",
            stiff_shaft_rotor,
            False,
            [(700, 900), (100, 1000)] + _around(814.76),
            exact=lambda: [("hopf", case2_hopf(2e16, 1e-3))],
        ),
        Case(
            "stiff shaft E2e14 rho0.25",
            lambda: stiff_shaft_rotor(2e14, 0.25),
            False,
            [(700, 900), (100, 1000)] + _around(814.76),
            exact=lambda: [("hopf", case2_hopf(2e14, 0.25))],
        ),
        Case(
            "light journals forced (case 3)",
            light_journal_rotor,
            True,
            _around(702.84) + [(100, 1000)],
        ),
        Case(
            "subcritical whirl (case 4)",
            subcritical_rotor,
            False,
            _around(857.91),
            criticality="subcritical",
            cycle_folds=(SUBCRITICAL_CYCLE_FOLD,),
        ),
        Case(
            "near-degenerate whirl",
            near_degenerate_rotor,
            False,
            _around(850.58),
            criticality="supercritical",
            cycle_folds=NEAR_DEGENERATE_CYCLE_FOLDS,
        ),
        Case(
            "supercritical whirl",
            supercritical_rotor,
            False,
            _around(785.57),
            criticality="supercritical",
        ),
    ]
    if quick:
        return [cases[0], cases[2], cases[4], cases[5], cases[6]]
    for e, rho in STIFF_SHAFT_STEPS:
        if (e, rho) in ((2e16, 1e-3), (2e14, 0.25)):
            continue
        cases.append(
            Case(
                f"stiff shaft E{e:.0e} rho{rho:g}",
                lambda e=e, rho=rho: stiff_shaft_rotor(e, rho),
                False,
                _around(814.0),
                # the Jeffcott model lumps the shaft's mass on the disk: not for the steel shaft
                exact=None if rho > 1 else (lambda e=e, rho=rho: [("hopf", case2_hopf(e, rho))]),
            )
        )
    cases += [
        Case(
            "stiff shaft E2e14 forced 1e-5",
            lambda: stiff_shaft_rotor(2e14, 0.25, unbalance=1e-5),
            True,
            _around(814.76),
        ),
        Case(
            "stiff shaft E2e13 no gravity",
            lambda: stiff_shaft_rotor(2e13, 0.25, unbalance=1e-5, gravity=0.0),
            True,
            [(100, 1000), (300, 900)],
        ),
        Case("mr_rotor forced", lambda: builtin("mr_rotor", True), True, _around(2930.0)),
        Case("mr_rotor unforced", lambda: builtin("mr_rotor", False), False, _around(2930.0)),
        Case(
            "overhung_rotor forced",
            lambda: builtin("overhung_rotor", True),
            True,
            [(10, 1000), (100, 1000)],
        ),
        Case(
            "mr_damper_rotor forced",
            lambda: builtin("mr_damper_rotor", True),
            True,
            [(50, 1000), (100, 600)],
        ),
        Case(
            "mr_damper_rotor unforced",
            lambda: builtin("mr_damper_rotor", False),
            False,
            [(50, 1000)],
        ),
    ]
    return cases


# -- spectra and their order statistics ----------------------------------------------------------


def margins(values, discrete: bool) -> np.ndarray:
    """Signed distances of every value to the stability boundary (|mu| - 1 or Re lambda), by
    decreasing value (both members of a conjugate pair: a pair that splits into two real values
    on the axis keeps its count)."""
    v = np.asarray(values, complex)
    m = np.abs(v) - 1.0 if discrete else v.real
    return np.sort(m)[::-1]


def unstable_count(values, discrete: bool) -> int:
    """Values outside the unit circle / in the right half-plane (a pair counts twice)."""
    return int(np.sum(margins(values, discrete) > 0))


def crossing_value(values, discrete: bool, k: int) -> complex:
    """The value of rank k (0-based) by decreasing margin (of a pair, the one with Im >= 0):
    the one that crosses where the k-th order statistic is zero."""
    v = np.asarray(values, complex)
    m = np.abs(v) - 1.0 if discrete else v.real
    z = complex(v[np.argsort(-m, kind="stable")[k]])
    return z.conjugate() if z.imag < 0 else z


def kind_of(value: complex, discrete: bool, tol: float = 1e-7, equilibrium: bool = False) -> str:
    """The bifurcation kind of a crossing value (``equilibrium``: a multiplier of the
    equilibrium's one-revolution map, where a pair is a Hopf point and +1 a fold; -1 is a pair
    whose frequency is an odd multiple of half the speed)."""
    if equilibrium and discrete:
        return "fold" if abs(np.angle(value)) < tol else "hopf"
    if not discrete:
        return "hopf" if abs(value.imag) > tol * max(abs(value), 1.0) else "fold"
    angle = abs(np.angle(value))
    if angle < tol:
        return "fold"
    if np.pi - angle < tol:
        return "period_doubling"
    return "neimark_sacker"


def is_pair(value: complex, tol: float = 1e-7) -> bool:
    return abs(value.imag) > tol * max(abs(value), 1.0)


COMPATIBLE = {
    "hopf": {"hopf"},
    "neimark_sacker": {"neimark_sacker"},
    "period_doubling": {"period_doubling"},
    "fold": {"fold", "branch_point"},
}
"""the special-point kinds that label a reference change of each kind correctly"""


# -- fixed-speed references -------------------------------------------------------------------


@dataclass
class Sample:
    """The fixed-speed reference at one speed: the spectrum that decides stability (eigenvalues,
    or the resolved nontrivial multipliers), its unstable count, the state (orbit start or
    equilibrium), the orbit, and the multipliers left out as numerically stiff."""

    speed: float
    values: np.ndarray
    discrete: bool
    state: np.ndarray
    orbit: object = None
    stiff: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))

    @property
    def unstable(self) -> int:
        return unstable_count(self.values, self.discrete)

    @property
    def stable(self) -> bool:
        return self.unstable == 0


class Reference:
    """Fixed-speed stability of a rotor's equilibria or forced 1T orbits.

    ``method="map"`` (always for a ``forced`` rotor): the 1T orbit by shooting,
    ``mr.periodic_orbit`` (``steps_per_rev`` steps, shooting tolerance ``tol``, loosened where
    the integrator cannot reach it), warm-started
    from the nearest speed already solved. On an unforced rotor this shoots the equilibrium as
    the fixed point of the one-revolution map: its multipliers are the Cayley transforms of the
    eigenvalues (|mu| = 1 exactly where Re lambda = 0), from the integrator's tangent rather
    than from an eigen-decomposition of the ill-conditioned first-order matrix. ``"eigen"``
    (the default for an unforced rotor): the eigenvalues of ``rotor.linear_stability(w)``.

    ``resolved``: multipliers whose eigenvector's frequency estimate times the step exceeds
    :data:`STIFF` (modes the step does not resolve, which the trapezoidal rule puts on or near
    the unit circle, at 1 +- 2e-4 on the E 2e16 shaft) are left out of the verdict and kept in
    ``Sample.stiff``.
    """

    def __init__(
        self,
        rotor,
        forced: bool,
        steps_per_rev: int = 256,
        tol: float = 1e-11,
        resolved: bool = True,
        method: str | None = None,
    ):
        self.rotor, self.forced = rotor, forced
        self.method = method or ("map" if forced else "eigen")
        if forced and self.method != "map":
            raise ValueError("a forced rotor's orbits need method='map'")
        self.discrete = self.method == "map"
        self.steps_per_rev, self.tol, self.resolved = steps_per_rev, tol, resolved
        self.cache: dict[float, Sample] = {}
        self.evaluations = 0
        self.loosest = 0.0
        """the loosest shooting tolerance that was needed"""

    def _near(self, w: float):
        if not self.cache:
            return None
        k = min(self.cache, key=lambda s: abs(s - w))
        return self.cache[k]

    def __call__(self, w: float) -> Sample:
        w = float(w)
        if w in self.cache:
            return self.cache[w]
        self.evaluations += 1
        if not self.discrete:
            ls = self.rotor.linear_stability(w)
            s = Sample(w, ls.eigenvalues, False, ls.q)
        else:
            near = self._near(w)
            inits = [None] if near is None else [near.state, None]
            # the shooting tolerance, loosened where the integrator's own Newton iteration
            # cannot reach it (the residual stagnates: 2e-9 on the E 2e16 shaft)
            tries = [(i, t) for t in (self.tol, 100 * self.tol, 1e4 * self.tol) for i in inits]
            err = None
            for init, tol in tries:
                try:
                    o = mr.periodic_orbit(
                        self.rotor,
                        w,
                        steps_per_rev=self.steps_per_rev,
                        initial=init,
                        node=[0],
                        tol=tol,
                    )
                    self.loosest = max(self.loosest, tol)
                    break
                except mr.ConvergenceError as e:
                    err = e
            else:
                raise err
            values, stiff = o.multipliers, np.zeros(0, complex)
            if self.resolved:
                values, stiff = split_stiff(self.rotor, o)
            s = Sample(w, values, True, o.x0, o, stiff)
        self.cache[w] = s
        return s

    def margin(self, w: float, k: int) -> float:
        return float(margins(self(w).values, self(w).discrete)[k])

    def root(self, lo: float, hi: float, k: int) -> float:
        """The speed in [lo, hi] where the k-th largest margin is zero (brentq, XTOL)."""
        return scipy.optimize.brentq(
            lambda w: self.margin(w, k), lo, hi, xtol=XTOL * abs(lo), rtol=1e-15, maxiter=200
        )


@dataclass
class Change:
    """A reference stability change: kind, speed (rad/s), the crossing value (eigenvalue or
    multiplier; of a pair, the one with Im >= 0), the samples bracketing it and their unstable
    counts."""

    kind: str
    speed: float
    value: complex
    bracket: tuple[float, float]
    counts: tuple[int, int]
    stiff_near_circle: list = field(default_factory=list)


def changes(ref: Reference, lo: float, hi: float, n: int = 41) -> tuple[list[Change], list]:
    """Stability changes over [lo, hi] from ``n`` fixed-speed samples, each located by its
    order statistic; also the samples. A change between samples whose counts are equal (two
    crossings within one interval) is not seen: ``n`` bounds what is resolved."""
    speeds = np.linspace(lo, hi, n)
    samples = []
    for w in speeds:
        try:
            samples.append(ref(w))
        except mr.ConvergenceError:
            samples.append(None)
    out = []
    for a, b in zip(samples[:-1], samples[1:], strict=True):
        if a is None or b is None or a.unstable == b.unstable:
            continue
        na, nb = a.unstable, b.unstable
        k = min(na, nb)
        while k < max(na, nb):
            w = ref.root(a.speed, b.speed, k)
            v = crossing_value(ref(w).values, ref.discrete, k)
            kind = kind_of(v, ref.discrete, equilibrium=not ref.forced)
            c = Change(kind, w, v, (a.speed, b.speed), (na, nb))
            if ref.discrete:
                c.stiff_near_circle = [m for m in modes(ref.rotor, ref(w).orbit) if m["stiff"]]
            out.append(c)
            k += 2 if is_pair(v) else 1  # a pair crosses with its conjugate
    return out, samples


def hopf_speed(rotor, lo: float, hi: float) -> float:
    """The root in [lo, hi] of ``rotor.linear_stability(w).critical.real`` (brentq, xtol 1e-12
    relative): the Hopf speed where the least damped oscillating mode crosses."""
    return scipy.optimize.brentq(
        lambda w: rotor.linear_stability(w).critical.real, lo, hi, xtol=XTOL * lo, rtol=1e-15
    )


def modal_hopf_speed(rotor, lo: float, hi: float, k: int = 0) -> float:
    """The root in [lo, hi] of the k-th largest real part (0-based) of ``rotor.modal(w)``'s
    eigenvalues (one per mode)."""

    def f(w):
        return sorted((m.eigenvalue.real for m in rotor.modal(w)), reverse=True)[k]

    return scipy.optimize.brentq(f, lo, hi, xtol=XTOL * lo, rtol=1e-15)


def length_scale(rotor) -> np.ndarray:
    """Per-DOF factors that turn rotations into lengths (times the rotor's length)."""
    n = rotor.n_dof
    length = float(sum(s.length for s in rotor.shafts))
    sc = np.ones(n)
    for k in range(rotor.n_nodes):
        for d in ("rx", "ry"):
            sc[rotor.dof(k, d)] = length
    return sc


def _eigen_frequencies(rotor, orbit):
    """The monodromy's eigenvalues, the frequency estimate ||v|| / ||q|| of each eigenvector in
    length-scaled coordinates, and the time step. A generalized-alpha map's state (q, v, a)
    has its accelerations last: they do not enter the estimate."""
    n = rotor.n_dof
    mu, vec = np.linalg.eig(orbit.monodromy)
    v = vec * np.concatenate([length_scale(rotor)] * (vec.shape[0] // n))[:, None]
    f = np.linalg.norm(v[n : 2 * n], axis=0) / np.maximum(np.linalg.norm(v[:n], axis=0), 1e-300)
    steps = round(orbit.period * orbit.speed / (2 * np.pi)) * 256 if not orbit.autonomous else 256
    return mu, f, orbit.period / steps


def split_stiff(rotor, orbit):
    """The orbit's nontrivial multipliers split into resolved and numerically stiff ones
    (|lambda| dt > STIFF by the eigenvector's frequency estimate)."""
    mu, f, dt = _eigen_frequencies(rotor, orbit)
    if orbit.autonomous:  # the trivial multiplier: the real one nearest 1
        real = np.nonzero(np.abs(mu.imag) < 1e-12)[0]
        drop = real[np.argmin(np.abs(mu[real] - 1))]
        keep = np.ones(mu.size, bool)
        keep[drop] = False
        mu, f = mu[keep], f[keep]
    stiff = f * dt > STIFF
    return mu[~stiff], mu[stiff]


def modes(rotor, orbit, near: float = 0.02) -> list[dict]:
    """The multipliers of ``orbit`` within ``near`` of the unit circle with the frequency
    estimate of their eigenvector, ``||v|| / ||q||`` in length-scaled coordinates (= |lambda| of
    the continuous mode for the trapezoidal rule), its product with the time step, and whether
    that mode is numerically stiff (|lambda| dt > STIFF)."""
    mu, f, dt = _eigen_frequencies(rotor, orbit)
    out = []
    for i in np.argsort(-np.abs(mu)):
        if abs(abs(mu[i]) - 1) > near or mu[i].imag < 0:
            continue
        fi = float(f[i])
        out.append(
            {"mu": complex(mu[i]), "frequency": fi, "f_dt": fi * dt, "stiff": fi * dt > STIFF}
        )
    return out


# -- the rigid rotor of case 2, derived from the Ocvirk film -------------------------------------


@dataclass(frozen=True)
class Film:
    """A short journal bearing's geometry and oil (SI)."""

    radius: float = 0.025
    length: float = 0.020
    clearance: float = 1e-4
    viscosity: float = 0.02


def ocvirk_force(film: Film, x, y, vx, vy, w, jacobian: bool = False):
    """Force of a short (Ocvirk) pi-film on the journal (docs/physics.md, section 3):
    F = -(mu R L^3 / 2) int_{g > 0} g(T) (cos T, sin T) / h^3 dT, g = A cos T + B sin T,
    A = 2 vx + w y, B = 2 vy - w x, h = c - x cos T - y sin T, integrated by adaptive quadrature
    over the positive half circle (theta_g -+ pi / 2). With ``jacobian``, also d(Fx, Fy) /
    d(x, y, vx, vy): the integrand vanishes at the moving ends, so the derivative is the integral
    of the derivative of the integrand."""
    a = 2 * vx + w * y
    b = 2 * vy - w * x
    th = np.arctan2(b, a)
    lo, hi = th - np.pi / 2, th + np.pi / 2
    k = -film.viscosity * film.radius * film.length**3 / 2
    c = film.clearance

    def integral(fun):
        # a derivative that nearly cancels cannot reach 1e-12 relative: quad says so; the force
        # and the Jacobian agree with the core's closed form to 1e-15 (test_continuation_reference)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", scipy.integrate.IntegrationWarning)
            return scipy.integrate.quad(fun, lo, hi, epsabs=0.0, epsrel=1e-12, limit=400)[0]

    def h(t):
        return c - x * np.cos(t) - y * np.sin(t)

    def g(t):
        return a * np.cos(t) + b * np.sin(t)

    trig = (np.cos, np.sin)
    f = np.array([k * integral(lambda t, tr=tr: g(t) * tr(t) / h(t) ** 3) for tr in trig])
    if not jacobian:
        return f
    da = {"x": 0.0, "y": w, "vx": 2.0, "vy": 0.0}
    db = {"x": -w, "y": 0.0, "vx": 0.0, "vy": 2.0}
    dh = {"x": lambda t: -np.cos(t), "y": lambda t: -np.sin(t)}
    jac = np.zeros((2, 4))
    for j, s in enumerate(("x", "y", "vx", "vy")):

        def dg(t, s=s):
            return da[s] * np.cos(t) + db[s] * np.sin(t)

        def dhs(t, s=s):
            return dh[s](t) if s in dh else 0.0 * t

        for i, tr in enumerate(trig):
            jac[i, j] = k * integral(
                lambda t, tr=tr, dg=dg, dhs=dhs: (
                    tr(t) * (dg(t) / h(t) ** 3 - 3 * g(t) * dhs(t) / h(t) ** 4)
                )
            )
    return f, jac


def ocvirk_equilibrium(film: Film, load: float, w: float) -> np.ndarray:
    """Journal position (x, y) where the film carries ``load`` (N, along -y) at ``w``: the
    eccentricity from the closed-form Ocvirk load W(eps) = mu w R L^3 / (4 c^2) eps /
    (1 - eps^2)^2 sqrt(pi^2 (1 - eps^2) + 16 eps^2), the attitude angle from tan a =
    pi sqrt(1 - eps^2) / (4 eps) on the side where the quadrature force balances the load, then
    Newton on the quadrature force."""
    mu, r, ln, c = film.viscosity, film.radius, film.length, film.clearance

    def load_of(e):
        scale = mu * w * r * ln**3 / (4 * c**2)
        return scale * e / (1 - e**2) ** 2 * np.sqrt(np.pi**2 * (1 - e**2) + 16 * e**2)

    e = scipy.optimize.brentq(lambda e: load_of(e) - load, 1e-12, 1 - 1e-12, xtol=1e-15)
    att = np.arctan2(np.pi * np.sqrt(1 - e**2), 4 * e)
    best = None
    for side in (1.0, -1.0):
        ang = -np.pi / 2 + side * att
        q = e * c * np.array([np.cos(ang), np.sin(ang)])
        res = np.linalg.norm(ocvirk_force(film, *q, 0.0, 0.0, w) - [0.0, load])
        if best is None or res < best[0]:
            best = (res, q)
    q = best[1]
    for _ in range(6):
        f, jac = ocvirk_force(film, *q, 0.0, 0.0, w, jacobian=True)
        dq = np.linalg.solve(jac[:, :2], f - [0.0, load])
        q = q - dq
        if np.abs(dq).max() < 1e-15 * c:
            break
    return q


def bearing_coefficients(film: Film, load: float, w: float):
    """Equilibrium (x, y) and the stiffness and damping matrices K = -dF/dq, C = -dF/dv
    (N/m, N s/m) of one film carrying ``load`` at ``w``."""
    q = ocvirk_equilibrium(film, load, w)
    _, jac = ocvirk_force(film, *q, 0.0, 0.0, w, jacobian=True)
    return q, -jac[:, :2], -jac[:, 2:]


def shaft_compliance(youngs_modulus: float, poisson: float = 0.3, d: float = 0.05, span=0.2):
    """Midspan compliance (m/N) of the case-2 shaft, a massless Timoshenko beam on two end
    supports: span^3 / (48 E I) + span / (4 kappa G A), kappa = 6 (1 + nu) / (7 + 6 nu)."""
    area, inertia = np.pi * d**2 / 4, np.pi * d**4 / 64
    g = youngs_modulus / (2 * (1 + poisson))
    kappa = 6 * (1 + poisson) / (7 + 6 * poisson)
    return span**3 / (48 * youngs_modulus * inertia) + span / (4 * kappa * g * area)


def jeffcott_eigenvalues(w: float, mass: float = 20.0, compliance: float = 0.0, film=Film()):
    """Eigenvalues of the cylindrical motion of the case-2 rotor: a rigid body of ``mass`` (the
    disk and the shaft) on two identical films, each carrying half its weight; with a
    ``compliance`` (m/N, 0: rigid) the disk reaches massless journals through the shaft. By the
    symmetry of the rotor the tilting (conical) motion decouples from the cylindrical one; with
    the disk's diametral inertia 0 it is a first-order motion of the journals (see
    :func:`conical_eigenvalues`).

    Rigid shaft: m x'' = -2 K x - 2 C x', the 4 x 4 first-order matrix. Flexible shaft: m x'' =
    -k_s (x - x_j), 0 = k_s (x - x_j) - Z x_j with the films' impedance Z(lambda) = 2 K +
    2 lambda C: the 6 x 6 first-order matrix on (x, x', x_j) while k_s is within 1e4 of the
    films' stiffness, else (k_s up to 1e13 N/m next to the films' 1e6, where that matrix would
    lose the digits this is for) x_j eliminated, det(m lambda^2 (I + Z / k_s) + Z) = 0, its
    roots by Newton from the rigid ones."""
    _, kb, cb = bearing_coefficients(film, mass * GRAVITY / 2, w)
    z2, i2 = np.zeros((2, 2)), np.eye(2)
    rigid = np.linalg.eigvals(np.block([[z2, i2], [-2 * kb / mass, -2 * cb / mass]]))
    if compliance == 0.0:
        return rigid
    if compliance * np.abs(2 * kb).max() > 1e-4:
        ks = 1.0 / compliance
        c2inv = np.linalg.inv(2 * cb)
        a = np.block(
            [
                [z2, i2, z2],
                [-ks / mass * i2, z2, ks / mass * i2],
                [ks * c2inv, z2, -c2inv @ (ks * i2 + 2 * kb)],
            ]
        )
        return np.linalg.eigvals(a)

    def root(lam):
        # Newton on det P(lambda): the step -1 / tr(P^-1 P')
        for _ in range(50):
            z, dz = 2 * kb + 2 * lam * cb, 2 * cb
            p = mass * lam**2 * (i2 + compliance * z) + z
            dp = 2 * mass * lam * (i2 + compliance * z) + mass * lam**2 * compliance * dz + dz
            try:
                step = -1.0 / np.trace(np.linalg.solve(p, dp))
            except np.linalg.LinAlgError:  # P exactly singular: lam is a root
                break
            lam = lam + step
            if abs(step) < 1e-15 * abs(lam):
                break
        return lam

    return np.array([root(complex(z)) for z in rigid])


def conical_eigenvalues(w: float, mass: float = 20.0, film=Film()):
    """The tilting motion of the case-2 rigid rotor without diametral inertia: the journals at
    -+a move by -+a theta and the film moments balance, 2 a^2 (C theta' + K theta) = 0: the
    eigenvalues of -C^-1 K (first order, 2 values)."""
    _, kb, cb = bearing_coefficients(film, mass * GRAVITY / 2, w)
    return np.linalg.eigvals(-np.linalg.solve(cb, kb))


def whirl_eigenvalue(eigs: np.ndarray) -> complex:
    """The oscillating eigenvalue of largest real part."""
    osc = eigs[eigs.imag > 0]
    return complex(osc[np.argmax(osc.real)])


def jeffcott_hopf(compliance: float = 0.0, mass: float = 20.0, lo=700.0, hi=900.0) -> float:
    """The Hopf speed of :func:`jeffcott_eigenvalues` (brentq, xtol 1e-12 relative)."""
    return scipy.optimize.brentq(
        lambda w: whirl_eigenvalue(jeffcott_eigenvalues(w, mass, compliance)).real,
        lo,
        hi,
        xtol=XTOL * lo,
        rtol=1e-15,
    )


def rigid_rotor_hopf(mass: float = 20.0) -> float:
    """The Hopf speed of the rigid case-2 rotor (rigid shaft; ``mass`` the disk's and the
    shaft's)."""
    return jeffcott_hopf(0.0, mass)


def case2_eigenvalues(youngs_modulus: float, density: float, w: float, disk_mass: float = 20.0):
    """The cylindrical eigenvalues of :func:`stiff_shaft_rotor` (E, density) at ``w`` by the
    Jeffcott model (see :func:`case2_hopf`)."""
    shaft_mass = density * np.pi * 0.05**2 / 4 * 0.2
    return jeffcott_eigenvalues(w, disk_mass + shaft_mass, shaft_compliance(youngs_modulus))


def case2_hopf(youngs_modulus: float, density: float, disk_mass: float = 20.0) -> float:
    """The Hopf speed of :func:`stiff_shaft_rotor` (E, density) by the Jeffcott model: the
    shaft's mass added to the disk's, its midspan compliance in series with the films."""
    shaft_mass = density * np.pi * 0.05**2 / 4 * 0.2
    return jeffcott_hopf(shaft_compliance(youngs_modulus), disk_mass + shaft_mass)


# -- transients -------------------------------------------------------------------------------


def settle(rotor, w: float, start, revolutions: int, node: int = 0, steps_per_rev: int = 128):
    """A fixed-speed transient of ``revolutions`` from ``start`` (an earlier result, or
    ``("kick", s)``: the equilibrium with every node displaced by s times the smallest clearance
    along x, at rest). Returns the whirl radius of ``node`` over the last 40 revolutions (the
    largest distance from its mean over whole whirl periods, over the clearance; the samples
    every second step) and the result (to continue from)."""
    c = min(b.clearance for b in rotor.nonlinear_bearings)
    rev = 2 * np.pi / w
    dt = rev / steps_per_rev
    if isinstance(start, tuple):
        st = rotor.simulate(w, dt, dt, initial="equilibrium", nodes=[node])
        q = st.final_q.values.copy()
        for k in range(rotor.n_nodes):
            q[rotor.dof(k, "x")] += start[1] * c
        st["final_q"] = ("dof", q)
        start = st
    ds = rotor.simulate(w, revolutions * rev, dt, initial=start, nodes=[node], decimation=2)
    t = ds.time.values
    tail = t > t[-1] - 40 * rev
    x, y = ds.x.sel(node=node).values[tail], ds.y.sel(node=node).values[tail]
    # the orbit's mean over whole whirl periods (between the first and the last upward crossing
    # of its mean height): over a fixed number of revolutions a whirl near half the speed would
    # bias it by a fraction of the radius
    up = np.nonzero((y[:-1] < y.mean()) & (y[1:] >= y.mean()))[0]
    if len(up) >= 3:
        x, y = x[up[0] : up[-1]], y[up[0] : up[-1]]
    return float(np.hypot(x - x.mean(), y - y.mean()).max() / c), ds


def run_down(rotor, w_hi: float, speeds, revolutions: int = 2000, kick: float = 0.01):
    """Whirl radii (over the clearance) along a stepwise run-down: settle at ``w_hi`` from the
    equilibrium kicked by ``kick``, then at each of ``speeds`` in turn from the state reached
    (the speed held for ``revolutions`` at each step)."""
    a, ds = settle(rotor, w_hi, ("kick", kick), revolutions)
    out = [(w_hi, a)]
    for w in speeds:
        a, ds = settle(rotor, w, ds, revolutions)
        out.append((float(w), a))
    return out


def small_cycle(rotor, w: float, amplitude: float):
    """The whirl cycle at ``w`` that fixed-speed shooting (``mr.periodic_orbit(period="auto")``)
    finds from the equilibrium displaced along the real part of its critical eigenvector, the
    largest journal component ``amplitude`` times the clearance; returns (its radius at node 0
    over the clearance, its stability, the orbit), or None if shooting fails. A radius of 0 is
    the equilibrium itself (also a fixed point of the map)."""
    ls = rotor.linear_stability(w)
    n = rotor.n_dof
    c = min(b.clearance for b in rotor.nonlinear_bearings)
    lam = ls.critical
    v = ls.eigenvectors[:, int(np.argmin(np.abs(ls.eigenvalues - lam)))]
    v = v / v[rotor.dof(rotor.nonlinear_bearings[0].node, "x")]
    x = np.concatenate([ls.q, np.zeros(n)]) + amplitude * c * v.real
    try:
        o = mr.periodic_orbit(
            rotor, w, period="auto", initial=(x, 2 * np.pi / lam.imag), node=[0], tol=1e-10
        )
    except mr.ConvergenceError:
        return None
    xo, yo = o.orbit.x.values[:, 0], o.orbit.y.values[:, 0]
    return float(np.hypot(xo - xo.mean(), yo - yo.mean()).max() / c), bool(o.stable), o


def cycle_fold_speed(rotor, start, w_end: float, step: float = 1.0, min_step: float = 1e-5):
    """A fold of whirl cycles by fixed-speed shooting of the autonomous cycle
    (``mr.periodic_orbit(period="auto")``): from ``start`` (a speed: the cycle a transient
    reaches there from the equilibrium kicked by 1 % of the clearance; or a PeriodicOrbit),
    natural-parameter steps towards ``w_end``, each shot from the last cycle; a step that does
    not converge is halved, down to ``min_step`` (rad/s). A cycle exists at every speed where
    one converged, so the fold lies beyond the last one; near it the speed is a quadratic
    function of the period (w - w_f ~ (T - T_f)^2), fitted through the last five cycles, whose
    extremum is the fold. (The multipliers are no guide there: the fold's multiplier and the
    trivial one of the discrete map meet near +1 as a complex pair.) Returns (w_f, the last
    speed with a cycle, [(w, period, largest real part of a multiplier)])."""
    if isinstance(start, PeriodicOrbit):
        guess, w = start, start.speed
    else:
        w = float(start)
        _, ds = settle(rotor, w, ("kick", 0.01), 2000)
        x = np.concatenate([ds.final_q.values, ds.final_v.values])
        guess = (x, _transient_period(ds, 2 * np.pi / w))
    sign = 1.0 if w_end > w else -1.0
    track = []
    h = step
    while (w_end - (w + sign * h)) * sign > 0 and h >= min_step:
        try:
            o = mr.periodic_orbit(
                rotor, w + sign * h, period="auto", initial=guess, node=[0], tol=1e-11
            )
        except mr.ConvergenceError:
            h /= 2
            continue
        w = w + sign * h
        track.append((float(w), float(o.period), float(np.max(o.multipliers.real))))
        guess = o
    ws = np.array([t[0] for t in track[-5:]])
    ts = np.array([t[1] for t in track[-5:]])
    t0 = ts.mean()
    c2, c1, c0 = np.polyfit((ts - t0) / t0, ws, 2)
    return float(c0 - c1**2 / (4 * c2)), float(w), track


def _transient_period(ds, rev: float) -> float:
    t = ds.time.values
    y = ds.y.isel(node=0).values
    tail = t > t[-1] - 40 * rev
    ym = y[tail].mean()
    up = np.nonzero((y[:-1] < ym) & (y[1:] >= ym) & tail[:-1])[0]
    tc = t[up] + (ym - y[up]) / (y[up + 1] - y[up]) * (t[up + 1] - t[up])
    return float(np.mean(np.diff(tc)))


def criticality_evidence(rotor, lo: float, hi: float) -> dict:
    """The fixed-speed and transient evidence of a whirl's criticality (the numbers quoted in
    the builders' docstrings): the Hopf speed (linear_stability root in [lo, hi]), the small
    cycles that shooting finds at 1 -+ 1e-5, 1e-4, 1e-3 of it (radius over the clearance and
    stability; radius 0 is the equilibrium), the radii of transients from the equilibrium kicked
    by 1 % of the clearance above it, and a run-down from 1.03 w_H."""
    wh = hopf_speed(rotor, lo, hi)
    out = {"hopf": wh, "critical": rotor.linear_stability(wh).critical, "small_cycles": {}}
    for d in (-1e-3, -1e-4, -1e-5, 1e-6, 1e-5, 1e-4):
        found = [small_cycle(rotor, wh * (1 + d), a) for a in (0.02, 0.05, 0.1)]
        out["small_cycles"][d] = sorted({(round(f[0], 4), f[1]) for f in found if f is not None})
    out["kicked"] = {
        f: settle(rotor, f * wh, ("kick", 0.01), 3000)[0] for f in (1.0025, 1.005, 1.01, 1.02)
    }
    out["run_down"] = run_down(
        rotor, 1.03 * wh, [f * wh for f in (1.0, 0.99, 0.98, 0.97, 0.96, 0.95, 0.94)]
    )
    return out


def mode_of(rotor, w: float, k: int = 0) -> tuple[str, str]:
    """The whirl direction and the shape of the k-th oscillating eigenvalue (by decreasing real
    part) of ``rotor.linear_stability(w)``: "forward" when the journal of the first bearing
    turns with the shaft (x to y: Im(conj(v_x) v_y) < 0 for the eigenvector of Im lambda > 0),
    else "backward"; "cylindrical" when the first and last bearings' journals move in phase
    (Re(conj(v_first) v_last) > 0 over x and y), else "conical"."""
    ls = rotor.linear_stability(w)
    osc = [i for i, z in enumerate(ls.eigenvalues) if z.imag > 0]
    i = sorted(osc, key=lambda i: -ls.eigenvalues[i].real)[k]
    v = ls.eigenvectors[:, i]
    nl = rotor.nonlinear_bearings
    first = np.array([v[rotor.dof(nl[0].node, d)] for d in ("x", "y")])
    last = np.array([v[rotor.dof(nl[-1].node, d)] for d in ("x", "y")])
    whirl = "forward" if np.imag(np.conj(first[0]) * first[1]) < 0 else "backward"
    shape = "cylindrical" if np.real(np.vdot(first, last)) > 0 else "conical"
    return whirl, shape
