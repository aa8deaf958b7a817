"""The finite-length film bearing through the Python API: its limits and derivatives against
independent references (the closed-form short bearing, central differences, the statics of a
symmetric rotor), the whirl threshold of a rotor on finite bearings against transients, the
built-in rotors on finite films, model files, the command line and bad input."""

import warnings

import numpy as np
import pytest

import mrrotor as mr
from mrrotor.cli import main
from mrrotor.errors import ContactError, ModelError, StateError

R, L, C, MU = 0.0115, 0.014, 0.42e-3, 0.2  # the paper's Table 1 bearing


def finite(**kw):
    base = dict(node=0, radius=R, length=L, clearance=C, viscosity=MU, table="off")
    base.update(kw)
    return mr.FiniteBearing(**base)


def short(**kw):
    base = dict(node=0, radius=R, length=L, clearance=C, viscosity=MU)
    base.update(kw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mr.ModelWarning)
        return mr.ShortBearing(**base)


# -- the bearing -----------------------------------------------------------------------------
def test_short_bearing_limit_closes_as_length_ratio_squared():
    # Gumbel film on a fine angular grid against Ocvirk's closed form: the finite film carries
    # less (end leakage), and the gap closes like (L/D)^2
    w = 300.0
    states = [(0.5 * C, 0.0, 0.0, 0.0), (0.2 * C, -0.6 * C, 0.02 * C * w, -0.01 * C * w)]
    lds = np.array([0.05, 0.1, 0.2])
    gaps = []
    for ld in lds:
        fb = finite(length=2 * R * ld, cavitation="gumbel", n_theta=720, n_z=8)
        sb = short(length=2 * R * ld)
        worst = 0.0
        for s in states:
            a, b = fb.force(*s, speed=w), sb.force(*s, speed=w)
            assert np.linalg.norm(a) < np.linalg.norm(b)
            worst = max(worst, np.linalg.norm(a - b) / np.linalg.norm(b))
        gaps.append(worst)
    slope = np.polyfit(np.log(lds), np.log(gaps), 1)[0]
    assert 1.7 < slope < 2.3, (gaps, slope)
    assert gaps[0] < 0.02


