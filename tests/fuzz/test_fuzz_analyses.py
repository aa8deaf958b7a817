"""Fuzzing the analyses: every option in range, at a bound or hostile, a few at a time, on two
small rotors (one on linear bearings, one on short journal bearings)."""

from __future__ import annotations

import functools

import hypothesis.strategies as st
import numpy as np
from fuzzing import (
    NOT_A_NUMBER,
    Bad,
    check,
    choice,
    examples,
    finite_dataset,
    flag,
    optional,
    real,
    unwrap,
    whole,
)
from hypothesis import given

import mrrotor as mr

STEEL = mr.Material(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)
N_NODES = 5


@functools.cache
def linear_rotor():
    """A small rotor on damped linear bearings with an unbalanced central disk (20 DOFs)."""
    return mr.Rotor(
        shafts=[mr.Shaft(element_lengths=[0.1] * 4, outer_diameters=0.02, material=STEEL)],
        disks=[
            mr.Disk(node=2, mass=2.0, polar_inertia=2e-3, diametral_inertia=1e-3, unbalance=2e-5)
        ],
        bearings=[mr.LinearBearing(node=n, kxx=2e6, kyy=2e6, cxx=200.0, cyy=200.0) for n in (0, 4)],
    )


@functools.cache
def journal_rotor():
    """The same shaft and disk on two short journal bearings, with gravity (nonlinear)."""
    brg = dict(radius=0.0125, length=0.01, clearance=1e-4, viscosity=0.02)
    return mr.Rotor(
        shafts=[mr.Shaft(element_lengths=[0.1] * 4, outer_diameters=0.02, material=STEEL)],
        disks=[
            mr.Disk(node=2, mass=2.0, polar_inertia=2e-3, diametral_inertia=1e-3, unbalance=2e-5)
        ],
        bearings=[mr.ShortBearing(node=0, **brg), mr.ShortBearing(node=4, **brg)],
        gravity=9.81,
        damping_beta=1e-4,
    )


ROTORS = st.sampled_from([linear_rotor, journal_rotor])
NODE = whole(0, N_NODES - 1, beyond=N_NODES - 1)
NODES = whole(0, N_NODES - 1, beyond=N_NODES - 1, lists=True)
"""A node, for an option that also takes a list of nodes."""


HOSTILE_LISTS = [
    Bad([]),
    Bad("fast"),
    Bad([np.nan]),
    Bad([1.0, np.inf]),
    Bad([True, 2.0]),
    Bad([[1.0, 2.0]]),
    Bad(None),
    Bad(["1.0"]),
]


def speeds(lo, hi, min_size=1, max_size=4, speed: bool = True, negative_ok: bool = False):
    """A list of speeds (or, with ``speed=False``, other values) in [lo, hi], or a hostile one
    (``Bad``): absurd speeds are bad, and negative ones unless ``negative_ok`` (a steady state
    in reverse rotation)."""
    hostile = HOSTILE_LISTS + ([Bad([1e300, 1e301])] if speed else [])
    hostile += [[-1.0, 2.0] if negative_ok else Bad([-1.0, 2.0])] if speed else []
    return st.one_of(
        st.lists(st.floats(lo, hi), min_size=min_size, max_size=max_size),
        st.sampled_from(hostile),
    )


def options(spec: dict, max_options: int = 3):
    """Up to ``max_options`` of the options in ``spec`` (name: strategy), drawn together."""
    return st.lists(st.sampled_from(sorted(spec)), max_size=max_options, unique=True).flatmap(
        lambda names: st.fixed_dictionaries({n: spec[n] for n in names})
    )


def split(drawn: dict) -> tuple[dict, tuple | None]:
    """Keyword arguments and the names of the options that must be refused (or None)."""
    kw, bad = {}, []
    for name, v in drawn.items():
        kw[name], is_bad = unwrap(v)
        if is_bad:
            bad.append(name)
    return kw, (tuple(bad) or None)


