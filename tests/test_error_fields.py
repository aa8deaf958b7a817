"""Errors raised by real failing calls carry their structured fields, and pickle with them; the
core's typed results are frozen and pickle with their fields."""

import ast
import pickle
import types
from pathlib import Path

import numpy as np
import pytest
from rotors import CLEARANCE, rigid_rotor

import mrrotor as mr
from mrrotor import _core, errors


def _same(a, b) -> bool:
    if isinstance(a, float) and np.isnan(a):
        return isinstance(b, float) and np.isnan(b)
    if isinstance(a, list | tuple | np.ndarray):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def _round_trip(e: errors.MrrotorError) -> errors.MrrotorError:
    e2 = pickle.loads(pickle.dumps(e))
    assert type(e2) is type(e)
    assert str(e2) == str(e)
    assert e2.fields.keys() == e.fields.keys()
    for k, v in e.fields.items():
        assert _same(v, getattr(e2, k)), k
    return e2


def _raised(call, cls):
    with pytest.raises(cls) as info:
        call()
    assert type(info.value) is cls, type(info.value)
    return info.value


def _short():
    return mr.ShortBearing(node=0, radius=0.01, length=0.01, clearance=1e-4, viscosity=0.1)


def test_model_error_from_a_bad_model():
    r = mr.examples.overhung_rotor()
    r.shafts[0].element_lengths[3] = float("nan")  # in place: no pydantic validation
    e = _raised(r.matrices, errors.ModelError)
    assert e.field == "shafts[0].element_lengths[3]" and e.value == "nan"
    _round_trip(e)


def test_model_error_for_bad_arguments_of_the_binding():
    b = _short()
    x = np.zeros(3)
    e = _raised(
        lambda: _core.bearing_eval(b._data(), x, x, x, np.zeros(2), x, False), errors.ModelError
    )
    assert e.field == "x" and "same length" in e.reason
    e = _raised(lambda: _core.validate("no_such_kind", {}), errors.ModelError)
    assert e.field == "kind" and isinstance(e, ValueError)
    _round_trip(e)


def test_state_and_contact_errors_from_a_bearing():
    b = _short()
    e = _raised(lambda: b.force(np.nan, 0.0, 0.0, 0.0, 100.0), errors.StateError)
    assert np.isnan(e.x) and e.bearing == "short bearing at node 0"
    _round_trip(e)
    e = _raised(lambda: b.force([0.0, 2e-4], 0.0, 0.0, 0.0, 100.0), errors.ContactError)
    assert e.index == 1 and e.eccentricity_ratio == 2.0
    _round_trip(e)


def test_convergence_error_of_the_equilibrium_names_its_solver():
    r = mr.examples.misaligned_rotor()
    e = _raised(lambda: r.static_equilibrium(0.0), errors.ConvergenceError)
    assert e.solver == "equilibrium"
    assert "film at rest carries no load" in e.reason
    assert e.parameter == 0.0
    assert str(e) == f"no convergence: {e.reason}"
    _round_trip(e)


def test_shooting_error_carries_the_last_iterate():
    r = rigid_rotor(unbalance=1e-6)
    bad = np.zeros(2 * r.n_dof)
    bad[r.dof(0, "x")] = 0.9 * CLEARANCE
    e = _raised(lambda: mr.periodic_orbit(r, 400.0, initial=bad, max_iter=1), errors.ShootingError)
    assert e.solver == "shooting" and isinstance(e, mr.ConvergenceError)
    assert e.iterations <= 1 and e.residual > 0 and e.period > 0
    assert len(e.state) == 2 * r.n_dof
    assert e.parameter is None
    _round_trip(e)


def test_simulation_contact_error_before_the_first_step():
    r = mr.examples.misaligned_rotor()
    start = r.simulate(300.0, 1e-3, 1e-5, nodes=[0])
    q = start.final_q.values.copy()
    q[r.dof(0, "x")] = 2 * 0.42e-3  # outside the clearance
    bad = start.copy()
    bad["final_q"] = ("dof", q)
    e = _raised(lambda: r.simulate(300.0, 1e-3, 1e-5, initial=bad), errors.SimulationContactError)
    assert e.kind == "contact" and e.bearing_index == 0 and e.eccentricity_ratio > 1
    _round_trip(e)


def test_newton_convergence_error_of_a_time_step():
    r = mr.examples.mr_rotor()
    for b in r.bearings:  # pulled to the wall by the magnetic force
        b.current, b.permeability = 1.0, 4e-7 * np.pi
    w = 800 * 2 * np.pi / 60
    e = _raised(
        lambda: r.simulate(w, 0.5, 2 * np.pi / w / 64, nodes=[4], tolerance=1e-14, max_halvings=0),
        errors.NewtonConvergenceError,
    )
    assert e.kind == "convergence" and e.solver == "time_step" and 0 < e.time < 0.5
    assert isinstance(e, mr.ConvergenceError) and e.result is not None
    e2 = _round_trip(e)
    assert e2.result is not None


def test_divergence_error_of_a_negatively_damped_rotor():
    r = mr.examples.overhung_rotor()
    for b in r.bearings:
        b.cxx = b.cyy = -5e3
    e = _raised(lambda: r.simulate(100.0, 1.0, 1e-4, nodes=[0]), errors.DivergenceError)
    assert e.kind == "divergence" and e.bearing is None and "diverged" in e.reason
    _round_trip(e)


def test_ross_import_error_pickles():
    from mrrotor.model.ross import RossImportError

    e = RossImportError("a.json: not a model", field="a.json", value="", reason="not a model")
    _round_trip(e)