@pytest.mark.parametrize("cavitation", ["reynolds", "gumbel"])
@pytest.mark.parametrize("table", ["off", "auto"])
def test_jacobian_matches_central_differences(cavitation, table):
    b = finite(cavitation=cavitation, table=table, n_theta=48, n_z=12)
    w = 400.0
    rng = np.random.default_rng(3)
    for _ in range(4):
        eps, th = rng.uniform(0.1, 0.8), rng.uniform(-np.pi, np.pi)
        s = np.array([eps * C * np.cos(th), eps * C * np.sin(th), *rng.normal(0, 0.05 * C * w, 2)])
        j = b.jacobian(*s, speed=w)
        scale = np.abs(j[:, :2]).max(), np.abs(j[:, 2:]).max()
        for k in range(4):
            h = (1e-6 * C) if k < 2 else (1e-6 * C * w)
            sp, sm = s.copy(), s.copy()
            sp[k] += h
            sm[k] -= h
            fd = (b.force(*sp, speed=w) - b.force(*sm, speed=w)) / (2 * h)
            assert np.abs(fd - j[:, k]).max() < 1e-4 * scale[k // 2], (k, fd, j[:, k])


def test_table_agrees_with_the_direct_solve():
    w = 300.0
    direct, tab = finite(), finite(table="auto")
    for eps, th, v in [(0.3, 0.4, 0.0), (0.6, -1.2, 0.05), (0.85, 2.0, 0.1)]:
        s = (eps * C * np.cos(th), eps * C * np.sin(th), v * C * w, -v * C * w)
        a, b = tab.force(*s, speed=w), direct.force(*s, speed=w)
        assert np.linalg.norm(a - b) < 5e-3 * np.linalg.norm(b)
        ja, jb = tab.jacobian(*s, speed=w), direct.jacobian(*s, speed=w)
        assert np.abs(ja - jb).max() < 0.05 * np.abs(jb).max()


def test_pressure_is_a_nonnegative_film_that_carries_the_load():
    b = finite(n_theta=72, n_z=24)
    x, y, w = 0.2 * C, -0.5 * C, 300.0
    p, theta, z = b.pressure_field(x, y, speed=w, n_theta=721, n_z=81)
    assert p.shape == (81, 721) and (p >= 0).all()
    # the film is zero at the ends and largest at the mid-plane; the peak lies downstream of
    # the largest gap, in the converging film (theta between the minimum-gap angle - pi and it)
    assert np.abs(p[[0, -1]]).max() == 0
    assert p.max() == p[40].max()
    tmin = np.arctan2(y, x)  # angle of the thinnest film
    tpk = theta[np.argmax(p[40])]
    assert 0 < (tmin - tpk) % (2 * np.pi) < np.pi
    # -R int int p (cos, sin) reproduces the force (trapezoid rule on the fine grid)
    dth, dz = theta[1] - theta[0], z[1] - z[0]
    wz = np.full(z.size, dz)
    wz[[0, -1]] *= 0.5
    wt = np.full(theta.size, dth)
    wt[[0, -1]] *= 0.5
    f = -R * np.array([wz @ p @ (wt * np.cos(theta)), wz @ p @ (wt * np.sin(theta))])
    fb = b.force(x, y, speed=w)
    assert np.linalg.norm(f - fb) < 2e-2 * np.linalg.norm(fb)


def test_equilibrium_and_coefficients_match_the_core_on_a_symmetric_rotor():
    # two equal finite bearings under a symmetric rotor carry half its weight each (statics), so
    # the bearing's own equilibrium and coefficients must match the core's static solution
    steel = mr.Material(density=7800, youngs_modulus=2.07e11, poisson_ratio=0.3)
    shaft = mr.Shaft(element_lengths=[0.1] * 4, outer_diameters=0.03, material=steel)
    disk = mr.Disk(node=2, mass=3.0)
    bearings = [finite(node=0, table="auto"), finite(node=4, table="auto")]
    rotor = mr.Rotor(shafts=[shaft], disks=[disk], bearings=bearings, gravity=9.81)
    w = 250.0
    eq = rotor.static_equilibrium(w)
    weight = 9.81 * (3.0 + 7800 * np.pi * 0.03**2 / 4 * 0.4)
    x, y = bearings[0].equilibrium(weight / 2, w)
    assert eq.x.values[0] == pytest.approx(x, rel=1e-6, abs=1e-12)
    assert eq.y.values[0] == pytest.approx(y, rel=1e-6)
    assert eq.x.values[4] == pytest.approx(x, rel=1e-6, abs=1e-12)
    coef = bearings[0].coefficients(x, y, w)
    for name, v in coef.items():
        assert eq[name].values[0] == pytest.approx(v, rel=1e-5, abs=1e-9 * abs(coef["kxx"]))
    # and the bearing's own equilibrium balances the load
    f = bearings[0].force(x, y, speed=w)
    assert np.abs(f - [0, weight / 2]).max() < 1e-9 * weight


# -- a rotor on finite bearings ---------------------------------------------------------------
@pytest.fixture(scope="module")
def table1_finite():
    return mr.examples.misaligned_rotor(film="finite")


def _late_motion(rotor, speed, revs):
    """Peak-to-peak x of node 0 over the last 10 revolutions of a start from the centred
    journals (no offset: the only motion is the transient or a self-excited whirl)."""
    steps = 128
    dt = 2 * np.pi / speed / steps
    ds = rotor.simulate(speed, revs * steps * dt, dt, nodes=[0], progress=False)
    x = ds.x.sel(node=0).values
    return np.ptp(x[-10 * steps :])


def test_whirl_threshold_from_modes_matches_transients(table1_finite):
    rotor = table1_finite
    th = rotor.stability_threshold((50.0, 2000.0))
    assert 300 < th < 500
    below, above = _late_motion(rotor, 0.85 * th, 250), _late_motion(rotor, 1.15 * th, 250)
    # below: the start transient has died out; above: a whirl limit cycle of a good fraction of
    # the clearance
    assert below < 1e-3 * C
    assert above > 0.2 * C
    assert rotor.modal(0.85 * th).stable and not rotor.modal(1.15 * th).stable


@pytest.mark.parametrize("name", ["misaligned_rotor", "mr_rotor"])
def test_examples_on_finite_films_build_reach_equilibrium_and_run(name):
    rotor = getattr(mr.examples, name)(film="finite")
    ref = getattr(mr.examples, name)()
    assert [type(b).__name__ for b in rotor.bearings] == ["FiniteBearing"] * len(ref.bearings)
    for b, s in zip(rotor.bearings, ref.bearings, strict=True):
        assert (b.node, b.radius, b.length, b.clearance, b.viscosity) == (
            s.node,
            s.radius,
            s.length,
            s.clearance,
            s.viscosity,
        )
    w = 84.0
    eq = rotor.static_equilibrium(w)
    assert (eq.eccentricity_ratio.values > 0).all() and (eq.eccentricity_ratio.values < 0.9).all()
    dt = 2 * np.pi / w / 128
    ds = rotor.simulate(w, 20 * dt, dt, initial="equilibrium", progress=False)
    assert ds.time.size == 21 and np.isfinite(ds.x.values).all()
    if name == "mr_rotor":
        b = rotor.bearings[0]
        assert b.mr is not None and b.mr.yield_coefficient == ref.bearings[0].yield_coefficient


@pytest.mark.parametrize("name", ["misaligned_rotor", "mr_rotor"])
def test_finite_variants_do_not_warn_about_the_short_bearings_they_replace(name):
    with pytest.warns(mr.ModelWarning, match="short-bearing"):
        getattr(mr.examples, name)()
    with warnings.catch_warnings():
        warnings.simplefilter("error", mr.ModelWarning)
        getattr(mr.examples, name)(film="finite")


def test_finite_mr_film_stiffens_with_current():
    rotor = mr.examples.mr_rotor(film="finite")
    w = 84.0
    k = []
    for current in (0.0, 1.0):
        r = rotor.model_copy(deep=True)
        for b in r.bearings:
            b.mr = b.mr.model_copy(update={"current": current})
        k.append(abs(r.static_equilibrium(w).kxy.values[0]))
    assert k[1] > 2 * k[0]


def test_scheduled_current_steps_the_finite_mr_film_force_at_its_time():
    """A coil-current step 0 -> 1 A on the finite MR films of the Table 2 rotor (tabulated at
    their nominal 0 A): before the step the run is the one at 0 A, bit for bit; from the first
    step at or after it the recorded film force is the bearing's force at 1 A at the recorded
    state (solved directly), and it differs from the force at 0 A."""
    rotor = mr.examples.mr_rotor(film="finite")
    for b in rotor.bearings:
        b.n_theta, b.n_z, b.cavitation = 36, 8, "gumbel"
        b.mr = b.mr.model_copy(update={"current": 0.0})
    rotor = type(rotor).model_validate(rotor.model_dump())
    w = 84.0
    dt = 2 * np.pi / w / 128
    t_step = 10.5 * dt
    kw = dict(nodes=[b.node for b in rotor.bearings], velocities=True, bearing_forces=True)
    stepped = rotor.simulate(w, 20 * dt, dt, currents=mr.CurrentStep(0.0, 1.0, t_step), **kw)
    off = rotor.simulate(w, 20 * dt, dt, currents=0.0, **kw)
    t = stepped.time.values
    before, after = t < t_step, t >= t_step
    assert before.sum() == 11 and after.sum() == 10
    np.testing.assert_array_equal(stepped.coil_current.values[:, 0], np.where(after, 1.0, 0.0))
    for f in ("bearing_fx", "bearing_fy"):
        np.testing.assert_array_equal(stepped[f].values[before], off[f].values[before])
    for k, b in enumerate(rotor.bearings):
        state = [stepped[v].values[after, k] for v in ("x", "y", "vx", "vy")]
        f1 = b.force(*state, speed=w, current=1.0)
        f0 = b.force(*state, speed=w, current=0.0)
        got = np.stack([stepped[f].values[after, k] for f in ("bearing_fx", "bearing_fy")], 1)
        scale = np.abs(f1).max()
        # the recorded force is the last Newton iterate's, whose position is within the Newton
        # tolerance (1e-10 c) of the recorded one: with the film's stiffness that is a few
        # 1e-9 of the force; the current's effect is 5e7 times larger
        np.testing.assert_allclose(got, f1, rtol=0, atol=1e-8 * scale)
        assert np.abs(f1 - f0).max() > 0.05 * scale


def test_film_choice_errors():
    with pytest.raises(ValueError, match="film"):
        mr.examples.misaligned_rotor(film="long")
    with pytest.raises(ValueError, match="no short or MR bearing"):
        mr.examples.load("overhung_rotor", "finite")


def test_model_file_round_trip(tmp_path):
    rotor = mr.examples.mr_rotor(film="finite")
    b = rotor.bearings[0]
    rotor.bearings[0] = b.model_copy(
        update={
            "cavitation": "gumbel",
            "n_theta": 48,
            "grooves": [mr.AxialGroove(angle=np.pi / 2, width=0.3)],
            "supply_pressure": 1e5,
        }
    )
    rotor.bearings[1] = rotor.bearings[1].model_copy(
        update={"mr": None, "table": mr.ForceTable(angle_points=32)}
    )
    rotor = mr.Rotor.model_validate(rotor.model_dump())
    path = tmp_path / "finite.toml"
    rotor.to_toml(path)
    text = path.read_text()
    assert text.count('kind = "finite"') == 2 and "[bearings.mr]" in text and "width = 0.3" in text
    back = mr.Rotor.from_toml(path)
    assert back == rotor
    assert back.bearings[1].table == mr.ForceTable(angle_points=32)


# -- bad input ------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kw, field",
    [
        ({"n_theta": 8}, "n_theta"),
        ({"n_z": 5}, "n_z"),
        ({"clearance": 0.02}, "clearance"),
        ({"viscosity": float("nan")}, "viscosity"),
        ({"mr": mr.FiniteMRFilm(current=1.0, yield_coefficient=1e-10), "table": {}}, "table"),
        ({"grooves": [{"angle": 0.05, "width": 1e-3}]}, "grooves[0].width"),
        ({"mr": {"current": float("inf")}}, "mr.current"),
        ({"table": {"max_eccentricity": 1.0}}, "table.max_eccentricity"),
        ({"cavitation": "swift"}, "cavitation"),
        ({"support": -1}, "support"),
        ({"node": -1}, "node"),
    ],
)
def test_bad_input_names_the_field_and_value(kw, field):
    with pytest.raises(ModelError) as e:
        finite(**kw)
    assert e.value.field == field, e.value
    assert field.split(".")[-1].split("[")[0] in str(e.value)