# -- time integration ------------------------------------------------------------------------
SIMULATE = dict(
    speed=st.one_of(
        real(50.0, 400.0),
        st.sampled_from([Bad("fast"), Bad(None), Bad(1e300), Bad([100.0])]),
    ),
    duration=real(1e-3, 0.02),
    dt=real(2e-5, 2e-4),
    nodes=st.one_of(st.none(), st.lists(NODE, min_size=1, max_size=3), st.just(Bad([]))),
    decimation=whole(1, 4),
    velocities=flag(),
    bearing_forces=flag(),
    tolerance=real(1e-12, 1e-3),
    max_halvings=whole(0, 6, beyond=20),
    rho_inf=real(0.0, 1.0),
    progress=st.sampled_from([False, Bad("no"), Bad(1)]),
    initial=st.sampled_from([None, "equilibrium", Bad("rest"), Bad(3.0)]),
)


@examples(40)
@given(ROTORS, options(SIMULATE))
def test_simulate(rotor, drawn):
    kw, bad = split(drawn)
    base = dict(speed=200.0, duration=5e-3, dt=1e-4)
    args = {**base, **kw}
    check(
        lambda: rotor().simulate(**args),
        refuse=bad,
        also=tuple(kw),
        finite=lambda ds: finite_dataset(ds, ["x", "y", "final_q", "final_v"]),
    )


PROFILES = dict(
    start_speed=real(0.0, 300.0),
    end_speed=real(0.0, 300.0),
    start_time=real(0.0, 1e-3),
    end_time=real(1e-3, 5e-3),
)


@examples(20)
@given(options(PROFILES, 2))
def test_speed_profiles(drawn):
    kw, bad = split(drawn)
    args = {**dict(start_speed=100.0, end_speed=200.0, start_time=0.0, end_time=4e-3), **kw}
    ramp = check(lambda: mr.Ramp(**args), refuse=bad, also=tuple(kw))
    if isinstance(ramp, mr.Ramp):
        check(
            lambda: journal_rotor().simulate(ramp, 4e-3, 2e-5, initial="equilibrium"),
            finite=lambda ds: finite_dataset(ds, ["x", "y"]),
        )


# -- linear analyses -------------------------------------------------------------------------
MODAL = dict(
    speed=real(10.0, 2000.0),
    n_modes=optional(whole(1, 8, beyond=10_000)),
    method=choice(["auto", "dense", "sparse"]),
    linearize=flag(),
    rpm=flag(),
)


@examples(40)
@given(ROTORS, options(MODAL))
def test_modal(rotor, drawn):
    kw, bad = split(drawn)
    check(
        lambda: rotor().modal(**{"speed": 100.0, **kw}),
        refuse=bad,
        also=tuple(kw),
        finite=lambda m: [("frequency_hz", m.frequency_hz), ("damping", m.damping_ratio)],
    )


CAMPBELL = dict(
    speeds=speeds(0.0, 1500.0, 2, 4),
    n_modes=whole(1, 4, beyond=200),
    harmonics=st.one_of(
        st.lists(st.floats(0.5, 3.0), min_size=1, max_size=2),
        st.sampled_from([Bad([np.nan]), Bad(["1x"]), Bad([-1.0])]),
    ),
    max_damping_ratio=real(0.0, 1.0),
    tracking=choice(["mac", "frequency"]),
    include_backward=flag(),
    rpm=flag(),
    refine_mac=real(0.0, 1.0),
    min_mac=real(0.0, 1.0),
    max_refinements=whole(0, 2, beyond=8),
)


def _campbell_speeds(drawn):
    if "speeds" in drawn and not isinstance(drawn["speeds"], Bad):
        drawn["speeds"] = sorted(drawn["speeds"])
    return drawn


@examples(30)
@given(ROTORS, options(CAMPBELL).map(_campbell_speeds))
def test_campbell(rotor, drawn):
    kw, bad = split(drawn)
    args = {"speeds": [100.0, 400.0, 800.0], **kw}

    def crit(ds):
        return [(k, ds[k].values) for k in ds.data_vars if k.startswith("critical_speeds")]

    check(lambda: rotor().campbell(**args), refuse=bad, also=tuple(kw), finite=crit)


def test_campbell_size_is_capped():
    check(lambda: linear_rotor().campbell(np.linspace(0.0, 1.0, 10**6)), refuse="speeds")