def test_internal_error_is_a_mrrotor_error():
    e = errors.InternalError("internal error: x", reason="x")
    assert isinstance(e, mr.MrrotorError) and isinstance(e, RuntimeError)
    assert mr.InternalError is errors.InternalError
    _round_trip(e)


def test_mrrotor_error_is_exported():
    assert mr.MrrotorError is errors.MrrotorError
    assert "MrrotorError" in mr.__all__
    for name in errors.__all__:
        cls = getattr(errors, name)
        if issubclass(cls, Exception) and not issubclass(cls, Warning):
            assert issubclass(cls, mr.MrrotorError), name


# ---------------------------------------------------------------------------------------------
# typed results


def test_matrices_are_typed_and_pickle():
    core = mr.examples.overhung_rotor()._core()
    m = core.matrices()
    assert isinstance(m, _core.Matrices)
    n = core.n_dof
    assert m.M.shape == (n, n) and m.W.shape == (n,)
    with pytest.raises(AttributeError):
        m.M = None  # frozen
    m2 = pickle.loads(pickle.dumps(m))
    for k in "MCGKW":
        np.testing.assert_array_equal(getattr(m2, k), getattr(m, k))
    coo = core.matrices_coo()
    assert coo.n_dof == n
    v, r, c = coo.K
    dense = np.zeros((n, n))
    np.add.at(dense, (r, c), v)
    np.testing.assert_array_equal(dense, m.K)


def test_orbit_is_typed_and_pickles():
    r = rigid_rotor(unbalance=1e-6)
    o = _core.periodic_orbit(r._data(), 400.0, 1, 64)
    assert isinstance(o, _core.Orbit)
    assert o.states.shape[0] == o.time.shape[0] == 65
    assert o.x0.dtype == np.float64 and isinstance(o.stable, bool)
    o2 = pickle.loads(pickle.dumps(o))
    np.testing.assert_array_equal(o2.monodromy, o.monodromy)
    assert o2.critical == o.critical and o2.period == o.period


def test_continuation_crosses_the_boundary_typed_and_pickles():
    """The core's continuation result: typed classes (no dicts), picklable, and what
    mr.continuation builds its Datasets and special points from."""
    r = rigid_rotor()
    res = mr.continuation(r, "speed", 150.0, 1500.0, node=1, max_branches=2, progress=False)
    assert res.special_points, "the rigid rotor's whirl onset is a Hopf point in the range"
    hopf = res.special_points[0]
    assert isinstance(hopf.mode, mr.analysis.continuation.CriticalMode)
    assert hopf.mode["whirl"] == hopf.mode.whirl == hopf.whirl
    opts = {"max_branches": 1, "max_points": 20}
    out = _core.continuation(r._data(), "speed", 150.0, 400.0, opts)
    assert isinstance(out, _core.ContinuationRun)
    b = out.branches[0]
    assert isinstance(b, _core.ContinuationBranch) and b.kind == "equilibrium"
    n = b.parameter.shape[0]
    assert n > 1 and len(b.stable) == n and b.state.shape[0] == n
    assert b.spectrum_re.shape == b.resolved.shape and b.resolved.dtype == bool
    back = pickle.loads(pickle.dumps(out))
    np.testing.assert_array_equal(back.branches[0].parameter, b.parameter)
    assert back.interrupted == out.interrupted and back.branches[0].end == b.end


def test_run_stats_are_typed():
    r = rigid_rotor(unbalance=1e-6)
    dt = 2 * np.pi / 400.0 / 64
    ds = r.simulate(400.0, 128 * dt, dt)
    assert ds.attrs["stats_steps"] >= 128 and "stats_factorizations" in ds.attrs
    run = r._core().simulate({"kind": "constant", "speed": 400.0}, {"dt": dt, "duration": 16 * dt})
    assert isinstance(run.stats, _core.StepStats) and run.stats.steps >= 16
    assert isinstance(_core.table_cache_stats(), _core.TableCacheStats)


def _stub_fields() -> dict[str, tuple[list[str], list[str]]]:
    """Per class of ``_core.pyi`` that declares ``Final`` fields: (the fields, the parameters of
    its ``__new__``), in the stub's order."""
    stub = Path(__file__).resolve().parents[1] / "python" / "mrrotor" / "_core.pyi"
    out = {}
    for cls in ast.parse(stub.read_text()).body:
        if not isinstance(cls, ast.ClassDef):
            continue
        fields = [
            s.target.id
            for s in cls.body
            if isinstance(s, ast.AnnAssign)
            and isinstance(s.target, ast.Name)
            and ast.unparse(s.annotation).startswith("Final[")
        ]
        new = [s for s in cls.body if isinstance(s, ast.FunctionDef) and s.name == "__new__"]
        if fields:
            out[cls.name] = (fields, [a.arg for a in new[0].args.args[1:]] if new else [])
    return out


def test_stub_declares_every_result_field():
    """The stub's read-only fields of a result class are its runtime fields, in the order of its
    constructor (stubtest checks the constructor against the binding, not the fields)."""
    classes = _stub_fields()
    assert {"Run", "Orbit", "ContinuationBranch", "Spectrum"} <= set(classes)
    for name, (fields, new) in classes.items():
        runtime = getattr(_core, name)
        members = {
            k
            for k, v in vars(runtime).items()
            if isinstance(v, types.MemberDescriptorType | types.GetSetDescriptorType)
            and not k.startswith("__")
        }
        assert set(fields) == members, name
        assert fields == new, name
