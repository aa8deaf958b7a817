"""Model classes: validation (every invalid field named with its value), DOF numbering, TOML."""

import math

import hypothesis.strategies as st
import numpy as np
import pytest
from hypothesis import given, settings

import mrrotor as mr

STEEL = mr.Material(density=7800.0, youngs_modulus=206.7e9, poisson_ratio=0.3)
FILM = dict(radius=0.02, length=0.01, clearance=1e-4, viscosity=0.1)
"""A short bearing's film (give its node)."""
MR_FILM = dict(node=0, radius=0.03, length=0.02, clearance=1e-5, viscosity=0.1)
"""An MR bearing's journal and Newtonian film."""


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
        mr.MRBearing(**MR_FILM, yield_law="saturating")


def test_dof_numbering_with_coupling(steel):
    s1 = mr.Shaft(element_lengths=[0.1] * 3, outer_diameters=0.02, material=steel)
    s2 = mr.Shaft(element_lengths=[0.1] * 2, outer_diameters=0.02, material=steel)
    r = mr.Rotor(shafts=[s1, s2], couplings=[mr.RigidCoupling()])
    assert r.n_nodes == 7
    assert r.n_dof == 4 * 6
    assert r.dof(3, "x") == r.dof(4, "x") == 12
    assert r.dof(6, "ry") == 23
    # the numbering is the core's (one computation, no Python copy)
    assert r._node_dof() == list(r._core().node_dof) == [0, 4, 8, 12, 12, 16, 20]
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
    with pytest.raises(mr.ModelError, match=r"element_lengths\[1\]") as e:
        mr.Shaft(element_lengths=[0.1, bad], outer_diameters=0.05, material=STEEL)
    assert e.value.field == "element_lengths[1]"
    assert e.value.value == repr(bad)


# -- the core owns validation: messages, paths, cross-field rules -----------------------------


def test_nan_written_in_place_reaches_the_core(steel):
    r = simple_rotor(steel)
    r.shafts[0].element_lengths[0] = float("nan")
    with pytest.raises(mr.ModelError) as e:
        r.matrices()
    assert str(e.value) == "shafts[0].element_lengths[0] = nan: must be finite and > 0"
    with pytest.raises(mr.ModelError, match=r"shafts\[0\]\.element_lengths\[0\] = nan"):
        r.simulate(100.0, 0.01, 1e-4)


def test_type_error_in_place_names_its_path(steel):
    r = simple_rotor(steel)
    r.shafts[0].element_lengths[2] = "abc"
    with pytest.raises(mr.ModelError) as e:
        r.n_dof  # noqa: B018 (the property asks the core)
    assert e.value.field == "shafts[0].element_lengths[2]"
    assert str(e.value).startswith("shafts[0].element_lengths[2] = 'abc': ")


def test_construction_and_assignment_raise_the_core_message(steel):
    with pytest.raises(mr.ModelError) as e:
        mr.Shaft(element_lengths=[0.1, float("nan")], outer_diameters=0.05, material=steel)
    assert str(e.value) == "element_lengths[1] = nan: must be finite and > 0"
    r = simple_rotor(steel)
    with pytest.raises(mr.ModelError, match=r"^damping_beta = -1.0: must be finite and >= 0"):
        r.damping_beta = -1.0
    assert r.damping_beta == 0.0  # a refused assignment leaves the model unchanged
    # nested dicts: the path goes through the rotor
    with pytest.raises(mr.ModelError) as e:
        mr.Rotor(
            shafts=[dict(element_lengths=[0.1], outer_diameters=-1.0, material=steel.model_dump())]
        )
    assert e.value.field == "shafts[0].outer_diameters"
    with pytest.raises(mr.ModelError, match=r"^density = 'heavy': "):
        mr.Material(density="heavy", youngs_modulus=2e11, poisson_ratio=0.3)