UNBALANCE = dict(
    speeds=speeds(0.0, 2000.0, 1, 8),
    nodes=st.one_of(optional(NODES), st.lists(NODE, max_size=3)),
    unbalances=st.one_of(
        st.none(),
        st.lists(st.tuples(NODE, real(0.0, 1e-3), real(-7.0, 7.0)), max_size=2),
        st.sampled_from([Bad("disk"), Bad([(2,)]), Bad([{"node": 2}]), Bad([[2, "a", 0.0]])]),
    ),
    solver=choice(["auto", "qz", "direct"]),
    rpm=flag(),
)


@examples(40)
@given(ROTORS, options(UNBALANCE))
def test_unbalance_response(rotor, drawn):
    kw, bad = split(drawn)
    for name in ("nodes", "unbalances"):
        if isinstance(kw.get(name), list) and not kw[name]:  # an empty list of them is bad
            bad = (*(bad or ()), name)
    check(
        lambda: rotor().unbalance_response(**{"speeds": [100.0, 200.0], **kw}),
        refuse=bad,
        also=tuple(kw),
        finite=lambda ds: finite_dataset(ds, ["x_amplitude", "y_amplitude", "major_axis"]),
    )


@examples(30)
@given(ROTORS, real(0.0, 2000.0), optional(whole(1, 4)), whole(1, 4, beyond=200))
def test_static_equilibrium_and_mode_shapes(rotor, speed, n_modes, ppe):
    (speed, bad_speed), (n, bad_n), (p, bad_p) = unwrap(speed), unwrap(n_modes), unwrap(ppe)
    check(
        lambda: rotor().static_equilibrium(speed),
        refuse="speed" if bad_speed else None,
        finite=lambda ds: finite_dataset(ds, ["x", "y"]),
    )
    bad = tuple(
        name
        for name, b in (("speed", bad_speed), ("n_modes", bad_n), ("points_per_element", bad_p))
        if b
    )
    check(
        lambda: rotor().mode_shapes(speed, n, points_per_element=p),
        refuse=bad or None,
        also=("speed", "n_modes", "points_per_element"),
        finite=lambda ds: [("frequency_hz", ds.frequency_hz.values)],
    )


@examples(15)
@given(
    st.one_of(
        st.tuples(st.floats(0.0, 500.0), st.floats(500.0, 3000.0)),
        st.sampled_from([Bad((100.0,)), Bad((500.0, 100.0)), Bad("fast"), Bad((np.nan, 1.0))]),
    ),
    whole(2, 6, beyond=10_000),
    real(1e-3, 0.2),
)
def test_stability_threshold(speed_range, n_scan, xtol):
    kw, bad = split(dict(speed_range=speed_range, n_scan=n_scan, xtol=xtol))
    check(lambda: journal_rotor().stability_threshold(**kw), refuse=bad, also=tuple(kw))


# -- periodic orbits and continuation --------------------------------------------------------
PERIODIC = dict(
    speed=st.one_of(real(100.0, 400.0), st.sampled_from([Bad(0.0), Bad(1e300)])),
    period=st.one_of(whole(1, 2, beyond=64), st.sampled_from(["auto", Bad("twice")])),
    steps_per_rev=whole(8, 32, beyond=65_536),
    tol=real(1e-10, 1e-6),
    max_iter=whole(1, 6, beyond=1000),
    settle_revolutions=whole(1, 5, beyond=100_000),
    node=optional(NODES),
    initial=st.sampled_from([None, Bad([0.0] * 3), Bad([np.nan] * 40), Bad("rest")]),
)


@examples(25)
@given(options(PERIODIC))
def test_periodic_orbit(drawn):
    kw, bad = split(drawn)
    args = {"speed": 200.0, "steps_per_rev": 16, "max_iter": 15, **kw}

    def out(o):
        return [("x0", o.x0), ("period", o.period), ("multipliers", o.multipliers)]

    check(
        lambda: mr.periodic_orbit(journal_rotor(), **args), refuse=bad, also=tuple(kw), finite=out
    )


