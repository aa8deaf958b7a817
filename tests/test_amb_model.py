"""The magnetic bearing in the model: its fields and defaults, the checks that name the field
(also as hypothesis properties over random bad values), the model file round trip, the force
law through the binding against its formula and finite differences, and the time loop's clear
refusal."""

from __future__ import annotations

import math
import warnings

import hypothesis.strategies as st
import numpy as np
import pytest
from hypothesis import given, settings

import mrrotor as mr

STIFF = mr.Material(density=7800.0, youngs_modulus=1e16, poisson_ratio=0.3)
PID = dict(kind="pid", kp=16_000.0, ki=0.0, kd=18.0, derivative_time_constant=1e-4)
AMB = dict(air_gap=5e-4, bias_current=2.0, force_constant=2.5e-6, current_limit=4.0)


def amb(node=0, **kw) -> dict:
    d = dict(kind="magnetic", node=node, controller=dict(PID), **AMB)
    d.update(kw)
    return d


def rotor(*bearings) -> mr.Rotor:
    shaft = mr.Shaft(element_lengths=[0.1, 0.1], outer_diameters=0.1, material=STIFF)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mr.ModelWarning)
        return mr.Rotor(shafts=[shaft], bearings=list(bearings))


def test_fields_and_defaults():
    b = mr.MagneticBearing(**amb())
    assert b.kind == "magnetic" and b.support is None
    assert b.sensor == mr.Sensor() and b.sensor.measures == "displacement"
    assert (b.sensor.gain, b.sensor.filter_time_constant, b.sensor.node) == (1.0, None, None)
    assert isinstance(b.controller, mr.PIDController)
    assert (b.sampling_period, b.delay) == (None, 0.0)
    ss = mr.MagneticBearing(
        **amb(controller=dict(kind="state_space", a=[[-1.0]], b=[[1.0]], c=[[2.0]], d=[[3.0]]))
    )
    assert isinstance(ss.controller, mr.StateSpaceController)
    # a static gain: no states
    mr.MagneticBearing(**amb(controller=dict(kind="state_space", a=[], b=[], c=[[]], d=[[5.0]])))
    mr.MagneticBearing(**amb(controller=dict(kind="state_space", a=[], b=[], c=[], d=[[5.0]])))


def test_linearisation_and_law_through_the_binding():
    b = mr.MagneticBearing(**amb())
    k, i0, g0 = 2.5e-6, 2.0, 5e-4
    ks, ki = b.linearization
    assert ks == pytest.approx(4 * k * i0**2 / g0**3, rel=1e-15)
    assert ki == pytest.approx(4 * k * i0 / g0**2, rel=1e-15)

    def law(x, i):
        ip, im = np.clip(i0 + i, 0, 4.0), np.clip(i0 - i, 0, 4.0)
        return k * (ip**2 / (g0 - x) ** 2 - im**2 / (g0 + x) ** 2)

    x, y, ix, iy = 1.2e-4, -0.7e-4, 0.4, -1.1
    f, dq, di = b.magnetic_force(x, y, ix, iy)
    assert f == pytest.approx([law(x, ix), law(y, iy)], rel=1e-14)
    h, hi = 1e-9, 1e-6
    # central differences: truncation O(h^2) and rounding eps |F| / h, both below 1e-7
    assert dq[0, 0] == pytest.approx((law(x + h, ix) - law(x - h, ix)) / (2 * h), rel=1e-7)
    assert dq[1, 1] == pytest.approx((law(y + h, iy) - law(y - h, iy)) / (2 * h), rel=1e-7)
    assert di[0, 0] == pytest.approx((law(x, ix + hi) - law(x, ix - hi)) / (2 * hi), rel=1e-7)
    assert di[1, 1] == pytest.approx((law(y, iy + hi) - law(y, iy - hi)) / (2 * hi), rel=1e-7)
    assert dq[0, 1] == dq[1, 0] == di[0, 1] == di[1, 0] == 0.0
    with pytest.raises(mr.ContactError):
        b.magnetic_force(5e-4, 0.0)
    # not the film interface
    with pytest.raises(mr.ModelError, match="magnetic_force"):
        b.force(0.0, 0.0)