@pytest.mark.parametrize(
    "build,field",
    [
        (lambda s: simple_rotor(s, disks=[mr.Disk(node=11, mass=1.0)]), "disks[0].node"),
        (
            lambda s: mr.Rotor(
                shafts=[mr.Shaft(element_lengths=[0.1], outer_diameters=0.05, material=s)] * 2
            ),
            "couplings",
        ),
        (
            lambda s: mr.Shaft(
                element_lengths=[0.1, 0.1],
                outer_diameters=0.05,
                inner_diameters=[0, 0.05],
                material=s,
            ),
            "inner_diameters[1]",
        ),
        (
            lambda s: mr.ShortBearing(
                node=0, radius=0.01, length=0.01, clearance=0.01, viscosity=1
            ),
            "clearance",
        ),
        (
            lambda s: simple_rotor(
                s,
                bearings=[
                    mr.ShortBearing(node=3, **FILM),
                    mr.MRBearing(node=3, radius=0.02, length=0.01, clearance=1e-5, viscosity=0.1),
                ],
            ),
            "bearings[1].node",
        ),
        (
            lambda s: mr.Rotor(
                shafts=[mr.Shaft(element_lengths=[0.1] * 2, outer_diameters=0.05, material=s)] * 2,
                couplings=[mr.RigidCoupling()],
                bearings=[
                    mr.ShortBearing(node=2, **FILM),
                    mr.ShortBearing(node=3, **FILM),
                ],
            ),
            "bearings[1].node",
        ),
        (
            lambda s: mr.MRBearing(**MR_FILM, yield_law="power", yield_exponent=-1.0),
            "yield_exponent",
        ),
        (
            lambda s: mr.MRBearing(**MR_FILM, plastic_viscosity_ratio=0.5),
            "plastic_viscosity_ratio",
        ),
        (
            lambda s: mr.Shaft(element_lengths=[0.1], outer_diameters=1e-90, material=s),
            "element 0",
        ),
        (
            lambda s: mr.Shaft(
                element_lengths=[0.1],
                outer_diameters=0.05,
                material=mr.Material(density=1e-300, youngs_modulus=2e11, poisson_ratio=0.3),
            ),
            "element 0",
        ),
    ],
)
def test_cross_field_and_derived_checks(steel, build, field):
    with pytest.raises(mr.ModelError) as e:
        build(steel)
    assert e.value.field == field, str(e.value)


def test_flange_nodes_share_dofs_message(steel):
    s = mr.Shaft(element_lengths=[0.1] * 2, outer_diameters=0.05, material=steel)
    with pytest.raises(mr.ModelError, match="other flange node of the same rigid coupling"):
        mr.Rotor(
            shafts=[s, s],
            couplings=[mr.RigidCoupling()],
            bearings=[mr.ShortBearing(node=2, **FILM), mr.ShortBearing(node=3, **FILM)],
        )


@pytest.mark.parametrize("bad", [2.5, 2.7, "2", True])
def test_float_node_indices_are_refused(steel, bad):
    with pytest.raises(mr.ModelError):
        mr.Disk(node=bad, mass=1.0)
    r = simple_rotor(steel)
    with pytest.raises(mr.ModelError, match="node"):
        r.dof(bad, "x")
    with pytest.raises(mr.ModelError, match=r"nodes\[0\]"):
        r.simulate(100.0, 0.01, 1e-4, nodes=[bad])


@pytest.mark.parametrize("bad", [-1, 1.5, True])
def test_negative_or_fractional_indices_name_the_field(bad):
    """A negative node or support index is refused by the model (not counted from the end, not
    passed on to the core as an unsigned integer)."""
    film = dict(radius=0.02, length=0.01, clearance=1e-4, viscosity=0.05)
    with pytest.raises(mr.ModelError, match="node = ") as e:
        mr.ShortBearing(node=bad, **film)
    assert e.value.field == "node"
    for make in (mr.ShortBearing, mr.MRBearing, mr.FiniteBearing, mr.SqueezeFilmDamper):
        with pytest.raises(mr.ModelError, match="support = ") as e:
            make(node=0, support=bad, **film)
        assert e.value.field == "support"
    with pytest.raises(mr.ModelError, match="support = "):
        mr.LinearBearing(node=0, kxx=1e6, support=bad)


def test_tiny_diameter_or_density_is_a_model_error_not_a_numpy_error(steel):
    with pytest.raises(mr.ModelError, match="representable"):
        simple_rotor(
            steel,
            shafts=[mr.Shaft(element_lengths=[0.1] * 10, outer_diameters=1e-80, material=steel)],
        ).modal()


# -- plausibility warnings ---------------------------------------------------------------------


def _warned(build) -> list[str]:
    import warnings

    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        build()
    return [str(x.message) for x in w if issubclass(x.category, mr.ModelWarning)]


def test_modulus_in_gpa_warns_and_equilibrium_still_converges():
    r = mr.examples.misaligned_rotor()
    data = r.model_dump()
    for s in data["shafts"]:
        s["material"]["youngs_modulus"] = 206.7  # GPa written as Pa
    msgs = _warned(lambda: mr.Rotor.model_validate(data))
    assert any("E I" in m and "in Pa?" in m for m in msgs), msgs
    soft = mr.Rotor.model_validate(data)
    eq = soft.static_equilibrium(300.0)
    assert np.all(eq.eccentricity_ratio.values < 1)
    assert np.abs(eq.y.values).max() > 1.0  # the shaft sags by metres: it converged anyway