CONTINUATION = dict(
    parameter=st.sampled_from(
        [
            "speed",
            "disks[0].unbalance",
            Bad(""),
            Bad("bogus"),
            Bad("couplings[5].radial_offset"),
            Bad("bearings[-1].viscosity"),
            Bad("disks[0].node"),
            Bad("__class__"),
            Bad(3),
        ]
    ),
    start=real(150.0, 250.0),
    stop=real(250.0, 350.0),
    max_points=whole(1, 3, beyond=100_000),
    max_branches=whole(1, 2, beyond=100),
    step=real(0.01, 0.1),
    max_step=real(0.1, 0.5),
    tol=st.one_of(real(1e-12, 1e-6), st.sampled_from([Bad(1.0), Bad(1e-3), Bad(0.0)])),
    refine_rtol=st.one_of(real(1e-12, 1e-4), st.sampled_from([Bad(1.0), Bad(-1e-9)])),
    switch=flag(),
    switch_amplitude=real(1e-3, 0.5),
    settle_revolutions=whole(0, 5, beyond=100_000),
    steps_per_rev=whole(8, 32, beyond=65_536),
    period=whole(1, 2, beyond=64),
    kind=choice(["auto", "periodic", "equilibrium"]),
    node=NODES,
    progress=st.sampled_from([False, Bad("quiet")]),
)


@examples(25)
@given(options(CONTINUATION))
def test_continuation(drawn):
    kw, bad = split(drawn)
    args = {
        "parameter": "speed",
        "start": 200.0,
        "stop": 300.0,
        "max_points": 2,
        "steps_per_rev": 16,
        "progress": False,
        **kw,
    }
    if args["parameter"] != "speed" and not isinstance(args["parameter"], int):
        # a model parameter: its range and the running speed
        args.setdefault("speed", 200.0)
        if "start" not in kw and "stop" not in kw:
            args["start"], args["stop"] = 1e-5, 3e-5

    def out(res):
        for b in res.branches:
            yield "parameter", b.parameter.values
            yield "state", b.state.values

    check(lambda: mr.continuation(journal_rotor(), **args), refuse=bad, also=tuple(kw), finite=out)


# -- steady responses: bifurcation diagrams, waterfalls, run-ups ------------------------------
STEADY = dict(
    transient_revs=whole(0, 5, beyond=1_000_000),
    record_revs=whole(1, 4, beyond=100_000),
    steps_per_rev=whole(8, 32, beyond=65_536),
    trace_per_rev=whole(1, 8, beyond=65_536),
    section_angle=real(-7.0, 7.0),
    tolerance=real(1e-12, 0.1),
    max_halvings=whole(0, 6, beyond=30),
    rho_inf=real(0.0, 1.0),
)
SWEEP = dict(
    STEADY,
    values=speeds(1e-6, 4e-5, 1, 3, speed=False),
    node=NODE,
    threads=whole(0, 2, beyond=1024),
    batch_size=optional(whole(1, 4, beyond=100_000)),
    continuation=flag(),
    progress=st.sampled_from([False, Bad("no")]),
    speed=st.one_of(real(100.0, 300.0), st.sampled_from([Bad(0.0), Bad(None), Bad("fast")])),
    parameter=st.sampled_from(
        ["disks[0].unbalance", "bearings[0].viscosity", Bad("bogus"), Bad(""), Bad(None)]
    ),
    bogus_option=st.just(Bad(1)),
)
QUICK_STEADY = dict(transient_revs=2, record_revs=2, steps_per_rev=16, trace_per_rev=4)


def _section_finite(ds):
    ok = (ds.error.values == "") & ds.done.values
    yield "x", ds.x.values[ok]
    yield "y", ds.y.values[ok]


@examples(25)
@given(options(SWEEP))
def test_bifurcation(drawn):
    kw, bad = split(drawn)
    args = {
        "parameter": "disks[0].unbalance",
        "values": [1e-5, 2e-5],
        "speed": 200.0,
        "node": 2,
        "progress": False,
        **QUICK_STEADY,
        **kw,
    }
    if args["parameter"] == "bearings[0].viscosity" and "values" not in kw:
        args["values"] = [0.02]
    check(
        lambda: mr.bifurcation(journal_rotor(), **args),
        refuse=bad,
        also=tuple(kw),
        finite=_section_finite,
    )


