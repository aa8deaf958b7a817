"""Fuzzing the model classes: every constructor with one field in range, at a bound or hostile,
the same by assignment (a refused assignment leaves the object as it was), and whole rotors built
from random components."""

from __future__ import annotations

import hypothesis.strategies as st
from fuzzing import Bad, check, choice, examples, flag, optional, real, unwrap, whole
from hypothesis import given

import mrrotor as mr

STEEL = dict(density=7800.0, youngs_modulus=2.1e11, poisson_ratio=0.3)
FLUID_BH = dict(curve="froehlich_kennelly", relative_permeability=5.5, saturation_polarization=0.9)
CIRCUIT = dict(gaps=2, pole_length=0.008, iron_length=0.12, iron_area_ratio=0.6, fluid=FLUID_BH)
FILM = dict(node=0, radius=0.02, length=0.01, clearance=1e-4, viscosity=0.02)

# class, valid keyword arguments, {field: strategy of its values}
CASES = {
    "Material": (
        mr.Material,
        STEEL,
        dict(
            density=real(1.0, 2e4),
            youngs_modulus=real(1e6, 1e12),
            poisson_ratio=real(-0.99, 0.49),
        ),
    ),
    "Shaft": (
        mr.Shaft,
        dict(element_lengths=[0.1, 0.1, 0.1], outer_diameters=0.05, material=STEEL),
        dict(
            element_lengths=st.one_of(
                st.lists(real(1e-3, 1.0), min_size=1, max_size=4),
                st.sampled_from([Bad([]), Bad("0.1"), Bad(0.1), Bad(None)]),
            ),
            outer_diameters=st.one_of(real(1e-3, 0.5), st.lists(real(1e-3, 0.5), max_size=4)),
            inner_diameters=st.one_of(real(0.0, 0.04), st.lists(real(0.0, 0.04), max_size=4)),
            outer_diameters_right=optional(real(1e-3, 0.5)),
            shear_deformation=st.one_of(flag(), st.lists(st.booleans(), max_size=4)),
            gyroscopic=flag(),
            rotary_inertia=flag(),
            shear_coefficient=st.one_of(
                st.sampled_from([None, "cowper", "hutchinson"]),
                optional(real(0.1, 1.5)),
                st.sampled_from([Bad("bogus"), Bad(""), Bad(True), Bad(["cowper"])]),
            ),
            material=st.sampled_from([STEEL, Bad(None), Bad("steel"), Bad({"density": 1.0})]),
        ),
    ),
    "Layer": (
        mr.Layer,
        dict(elements=[0], outer_diameter=0.08, inner_diameter=0.05, material=STEEL),
        dict(
            elements=st.one_of(whole(0, 3, lists=True), st.lists(whole(0, 3), max_size=3)),
            outer_diameter=real(0.06, 0.2),
            inner_diameter=real(0.0, 0.05),
            mass_only=flag(),
        ),
    ),
    "Disk": (
        mr.Disk,
        dict(node=1, mass=5.0, polar_inertia=0.02, diametral_inertia=0.01),
        dict(
            node=whole(0, 3),
            mass=real(1e-3, 1e3),
            polar_inertia=real(0.0, 10.0),
            diametral_inertia=real(0.0, 10.0),
            unbalance=real(0.0, 1e-2),
            unbalance_phase=real(-10.0, 10.0),
        ),
    ),
    "RigidCoupling": (
        mr.RigidCoupling,
        {},
        dict(
            mass=real(0.0, 10.0),
            radial_offset=real(0.0, 1e-4),
            angular_offset=real(0.0, 1e-2),
            radial_phase=real(-7.0, 7.0),
        ),
    ),
    "LinearBearing": (
        mr.LinearBearing,
        dict(node=0, kxx=1e7, kyy=1e7),
        dict(
            node=whole(0, 3),
            kxx=real(-1e9, 1e9),
            cxy=real(-1e5, 1e5),
            mxx=real(0.0, 10.0),
            support=optional(whole(0, 2)),
        ),
    ),
    "TabulatedBearing": (
        mr.TabulatedBearing,
        dict(node=0, speeds=[0.0, 100.0], kxx=[1e6, 2e6], kyy=1e6),
        dict(
            speeds=st.one_of(
                st.lists(real(0.0, 1e4), min_size=1, max_size=4),
                st.sampled_from([Bad([]), Bad([100.0, 0.0]), Bad([1.0, 1.0])]),
            ),
            kxx=st.one_of(real(-1e9, 1e9), st.lists(real(0.0, 1e9), max_size=3)),
            interpolation=choice(["pchip", "linear"]),
            extrapolation=choice(["linear", "clamp"]),
        ),
    ),
    "ShortBearing": (
        mr.ShortBearing,
        FILM,
        dict(
            radius=real(1e-3, 0.5),
            length=real(1e-3, 0.2),
            clearance=real(1e-6, 1e-3),
            viscosity=real(1e-4, 1.0),
            node=whole(0, 3),
        ),
    ),
    "MRBearing": (
        mr.MRBearing,
        dict(FILM, current=0.5, yield_coefficient=1e-6),
        dict(
            current=real(-5.0, 5.0),
            turns=real(1.0, 2000.0),
            yield_coefficient=real(0.0, 1e-3),
            plastic_viscosity_ratio=real(1.0, 100.0),
            yield_law=choice(["quadratic", "power", "saturating"]),
            yield_exponent=real(0.5, 3.0),
            yield_saturation=optional(real(1.0, 1e6)),
            permeability=real(0.0, 1e-3),
            mmf=choice(["half_turns", "full_turns"]),
        ),
    ),
    "FiniteBearing": (
        mr.FiniteBearing,
        dict(FILM, length=0.02, n_theta=16, n_z=4, table="off"),
        dict(
            n_theta=whole(16, 64, beyond=2048),
            n_z=whole(4, 16, beyond=512),
            cavitation=choice(["reynolds", "gumbel"]),
            supply_pressure=real(0.0, 1e6),
            grooves=st.sampled_from(
                [[], [{"angle": 1.0, "width": 0.5}], Bad([{"angle": "north", "width": 0.5}])]
            ),
            table=st.sampled_from(
                [
                    "off",
                    Bad("on"),
                    Bad(True),
                    Bad({"eccentricity_points": 10**9}),
                    Bad({"eccentricity_points": True}),
                    Bad({"max_eccentricity": 2.0}),
                ]
            ),
            mr=st.sampled_from([None, {"current": 0.0}, Bad({"current": "a"})]),
        ),
    ),
    "SqueezeFilmDamper": (
        mr.SqueezeFilmDamper,
        dict(node=0, radius=0.035, length=0.02, clearance=5e-4, viscosity=0.1),
        dict(
            radius=real(1e-3, 0.5),
            clearance=real(1e-5, 1e-3),
            film=choice(["pi", "full"]),
            seal=choice(["open", "sealed"]),
            centring_stiffness=real(0.0, 1e8),
            preload_y=real(-1e3, 1e3),
            fluid=st.sampled_from([None, mr.MRFluid(yield_coefficient=1e-6), Bad("MR")]),
        ),
    ),
    "PointMass": (
        mr.PointMass,
        dict(node=1, mass=2.0),
        dict(node=whole(0, 3), mass=real(1e-3, 1e3), mass_y=optional(real(0.0, 10.0))),
    ),
    "Support": (
        mr.Support,
        dict(mass=20.0, kxx=1e7, kyy=1e7),
        dict(mass=real(1e-3, 1e3), kxx=real(0.0, 1e9), cyy=real(0.0, 1e5)),
    ),
    "AxialGroove": (
        mr.AxialGroove,
        dict(angle=1.0, width=0.5),
        dict(angle=real(-7.0, 7.0), width=real(0.01, 3.0)),
    ),
    "FiniteMRFilm": (
        mr.FiniteMRFilm,
        {},
        dict(current=real(-5.0, 5.0), turns=real(1.0, 2000.0), yield_law=choice(["quadratic"])),
    ),
    "ForceTable": (
        mr.ForceTable,
        {},
        dict(
            eccentricity_points=whole(8, 64, beyond=1024),
            angle_points=whole(8, 64, beyond=1024),
            max_eccentricity=real(0.5, 0.995),
        ),
    ),
    "MagneticCircuit": (
        mr.MagneticCircuit,
        CIRCUIT,
        dict(
            gaps=whole(1, 4),
            pole_length=real(1e-4, 0.1),
            iron_length=real(0.0, 1.0),
            iron_area_ratio=real(0.01, 10.0),
        ),
    ),
    "MRFluid": (
        mr.MRFluid,
        {},
        dict(
            plastic_viscosity_ratio=real(1.0, 100.0),
            yield_coefficient=real(0.0, 1e-3),
            yield_law=choice(["quadratic", "power", "saturating"]),
        ),
    ),
    "CentringSpring": (
        mr.CentringSpring,
        {},
        dict(stiffness=real(0.0, 1e8), damping=real(0.0, 1e4), preload_x=real(-1e3, 1e3)),
    ),
}

