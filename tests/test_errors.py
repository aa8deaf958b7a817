"""The error classes across the boundary: the core raises mrrotor.errors classes with their
fields; every public error pickles with its fields; simulate attaches the partial result."""

import pickle
import warnings

import numpy as np
import pytest

import mrrotor as mr
from mrrotor import errors

STEEL = mr.Material(density=7800.0, youngs_modulus=2.0e11, poisson_ratio=0.3)


def test_import_star_and_one_definition():
    ns: dict = {}
    exec("from mrrotor import *", ns)
    for name in mr.__all__:
        assert name in ns, name
    # the binding creates no exception classes of its own: the core raises these
    assert not any(
        isinstance(v, type) and issubclass(v, BaseException) for v in vars(mr._core).values()
    )
    assert mr.ModelError is errors.ModelError
    assert mr.model.ModelWarning is errors.ModelWarning


ERRORS = [
    (errors.ModelError, dict(field="shafts[0].element_lengths[0]", value="nan", reason="r")),
    (errors.StateError, dict(bearing="b", x=1e-5, y=2e-5, vx=0.1, vy=-0.2, reason="r", index=3)),
    (errors.ContactError, dict(bearing="b", x=1e-5, eccentricity_ratio=1.01, reason="r")),
    (errors.ConvergenceError, dict(reason="r")),
    (
        errors.ConvergenceError,
        dict(
            solver="continuation_corrector",
            reason="r",
            iterations=7,
            residual=1e-3,
            parameter=250.0,
            state=[1.0, 2.0],
        ),
    ),
    (
        errors.ShootingError,
        dict(solver="shooting", reason="r", iterations=2, residual=0.5, period=0.01, state=[0.0]),
    ),
    (errors.InternalError, dict(reason="r")),
    (errors.SimulationError, dict(time=0.5, kind="other", reason="r")),
    (
        errors.SimulationContactError,
        dict(time=0.5, kind="contact", bearing="b", bearing_index=1, state=(1.0, 2.0, 3.0, 4.0)),
    ),
    (errors.NewtonConvergenceError, dict(time=0.5, kind="convergence", eccentricity_ratio=0.9)),
    (errors.DivergenceError, dict(time=0.5, kind="divergence")),
    (errors.InvalidStateError, dict(time=0.5, kind="invalid_state", x=np.nan)),
]


@pytest.mark.parametrize(
    "cls,fields", ERRORS, ids=[f"{c.__name__}-{i}" for i, (c, _) in enumerate(ERRORS)]
)
def test_every_error_pickles_with_its_fields(cls, fields):
    e = cls("message text", **fields)
    if isinstance(e, errors.SimulationError):
        e.result = {"partial": [1, 2, 3]}
    e2 = pickle.loads(pickle.dumps(e))
    assert type(e2) is cls
    assert str(e2) == "message text"
    for k, v in fields.items():
        got = getattr(e2, k)
        assert got == v or (isinstance(v, float) and np.isnan(v) and np.isnan(got)), k
    assert e2.fields.keys() == e.fields.keys()
    if isinstance(e, errors.SimulationError):
        assert e2.result == {"partial": [1, 2, 3]} and e2.partial is e2.result


def test_core_model_error_carries_its_fields():
    r = mr.examples.overhung_rotor()
    r.shafts[0].element_lengths[3] = float("nan")  # in place: no pydantic validation
    with pytest.raises(mr.ModelError) as e:
        r.matrices()
    assert str(e.value) == "shafts[0].element_lengths[3] = nan: must be finite and > 0"
    assert (e.value.field, e.value.value, e.value.reason) == (
        "shafts[0].element_lengths[3]",
        "nan",
        "must be finite and > 0",
    )
    e2 = pickle.loads(pickle.dumps(e.value))
    assert e2.field == e.value.field