WATERFALL = dict(
    STEADY,
    record_revs=whole(2, 4, beyond=100_000),
    trace_per_rev=whole(5, 8, beyond=65_536),
    speeds=speeds(100.0, 300.0, 1, 3, negative_ok=True),
    node=NODE,
    direction=choice(["x", "y"]),
)


@examples(20)
@given(options(WATERFALL))
def test_waterfall(drawn):
    kw, bad = split(drawn)
    quick = dict(QUICK_STEADY, trace_per_rev=8)
    args = {"speeds": [150.0, 250.0], "node": 2, "progress": False, **quick, **kw}

    def out(wf):
        ok = wf.error.values == ""
        yield "amplitude", wf.amplitude.values[ok]
        yield "speed", wf.speed.values
        assert np.all(np.diff(wf.speed.values) > 0)  # a diagram over increasing speed

    check(lambda: mr.waterfall(journal_rotor(), **args), refuse=bad, also=tuple(kw), finite=out)


RUN_UP = dict(
    start_speed=real(0.0, 100.0),
    end_speed=real(100.0, 300.0),
    duration=real(0.1, 0.3),
    node=NODE,
    steps_per_rev=whole(8, 32, beyond=65_536),
    smooth_revs=optional(whole(1, 10, beyond=100_001)),
    partial_ok=flag(),
    progress=st.sampled_from([False, Bad("no")]),
    currents=st.sampled_from([None, Bad(1.0)]),  # the rotor has no MR device
)


@examples(20)
@given(ROTORS, options(RUN_UP))
def test_run_up(rotor, drawn):
    kw, bad = split(drawn)
    args = {
        "start_speed": 50.0,
        "end_speed": 250.0,
        "duration": 0.1,
        "node": 2,
        "steps_per_rev": 16,
        "progress": False,
        **kw,
    }

    def out(ru):
        yield from finite_dataset(ru, ["amplitude_x", "amplitude_y"])
        assert ru.speed.size > 0 or ru.attrs["error"]

    check(lambda: mr.run_up(rotor(), **args), refuse=bad, also=tuple(kw), finite=out)


# -- bearings and MR currents ----------------------------------------------------------------
C = 1e-4
FILM = dict(node=0, radius=0.02, clearance=C)
"""The journal of the film bearings below."""
BEARINGS = {
    "short": mr.ShortBearing(**FILM, length=0.01, viscosity=0.02),
    "mr": mr.MRBearing(**FILM, length=0.01, viscosity=0.02, current=0.5, yield_coefficient=1e-7),
    "finite": mr.FiniteBearing(**FILM, length=0.02, viscosity=0.02, n_theta=16, n_z=4, table="off"),
    "damper": mr.SqueezeFilmDamper(**FILM, length=0.01, viscosity=0.05),
    "linear": mr.LinearBearing(node=0, kxx=1e7, kyy=1e7),
}
STATE = st.one_of(
    st.floats(-1.2 * C, 1.2 * C),
    st.sampled_from([0.0, 0.99 * C, -0.999 * C, 1e300]),
    st.sampled_from(NOT_A_NUMBER[:9]).map(Bad),
)


@examples(80)
@given(
    st.sampled_from(sorted(BEARINGS)),
    st.fixed_dictionaries(
        dict(
            x=STATE,
            y=STATE,
            vx=st.one_of(st.floats(-1.0, 1.0), STATE, st.just([0.1, 0.2])),
            vy=st.floats(-1.0, 1.0),
            speed=st.one_of(real(0.0, 1000.0, arrays=True), st.just(Bad("fast"))),
        )
    ),
)
def test_bearing_forces_and_jacobians(name, drawn):
    kw, bad = split(drawn)
    kw = {k: v for k, v in kw.items()}
    b = BEARINGS[name]
    # NaN and inf states are no numbers the arrays refuse: the core refuses them by state
    hard = tuple(k for k in (bad or ()) if not isinstance(kw[k], float))
    for f in (b.force, b.jacobian):
        out = check(lambda f=f: f(**kw), refuse=hard or None)
        if isinstance(out, np.ndarray):
            assert np.all(np.isfinite(out)), (name, kw, out)
            if bad:
                raise AssertionError(f"{bad} accepted by {name}.{f.__name__}: {out}")