FIELDS = [(name, f) for name, (_, _, fields) in CASES.items() for f in fields]


@st.composite
def one_field(draw):
    name, field = draw(st.sampled_from(FIELDS))
    cls, base, fields = CASES[name]
    value, bad = unwrap(draw(fields[field]))
    return cls, base, field, value, bad


ALIASES = {  # SqueezeFilmDamper's convenience keywords and the model fields they fill
    "centring_stiffness": ("stiffness",),
    "film": ("film", "cavitation"),
    "seal": ("seal",),
    "fluid": ("fluid", "mr"),
}


@examples(160)
@given(one_field())
def test_constructors_refuse_bad_fields_by_name(case):
    cls, base, field, value, bad = case
    names = ALIASES.get(field, field)
    check(lambda: cls(**{**base, field: value}), refuse=names if bad else None)


ASSIGNABLE = [(n, f) for n, f in FIELDS if n not in ("SqueezeFilmDamper",)]


@examples(80)
@given(st.data())
def test_assignment_refuses_bad_values_and_keeps_the_old_one(data):
    # SqueezeFilmDamper's convenience keywords (film, seal, ...) are constructor arguments only
    name, field = data.draw(st.sampled_from(ASSIGNABLE))
    cls, base, fields = CASES[name]
    obj = cls(**base)
    before = obj.model_dump()
    value, bad = unwrap(data.draw(fields[field]))

    def assign():
        setattr(obj, field, value)
        return obj

    out = check(assign, refuse=field if bad else None)
    if isinstance(out, mr.MrrotorError):
        assert obj.model_dump() == before


