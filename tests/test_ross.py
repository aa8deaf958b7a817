"""ROSS models read without ross: the fixtures (written by ROSS 3.1 itself, see
fixtures/ross/make_fixtures.py) against the frequencies and log decrements ROSS reported for
them, and a clear refusal, naming the element and the option, of what does not map yet."""

import json
from pathlib import Path

import pytest
import tomli_w
import tomllib
from numerics import agree, modal_rtols, state_matrix

import mrrotor as mr
from mrrotor.linear import linearized_matrices
from mrrotor.model.ross import RossImportError, read_ross

FIX = Path(__file__).parent / "fixtures" / "ross"
MAPPABLE = [
    "stepped_rotor.toml",
    "two_materials_rotor.json",
    "sleeve_rotor.toml",
    "compressor_rotor.toml",
    "pedestal_rotor.json",
]


def reference(name):
    return json.loads((FIX / (Path(name).stem + ".modal.json")).read_text())


@pytest.mark.parametrize("name", MAPPABLE)
@pytest.mark.filterwarnings("ignore:.*hutchinson.*:mrrotor.ModelWarning")
def test_fixture_modes_match_ross(name):
    rotor = mr.Rotor.from_ross(FIX / name)
    ref = reference(name)
    assert ref["ross_version"].startswith("3.")
    for speed in ref["speeds_rad_s"]:
        r = ref[str(speed)]
        k = min(12, len(r["frequency_hz"]))
        m = rotor.modal(speed)[:k]
        # the same model, so the same matrices to rounding: ROSS's LAPACK and this one each
        # within LAPACK's bound for these modes (frequencies 1e-11 to 2e-9, a lightly damped
        # mode's damping coarser), where they agree to 1e-12 on one machine
        A = state_matrix(linearized_matrices(rotor, speed), speed)
        tol = {k_: 2 * v for k_, v in modal_rtols(A, [z.eigenvalue for z in m.modes]).items()}
        agree(m.frequency_hz, r["frequency_hz"][:k], tol["frequency"], "frequency_hz")
        agree(m.log_dec, r["log_dec"][:k], tol["log_dec"], "log_dec")
        agree(m.damping_ratio, r["damping_ratio"][:k], tol["damping_ratio"], "damping_ratio")
        if speed > 0:  # at rest the orbits are planar and ROSS's label arbitrary
            assert list(m.whirl) == r["whirl"][:k]


def test_mapping_of_the_stepped_rotor():
    d = read_ross(FIX / "stepped_rotor.toml")
    (shaft,) = d["shafts"]
    assert len(shaft["element_lengths"]) == 9
    assert shaft["outer_diameters"][2] == 0.08 and shaft["inner_diameters"][2] == 0.03
    mat = shaft["material"][0]
    assert mat["poisson_ratio"] == pytest.approx(211e9 / (2 * 81.2e9) - 1, rel=1e-15)
    assert [b["node"] for b in d["bearings"]] == [1, 6, 9]  # the seal is a linear bearing
    seal = d["bearings"][1]
    assert (seal["kxy"], seal["kyx"], seal["cxx"]) == (8e4, -8e4, 60.0)
    assert d["damping_beta"] == 2e-5
    assert [(k["node"], k["mass"]) for k in d["disks"]] == [(4, 32.6), (8, 10.0)]


def edited(tmp_path, name, change):
    """A copy of a fixture with ``change(data)`` applied, written back as TOML."""
    data = tomllib.loads((FIX / name).read_text())
    change(data)
    out = tmp_path / name
    out.write_text(tomli_w.dumps(data))
    return out


def without(*prefixes):
    def change(data):
        for key in [k for k in data if k.startswith(prefixes)]:
            del data[key]

    return change


def test_mapping_of_the_sleeve_rotor():
    """Sleeve on span 3 as a layer of its own material, the tapered element as a conical
    element, the speed-dependent bearing (with its mass coefficients) as a tabulated bearing,
    the bearing linked to node 8 (a point mass grounded by a bearing) on a support mass."""
    d = read_ross(FIX / "sleeve_rotor.toml")
    (shaft,) = d["shafts"]
    assert len(shaft["element_lengths"]) == 7
    (layer,) = shaft["layers"]
    assert (layer["elements"], layer["outer_diameter"], layer["inner_diameter"]) == (3, 0.09, 0.05)
    assert layer["material"]["youngs_modulus"] == 1e5
    assert shaft["outer_diameters_right"][6] == 0.04 and shaft["outer_diameters"][6] == 0.05
    b0, b1 = d["bearings"]
    assert b0["kind"] == "tabulated" and b0["speeds"] == [0.0, 500.0, 1000.0, 1500.0, 2000.0]
    assert (b0["mxx"], b0["myy"], b0["interpolation"]) == (2.0, 2.0, "pchip")
    assert b1["kind"] == "linear" and b1["node"] == 7 and b1["support"] == 0
    assert d["supports"] == [
        {"mass": 20.0, "kxx": 5e7, "kxy": 0.0, "kyx": 0.0, "kyy": 5e7}
        | {"cxx": 1000.0, "cxy": 0.0, "cyx": 0.0, "cyy": 1000.0}
    ]
    rotor = mr.Rotor.model_validate(d)
    assert rotor.n_dof == 4 * 8 + 2 and rotor.support_dof(0, "y") == 33