def test_bearing_state_errors_carry_the_state():
    b = mr.ShortBearing(node=0, radius=0.01, length=0.01, clearance=1e-4, viscosity=0.1)
    with pytest.raises(mr.ContactError) as e:
        b.force([0.0, 2e-4], 0.0, 0.0, 0.0, 100.0)
    assert e.value.index == 1 and e.value.x == 2e-4 and e.value.eccentricity_ratio == 2.0
    assert e.value.bearing == "short bearing at node 0"
    with pytest.raises(mr.StateError) as e:
        b.jacobian(0.0, 0.0, np.nan, 0.0, 100.0)
    assert np.isnan(e.value.vx) and not isinstance(e.value, mr.ContactError)


def mr_rotor_pulled_to_the_wall():
    r = mr.examples.mr_rotor()
    for b in r.bearings:
        b.current, b.permeability = 1.0, 4e-7 * np.pi
    return r


def test_simulation_failure_is_typed_with_fields_and_partial_result():
    r = mr_rotor_pulled_to_the_wall()
    w = 800 * 2 * np.pi / 60
    with pytest.raises(mr.SimulationError) as e:
        r.simulate(w, 2.0, 2 * np.pi / w / 256, nodes=[4])
    err = e.value
    assert isinstance(err, mr.SimulationContactError | mr.NewtonConvergenceError), type(err)
    assert err.kind in ("contact", "convergence")
    assert 0 < err.time < 2.0
    assert err.bearing in ("MR bearing at node 0", "MR bearing at node 4")
    assert err.bearing_index == (0 if err.bearing.endswith("node 0") else 1)
    x, y, vx, vy = err.state
    assert err.eccentricity_ratio == pytest.approx(np.hypot(x, y) / 1e-5, rel=1e-12)
    assert err.eccentricity_ratio > 0.9
    assert err.result.time.values[-1] <= err.time
    if isinstance(err, mr.ContactError):
        assert (err.x, err.y) == (x, y)
    e2 = pickle.loads(pickle.dumps(err))
    assert type(e2) is type(err) and e2.state == err.state and e2.result is not None


def test_error_before_the_first_step_raises_without_a_result():
    r = mr.examples.misaligned_rotor()
    start = r.simulate(300.0, 1e-3, 1e-5, nodes=[0])
    q = start.final_q.values.copy()
    q[r.dof(0, "x")] = 2 * 0.42e-3  # outside the clearance: rejected at the start
    bad = start.copy()
    bad["final_q"] = ("dof", q)
    with pytest.raises(mr.SimulationContactError) as e:
        r.simulate(300.0, 1e-3, 1e-5, initial=bad)
    assert e.value.result is None
    assert e.value.bearing == "short bearing at node 0" and e.value.bearing_index == 0


def test_callback_exception_propagates_as_itself():
    r = mr.examples.overhung_rotor()

    class Stop(Exception):
        pass

    def cb(t):
        raise Stop(f"stopped at {t}")

    with pytest.raises(Stop, match="stopped at"):
        r.simulate(100.0, 1.0, 1e-4, nodes=[4], callback=cb)


def test_model_warning_is_a_warning_not_an_error():
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        mr.ShortBearing(node=0, radius=0.01, length=0.03, clearance=1e-4, viscosity=0.1)
    assert any(issubclass(x.category, mr.ModelWarning) and "L/D = 1.5" in str(x.message) for x in w)


def test_missing_extra_names_it():
    from mrrotor._extras import require

    with pytest.raises(ImportError, match=r"pip install 'mrrotor\[sweep\]'"):
        require("no_such_module_for_mrrotor", "sweep")


def test_bearing_equilibrium_at_rest_says_why():
    b = mr.ShortBearing(node=0, radius=0.01, length=0.01, clearance=1e-4, viscosity=0.1)
    with pytest.raises(mr.ModelError, match="film at rest carries no load") as e:
        b.equilibrium(load=10.0, speed=0.0)
    assert e.value.field == "speed"
    x, y = b.equilibrium(load=10.0, speed=300.0)
    np.testing.assert_allclose(b.force(x, y, 0, 0, 300.0), [0.0, 10.0], atol=1e-9)
