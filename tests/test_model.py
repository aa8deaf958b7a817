"""Model classes: validation (every invalid field named with its value), DOF numbering, TOML."""

import math

import hypothesis.strategies as st
import numpy as np
import pytest
from hypothesis import given, settings

import mrrotor as mr

STEEL = mr.Material(density=7800.0, youngs_modulus=206.7e9, poisson_ratio=0.3)


def simple_rotor(steel, **kw):
    shaft = mr.Shaft(element_lengths=[0.1] * 10, outer_diameters=0.05, material=steel)
    args = dict(
        shafts=[shaft],
        disks=[mr.Disk(node=5, mass=20.0, polar_inertia=0.2, diametral_inertia=0.1)],
        bearings=[
            mr.LinearBearing(node=0, kxx=1e7, kyy=1e7),
            mr.LinearBearing(node=10, kxx=1e7, kyy=1e7),
        ],
    )
    args.update(kw)
    return mr.Rotor(**args)


@pytest.mark.parametrize(
    "field,value",
    [
        ("density", 0.0),
        ("density", -1.0),
        ("youngs_modulus", float("nan")),
        ("poisson_ratio", 0.5),
        ("poisson_ratio", -1.5),
    ],
)
def test_material_rejects(field, value):
    kw = dict(density=7800.0, youngs_modulus=2e11, poisson_ratio=0.3)
    kw[field] = value
    with pytest.raises(ValueError, match=field) as e:
        mr.Material(**kw)
    assert str(value) in str(e.value)


@pytest.mark.parametrize(
    "kw,field",
    [
        (dict(element_lengths=[0.1, -0.2]), "element_lengths"),
        (dict(element_lengths=[]), "element_lengths"),
        (dict(outer_diameters=0.0), "outer_diameters"),
        (dict(outer_diameters=[0.05, 0.05, 0.05]), "outer_diameters"),
        (dict(inner_diameters=0.06), "inner_diameters"),
        (dict(inner_diameters=-0.01), "inner_diameters"),
    ],
)
def test_shaft_rejects(steel, kw, field):
    args = dict(element_lengths=[0.1, 0.2], outer_diameters=0.05, material=steel)
    args.update(kw)
    with pytest.raises(ValueError, match=field):
        mr.Shaft(**args)


def test_rotor_rejects_missing_node(steel):
    with pytest.raises(ValueError, match=r"disks\[0\]\.node = 11"):
        simple_rotor(steel, disks=[mr.Disk(node=11, mass=1.0)])
    with pytest.raises(ValueError, match=r"bearings\[1\]\.node = 12"):
        simple_rotor(steel, bearings=[mr.LinearBearing(node=0), mr.LinearBearing(node=12)])


def test_rotor_rejects_coupling_count(steel):
    s = mr.Shaft(element_lengths=[0.1], outer_diameters=0.05, material=steel)
    with pytest.raises(ValueError, match="couplings"):
        mr.Rotor(shafts=[s, s])


def test_assignment_is_validated(steel):
    r = simple_rotor(steel)
    with pytest.raises(ValueError, match="damping_beta"):
        r.damping_beta = -1.0
    with pytest.raises(ValueError, match="clearance"):
        mr.ShortBearing(node=0, radius=0.01, length=0.01, clearance=0.0, viscosity=0.1)


def test_short_bearing_warns_outside_short_range():
    with pytest.warns(mr.ModelWarning, match="L/D"):
        mr.ShortBearing(node=0, radius=0.01, length=0.03, clearance=1e-4, viscosity=0.1)


def test_mr_saturating_law_needs_saturation():
    with pytest.raises(ValueError, match="yield_saturation"):
        mr.MRBearing(
            node=0, radius=0.03, length=0.02, clearance=1e-5, viscosity=0.1, yield_law="saturating"
        )


def test_dof_numbering_with_coupling(steel):
    s1 = mr.Shaft(element_lengths=[0.1] * 3, outer_diameters=0.02, material=steel)
    s2 = mr.Shaft(element_lengths=[0.1] * 2, outer_diameters=0.02, material=steel)
    r = mr.Rotor(shafts=[s1, s2], couplings=[mr.RigidCoupling()])
    assert r.n_nodes == 7
    assert r.n_dof == 4 * 6
    assert r.dof(3, "x") == r.dof(4, "x") == 12
    assert r.dof(6, "ry") == 23
    # the Python numbering (no assembly needed) is the core's
    assert r._node_dof() == list(r._core().node_dof)
    np.testing.assert_allclose(r.node_positions, [0, 0.1, 0.2, 0.3, 0.3, 0.4, 0.5])
    with pytest.raises(ValueError, match="direction"):
        r.dof(0, "z")
    with pytest.raises(ValueError, match="node = 7"):
        r.dof(7, "x")


def test_toml_round_trip(tmp_path, steel):
    r = simple_rotor(
        steel,
        bearings=[
            mr.LinearBearing(node=0, kxx=1e7, kyy=2e7, cxy=3.5),
            mr.ShortBearing(node=10, radius=0.02, length=0.01, clearance=1e-4, viscosity=0.03),
            mr.MRBearing(
                node=4,
                radius=0.03,
                length=0.02,
                clearance=1e-5,
                viscosity=0.09,
                current=0.7,
                yield_coefficient=1e-10,
                yield_law="saturating",
                yield_saturation=5e4,
            ),
        ],
        damping_beta=2.5e-4,
        gravity=9.81,
    )
    p = tmp_path / "m.toml"
    r.to_toml(p)
    r2 = mr.Rotor.from_toml(p)
    assert r2 == r
    assert r2.model_dump() == r.model_dump()


@pytest.mark.parametrize("name", mr.examples.NAMES)
def test_examples_load_and_round_trip(tmp_path, name):
    r = mr.examples.load(name)
    p = tmp_path / "e.toml"
    r.to_toml(p)
    assert mr.Rotor.from_toml(p) == r


def test_toml_errors(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("shafts = [")
    with pytest.raises(ValueError, match="TOML"):
        mr.Rotor.from_toml(p)
    p.write_text("format = 99\n")
    with pytest.raises(ValueError, match="format"):
        mr.Rotor.from_toml(p)


positive = st.floats(min_value=1e-6, max_value=1e3, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    lengths=st.lists(positive, min_size=1, max_size=6),
    d=st.floats(min_value=1e-3, max_value=1.0),
    ratio=st.floats(min_value=0.0, max_value=0.99),
)
def test_valid_shafts_accepted(lengths, d, ratio):
    s = mr.Shaft(
        element_lengths=lengths, outer_diameters=d, inner_diameters=d * ratio, material=STEEL
    )
    assert math.isclose(s.length, sum(lengths))


@settings(max_examples=60, deadline=None)
@given(bad=st.one_of(st.floats(max_value=0.0), st.just(float("inf")), st.just(float("nan"))))
def test_invalid_lengths_rejected_with_value(bad):
    with pytest.raises(ValueError, match="element_lengths") as e:
        mr.Shaft(element_lengths=[0.1, bad], outer_diameters=0.05, material=STEEL)
    assert "input_value" in str(e.value)