def test_bad_states_are_state_errors():
    b = finite()
    with pytest.raises(ContactError):
        b.force(C, 0.0, speed=100.0)
    with pytest.raises(StateError):
        b.force(np.nan, 0.0, speed=100.0)
    with pytest.raises(StateError):
        b.jacobian(0.1 * C, 0.0, speed=np.inf)
    with pytest.raises(ModelError, match="z"):
        b.pressure(0.1 * C, 0.0, speed=100.0, z=L)


# -- command line ---------------------------------------------------------------------------
def test_cli_accepts_the_finite_variant_of_an_example(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["modes", "misaligned_rotor:finite", "--quick", "--out", str(out)]) == 0
    assert "misaligned_rotor:finite" in capsys.readouterr().out
    assert main(["modes", "misaligned_rotor:long", "--out", str(out)]) == 2
    assert "short, finite" in capsys.readouterr().err
    assert main(["modes", "overhung_rotor:finite", "--out", str(out)]) == 2
    assert "no short or MR bearing" in capsys.readouterr().err


def test_reproduce_with_the_finite_film(tmp_path, capsys):
    # the whirl of fig. 7 persists on finite films, and the MR film's transient runs on them
    assert main(["reproduce", "fig7", "--quick", "--film", "finite", "--out", str(tmp_path)]) == 0
    assert main(["reproduce", "fig11", "--quick", "--film", "finite", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "whirl_threshold_rad_s" in out and "amplitude_after_transient_um" in out
    for name in ("fig7_finite", "fig11_finite", "fig12_finite"):
        assert (tmp_path / f"{name}.png").stat().st_size > 5000
    assert (tmp_path / "fig7_finite.nc").exists() and not (tmp_path / "fig7.png").exists()
    assert main(["reproduce", "fig7", "--film", "long", "--out", str(tmp_path)]) == 2