@examples(30)
@given(
    whole(2, 32, beyond=10**6),
    whole(1, 8, beyond=10**6),
    st.floats(-0.9 * C, 0.9 * C),
    real(0.0, 500.0),
)
def test_pressure_field(n_theta, n_z, x, speed):
    kw, bad = split(dict(n_theta=n_theta, n_z=n_z, speed=speed))
    check(
        lambda: BEARINGS["finite"].pressure_field(x, 0.0, **kw),
        refuse=bad,
        also=tuple(kw),
        finite=lambda out: [("p", out[0])],
    )


@examples(30)
@given(
    st.sampled_from(["short", "mr", "finite", "linear"]),
    real(1.0, 1e3),
    st.one_of(real(10.0, 1000.0), st.just(Bad(0.0))),
    real(-4.0, 4.0),
)
def test_bearing_equilibrium(name, load, speed, angle):
    kw, bad = split(dict(load=load, speed=speed, angle=angle))
    if name == "linear":
        bad = ("kind",)  # a linear bearing has no clearance
    check(
        lambda: BEARINGS[name].equilibrium(**kw),
        refuse=bad,
        also=tuple(kw),
        finite=lambda q: [("q", q)],
    )


@examples(25)
@given(
    real(-2.0, 2.0),
    st.one_of(
        st.none(),
        st.lists(whole(0, 1), max_size=2),
        st.sampled_from([Bad("all"), Bad([5]), Bad([True]), Bad(0)]),
    ),
)
def test_with_current(current, bearings):
    if isinstance(bearings, list):
        items = [unwrap(i) for i in bearings]
        bearings = Bad([v for v, _ in items]) if any(b for _, b in items) else [v for v, _ in items]
    kw, bad = split(dict(current=current, bearings=bearings))
    check(lambda: mr.with_current(mr.examples.mr_rotor(), **kw), refuse=bad, also=tuple(kw))


@examples(15)
@given(
    choice(["misaligned_rotor", "mr_rotor", "mr_damper_rotor", "overhung_rotor"]),
    choice(["short", "finite"]),
)
def test_examples_load(name, film):
    kw, bad = split(dict(name=name, film=film))
    if kw["film"] == "finite" and kw["name"] in ("overhung_rotor", "mr_damper_rotor"):
        bad = bad or ("film",)  # no short or MR bearing to replace
    check(lambda: mr.examples.load(**kw), refuse=bad, also=tuple(kw))


# -- signal analysis helpers -------------------------------------------------------------------
SIGNAL = st.one_of(
    st.lists(st.floats(-1.0, 1.0), min_size=1, max_size=64),
    st.sampled_from(HOSTILE_LISTS),
)


@examples(30)
@given(SIGNAL, SIGNAL, real(1e-4, 1e-2), st.sampled_from(["hann", "none", Bad("hamming")]))
def test_spectra(x, y, dt, window):
    kw, bad = split(dict(signal=x, dt=dt, window=window))
    if isinstance(kw["signal"], list) and len(kw["signal"]) < 3:  # too short for a spectrum
        bad = (*(bad or ()), "signal")
    check(
        lambda: mr.analysis.spectrum(**kw),
        refuse=bad,
        also=tuple(kw),
        finite=lambda out: [("freqs", out[0]), ("amplitude", out[1])],
    )
    kw, bad = split(dict(x=x, y=y, dt=dt))
    (xv, _), (yv, _) = unwrap(x), unwrap(y)
    if bad is None and (len(xv) != len(yv) or len(xv) < 3):
        bad = ("x", "y")
    check(
        lambda: mr.analysis.full_spectrum(**kw),
        refuse=bad,
        also=tuple(kw),
        finite=lambda out: [("freqs", out[0]), ("amplitude", out[1])],
    )