@pytest.mark.parametrize(
    "material,d,length,what",
    [
        (dict(density=7.8, youngs_modulus=206.7e9), 0.05, 0.1, "mass per length"),
        (dict(density=7800.0, youngs_modulus=206700.0), 0.05, 0.1, "E I"),  # MPa
        (dict(density=7800.0, youngs_modulus=206.7e9), 50.0, 100.0, "mm?"),
    ],
)
def test_units_slips_warn(material, d, length, what):
    m = mr.Material(poisson_ratio=0.3, **material)
    msgs = _warned(lambda: mr.Shaft(element_lengths=[length], outer_diameters=d, material=m))
    assert any(what in x for x in msgs), msgs


def _warned_at(build) -> list[tuple[str, str]]:
    import warnings

    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        build()
    return [(str(x.message), x.filename) for x in w if issubclass(x.category, mr.ModelWarning)]


def test_a_units_slip_warns_once_per_construction_at_the_callers_line():
    gpa = mr.Material(density=7800.0, youngs_modulus=206.7, poisson_ratio=0.3)
    shaft = dict(element_lengths=[0.1] * 6, outer_diameters=0.04, material=gpa)
    msgs = _warned_at(lambda: mr.Shaft(**shaft))
    assert [m for m, _ in msgs] == [msgs[0][0]] and msgs[0][0].startswith("shaft: elements 0-5")
    assert msgs[0][1] == __file__  # the user's line, not pydantic's
    with pytest.warns(mr.ModelWarning):
        s = mr.Shaft(**shaft)
    bearings = [mr.LinearBearing(node=0, kxx=1e7), mr.LinearBearing(node=6, kxx=1e7)]
    # the rotor warns once with its paths; its nested shaft does not warn again
    msgs = _warned_at(lambda: mr.Rotor(shafts=[s], bearings=bearings))
    assert [m[:19] for m, _ in msgs] == ["shafts[0]: elements"], msgs
    msgs = _warned_at(lambda: mr.Rotor.model_validate({"shafts": [shaft], "bearings": bearings}))
    assert len(msgs) == 1 and msgs[0][1] == __file__, msgs
    with pytest.warns(mr.ModelWarning):
        r = mr.Rotor(shafts=[s], bearings=bearings)
    # an assignment warns of what it changes only
    assert _warned_at(lambda: setattr(r, "damping_beta", 1e-4)) == []
    assert len(r.warnings()) == 1


def test_equal_short_bearings_beyond_the_short_range_warn_once():
    msgs = _warned_at(mr.examples.misaligned_rotor)
    assert [m[:30] for m, _ in msgs] == ["bearings[0-3]: L/D = 0.609 > 0"], msgs
    msgs = _warned_at(mr.examples.mr_rotor)
    assert [m[:19] for m, _ in msgs] == ["bearings[0, 1]: L/D"], msgs


def test_plausible_shafts_do_not_warn():
    for density, modulus, di in ((7800.0, 206.7e9, 0.0), (2700.0, 70e9, 0.0), (1200.0, 3e9, 0.04)):
        m = mr.Material(density=density, youngs_modulus=modulus, poisson_ratio=0.3)
        assert not _warned(
            lambda m=m, di=di: mr.Shaft(
                element_lengths=[0.1], outer_diameters=0.05, inner_diameters=di, material=m
            )
        )


def test_coupling_offset_larger_than_a_clearance_warns():
    r = mr.examples.misaligned_rotor()
    data = r.model_dump()
    data["couplings"][0]["radial_offset"] = 1e-3  # clearance 0.42 mm
    msgs = _warned(lambda: mr.Rotor.model_validate(data))
    assert any("couplings[0].radial_offset" in m and "clearance" in m for m in msgs), msgs
    assert any("radial_offset" in m for m in mr.Rotor.model_validate(data).warnings())


# -- files ---------------------------------------------------------------------------------------


def test_model_file_errors_name_the_file(tmp_path):
    p = tmp_path / "latin1.toml"
    p.write_bytes("# rotor \xe9t\xe9\nformat = 1\n".encode("latin-1"))
    with pytest.raises(mr.ModelError, match="latin1.toml.*UTF-8"):
        mr.Rotor.from_toml(p)
    with pytest.raises(mr.ModelError, match="is a folder"):
        mr.Rotor.from_toml(tmp_path)
    q = tmp_path / "bad_value.toml"
    data = mr.examples.overhung_rotor().to_toml(q)
    q.write_text(q.read_text().replace("mass = 10.0", "mass = -10.0"))
    with pytest.raises(mr.ModelError, match=r"bad_value.toml.*disks\[0\]\.mass = -10.0") as e:
        mr.Rotor.from_toml(q)
    assert e.value.field == "disks[0].mass"
    assert data is None


def test_format_1_files_still_load():
    for name in mr.examples.NAMES:
        text = mr.examples.path(name).read_text()
        assert "format = 1" in text
        mr.examples.load(name)