def test_mapping_of_the_pedestal_and_compressor_rotors():
    d = read_ross(FIX / "pedestal_rotor.json")
    (shaft,) = d["shafts"]
    assert shaft["shear_deformation"] == [True] * 7 + [False]
    assert shaft["rotary_inertia"] == [True] * 7 + [False]
    assert shaft["gyroscopic"] == [True] * 6 + [False, True]
    assert [(b["node"], b.get("support")) for b in d["bearings"]] == [(1, 0), (6, 1)]
    assert [(s["mass"], s.get("mass_y")) for s in d["supports"]] == [(25.0, None), (18.0, 22.0)]
    with pytest.warns(mr.ModelWarning, match="ROSS 3.1 has .1 \\+ nu. where Hutchinson"):
        d = read_ross(FIX / "compressor_rotor.toml")
    (shaft,) = d["shafts"]
    kappa = shaft["shear_coefficient"]
    assert kappa[:3] == [None] * 3 and all(isinstance(k, float) for k in kappa[3:6])
    nu = 211e9 / (2 * 81.2e9) - 1  # ROSS's formula on a solid section
    assert kappa[3] == pytest.approx(6 * (1 + nu) / (7 + 12 * nu + 4 * nu**2), rel=1e-14)
    assert [(la["elements"], la["shear_coefficient"]) for la in shaft["layers"]] == [
        (3, "cowper"),
        (4, "cowper"),
        (5, "cowper"),
    ]
    kinds = [(b["node"], b["kind"], b.get("interpolation")) for b in d["bearings"]]
    assert kinds == [
        (1, "tabulated", "pchip"),
        (7, "tabulated", "pchip"),
        (9, "tabulated", "linear"),
    ]
    assert d["bearings"][1]["mxx"] == 0.4


def setting(section, field, value):
    """A change of a fixture: ``field`` of ``section`` set to ``value``."""

    def change(data):
        data[section][field] = value

    return change


@pytest.mark.parametrize(
    "name,change,match",
    [
        (
            "sleeve_rotor.toml",
            setting("BearingElement_Bearing 1", "n_link", 5),
            "Bearing 1: n_link = 5 is not a support node",
        ),
        (
            "sleeve_rotor.toml",
            setting("BearingElement_Bearing 0", "mxx", [1.0, 2.0, 3.0, 4.0, 5.0]),
            "Bearing 0: mxx takes 5 values",
        ),
        (
            "sleeve_rotor.toml",
            without("PointMass_Point Mass 0"),
            "n_link = 8 is not a support node",
        ),
        (
            "sleeve_rotor.toml",
            setting("ShaftElement_Shaft Element 6", "gyroscopic", False),
            "Element 6: gyroscopic = False differs",
        ),
        (
            "sleeve_rotor.toml",
            setting("BearingElement_Bearing 0", "frequency", [0.0, 1.0, 2.0, 3.0, 4.0]),
            "over both speed and frequency",
        ),
        (
            "sleeve_rotor.toml",
            setting("BearingElement_Bearing 0", "kxx", [1e7, 2e7]),
            "kxx has 2 values for 5 speed points",
        ),
        *(
            ("stepped_rotor.toml", setting("ShaftElement_Shaft Element 2", field, value), match)
            for field, value, match in [
                ("shear_method_calc", "timoshenko", "shear_method_calc = 'timoshenko'"),
                ("axial_force", 1e3, "axial_force"),
                ("alpha", 0.1, "alpha = 0.1 .mass-proportional"),
                ("n", 11, "not contiguous"),
            ]
        ),
        (
            "stepped_rotor.toml",
            setting("parameters", "modal_damping_ratio", [0.01]),
            "modal_damping_ratio",
        ),
    ],
)
def test_refusals_name_the_element_and_option(tmp_path, name, change, match):
    with pytest.raises(RossImportError, match=match):
        read_ross(edited(tmp_path, name, change))


def test_other_refusals(tmp_path):
    def coupling(data):
        data["CouplingElement_Coupling 0"] = {"n": 3, "kt_x": 1e6}

    with pytest.raises(RossImportError, match="class CouplingElement"):
        read_ross(edited(tmp_path, "stepped_rotor.toml", coupling))

    def per_element_beta(data):
        data["parameters"]["beta"] = 0.0
        data["ShaftElement_Shaft Element 0"]["beta"] = 1e-4

    with pytest.raises(RossImportError, match="element-wise"):
        read_ross(edited(tmp_path, "stepped_rotor.toml", per_element_beta))

    def axial(data):
        data["BearingElement_Bearing 0"]["kzz"] = [1e6]

    with pytest.warns(mr.ModelWarning, match="kzz dropped"):
        read_ross(edited(tmp_path, "stepped_rotor.toml", axial))
    bad = tmp_path / "bad.toml"
    bad.write_text("this is = = not toml")
    with pytest.raises(RossImportError, match="not a ROSS model file"):
        read_ross(bad)
    with pytest.raises(RossImportError, match="no such file"):
        read_ross(tmp_path / "missing.toml")
    mr_file = tmp_path / "mr.toml"
    mr.examples.overhung_rotor().to_toml(mr_file)
    with pytest.raises(RossImportError, match="not a rotor saved by ROSS"):
        read_ross(mr_file)


def test_same_beta_on_every_element_is_damping_beta(tmp_path):
    def change(data):
        data["parameters"]["beta"] = 0.0
        for k, v in data.items():
            if k.startswith("ShaftElement"):
                v["beta"] = 3e-5

    d = read_ross(edited(tmp_path, "stepped_rotor.toml", change))
    assert d["damping_beta"] == 3e-5