def test_toml_round_trip(tmp_path):
    ss = dict(kind="state_space", a=[[0.0, 1.0], [-4.0, -0.5]], b=[[0.0], [1.0]], c=[[3.0, 1.0]])
    r = rotor(
        amb(0, sensor=dict(gain=2.0, filter_time_constant=5e-5, node=1), sampling_period=1e-4),
        amb(2, controller={**ss, "d": [[100.0]]}, delay=2e-5),
    )
    r.to_toml(tmp_path / "amb.toml")
    back = mr.Rotor.from_toml(tmp_path / "amb.toml")
    assert back == r
    assert back.bearings[1].controller.a == [[0.0, 1.0], [-4.0, -0.5]]


def test_the_time_loop_refuses_a_magnetic_bearing_by_name():
    r = rotor(amb(0), amb(2))
    with pytest.raises(mr.ModelError) as e:
        r.simulate(100.0, 0.01, 1e-4)
    assert e.value.field == "bearings[0].kind" and e.value.value == "magnetic"
    assert "magnetic bearing at node 0" in str(e.value)
    assert "time loop" in str(e.value) and "linear closed-loop analyses" in str(e.value)


def test_sensor_node_and_support_are_checked_against_the_rotor():
    with pytest.raises(mr.ModelError) as e:
        rotor(amb(0, sensor=dict(node=7)))
    assert e.value.field == "bearings[0].sensor.node"
    with pytest.raises(mr.ModelError) as e:
        rotor(amb(0, support=0))
    assert e.value.field == "bearings[0].support"


# --- the checks name the field: hypothesis over random bad values -----------------------------

nonfinite = st.sampled_from([math.nan, math.inf, -math.inf])
not_positive = st.one_of(st.floats(max_value=0.0, allow_nan=False), nonfinite)


def _set(d: dict, path: str, value):
    *head, last = path.split(".")
    for p in head:
        d = d[p]
    d[last] = value


BAD = {
    "air_gap": not_positive,
    "force_constant": not_positive,
    "current_limit": not_positive,
    # i0 outside (0, current_limit = 4)
    "bias_current": st.one_of(
        st.floats(max_value=0.0, allow_nan=False), st.floats(min_value=4.0), nonfinite
    ),
    "sensor.gain": st.one_of(st.just(0.0), nonfinite),
    "sensor.filter_time_constant": not_positive,
    "controller.kp": nonfinite,
    "controller.ki": nonfinite,
    "controller.kd": nonfinite,
    "controller.derivative_time_constant": not_positive,
    "sampling_period": not_positive,
    "delay": st.one_of(st.floats(max_value=-1e-300, allow_nan=False), nonfinite),
}


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(sorted(BAD)).flatmap(lambda f: st.tuples(st.just(f), BAD[f])))
def test_a_bad_field_is_named(case):
    field, value = case
    d = amb()
    d["sensor"] = {}
    _set(d, field, value)
    with pytest.raises(mr.ModelError) as e:
        mr.MagneticBearing(**d)
    assert e.value.field == field, (field, value, str(e.value))


@st.composite
def bad_state_space(draw):
    """A state-space controller of 1..4 states with one matrix of a wrong shape or with a
    non-finite entry, and the name of that matrix."""
    n = draw(st.integers(1, 4))
    good = {
        "a": [[0.5] * n for _ in range(n)],
        "b": [[1.0] for _ in range(n)],
        "c": [[1.0] * n],
        "d": [[1.0]],
    }
    name = draw(st.sampled_from("abcd"))
    right = {"a": (n, n), "b": (n, 1), "c": (1, n), "d": (1, 1)}[name]
    if draw(st.booleans()):
        # a square a of another size is valid by itself and makes b wrong instead
        shape = draw(
            st.tuples(st.integers(0, 5), st.integers(0, 5)).filter(
                lambda s: s != right and not (name == "a" and s[0] == s[1])
            )
        )
        good[name] = [[1.0] * shape[1] for _ in range(shape[0])]
    else:
        i, j = draw(st.integers(0, right[0] - 1)), draw(st.integers(0, right[1] - 1))
        good[name][i][j] = draw(nonfinite)
    return good, name


@settings(max_examples=80, deadline=None)
@given(bad_state_space())
def test_a_bad_state_space_controller_is_named(case):
    ss, name = case
    with pytest.raises(mr.ModelError) as e:
        mr.MagneticBearing(**amb(controller={"kind": "state_space", **ss}))
    field = e.value.field
    # the matrix itself (a shape) or one of its entries (controller.a[0][1]); an a that is not
    # square and has no row of length n is named, a of 0 rows makes b wrong for 0 states
    assert field.startswith("controller."), str(e.value)
    matrix = field.removeprefix("controller.")[0]
    assert matrix == name or (name == "a" and matrix == "b"), (name, str(e.value))
    assert "must be" in e.value.reason