@examples(30)
@given(real(0.5, 1e4), real(0.0, 3.0), st.lists(real(0.0, 1e5), max_size=4))
def test_bh_curve_constructors(mu, js, table):
    (mu, mu_bad), (js, js_bad) = unwrap(mu), unwrap(js)
    check(lambda: mr.BHCurve.linear(mu), refuse="relative_permeability" if mu_bad else None)
    bad = "saturation_polarization" if js_bad else None
    check(lambda: mr.BHCurve.froehlich_kennelly(1000.0, js), refuse=bad)
    values = [unwrap(v)[0] for v in table]
    # a table above 100 T is bad too: the flux density may be named rather than the field
    bad = ("field", "flux_density") if any(unwrap(v)[1] for v in table) else None
    check(lambda: mr.BHCurve.table(values, values), refuse=bad)


# -- whole rotors ----------------------------------------------------------------------------
def _bearing(kind: str, node: int) -> dict:
    return {
        "linear": dict(kind="linear", node=node, kxx=1e7, kyy=1e7, cxx=100.0, cyy=100.0),
        "short": dict(kind="short", **{**FILM, "node": node}),
        "mr": dict(kind="mr", **{**FILM, "node": node}, current=0.3, yield_coefficient=1e-7),
        "tabulated": dict(kind="tabulated", node=node, speeds=[0.0, 500.0], kxx=[1e6, 2e6]),
        "squeeze_film_damper": dict(
            kind="squeeze_film_damper",
            node=node,
            radius=0.03,
            length=0.01,
            clearance=2e-4,
            viscosity=0.05,
            centring_spring={"stiffness": 1e6},
        ),
    }[kind]


@st.composite
def rotors(draw):
    n = draw(st.integers(1, 6))
    shaft = dict(element_lengths=[0.1] * n, outer_diameters=0.04, material=dict(STEEL))
    kinds = ["linear", "short", "mr", "tabulated", "squeeze_film_damper"]
    # valid nodes (0..n): the hostile value below is the one bad thing of the model
    at = draw(st.lists(st.integers(0, n), max_size=3, unique=True))  # one bearing per node
    bearings = [_bearing(draw(st.sampled_from(kinds)), node) for node in at]
    disks = [
        dict(node=draw(st.integers(0, n)), mass=draw(st.sampled_from([1.0, 10.0])))
        for _ in range(draw(st.integers(0, 2)))
    ]
    data = dict(
        shafts=[shaft],
        disks=disks,
        bearings=bearings,
        gravity=draw(st.sampled_from([0.0, 9.81])),
        damping_beta=draw(st.sampled_from([0.0, 1e-5])),
    )
    # one hostile field anywhere in the model
    path = draw(
        st.sampled_from(
            [
                None,
                ("gravity",),
                ("damping_beta",),
                ("shafts", 0, "outer_diameters"),
                ("shafts", 0, "material", "density"),
                ("misalignment_model",),
            ]
            + [("bearings", i, "node") for i in range(len(bearings))]
            + [("disks", i, "mass") for i in range(len(disks))]
        )
    )
    bad = False
    if path is not None:
        lists = path[-1] == "outer_diameters"  # one value or one per element
        number = real(0.0, 20.0, arrays=lists)
        value, bad = unwrap(draw(number if path[-1] != "node" else whole(0, n + 1)))
        if path == ("misalignment_model",):
            value, bad = unwrap(draw(choice(["constraint", "stiffness_only"])))
        obj = data
        for p in path[:-1]:
            obj = obj[p]
        obj[path[-1]] = value
    return data, path, bad


@examples(60)
@given(rotors())
def test_rotors_from_random_components(case):
    data, path, bad = case
    field = path[-1] if (path and bad) else None
    out = check(lambda: mr.Rotor.model_validate(data), refuse=field)
    if isinstance(out, mr.Rotor):
        assert out.n_dof == 4 * out.n_nodes
        assert out == mr.Rotor.model_validate(out.model_dump())
