"""MR devices from Python: the squeeze-film damper and the magnetic circuit in the model, coil
currents as inputs of the force laws and of the time loop, the MR-damped example rotor."""

import numpy as np
import pytest
from rotors import mr_bearing

import mrrotor as mr
from mrrotor.cli import main

FK = mr.BHCurve.froehlich_kennelly
CIRCUIT = dict(gaps=2, pole_length=0.008, iron_length=0.12, iron_area_ratio=0.6, iron=FK(1500, 1.7))
FLUID = mr.MRFluid(yield_law="saturating", yield_coefficient=3.8e-6, yield_saturation=5e4)
GEOMETRY = dict(radius=0.035, length=0.02, clearance=5e-4, viscosity=0.1)


def damper(node=0, **kw):
    circuit = mr.MagneticCircuit(**CIRCUIT, fluid=FK(5.5, 0.9))
    args = dict(GEOMETRY, centring_stiffness=2.5e5, fluid=FLUID, turns=15, circuit=circuit)
    args.update(kw)
    return mr.SqueezeFilmDamper(node=node, **args)


def test_damper_constructor_forms_and_errors():
    d = damper(current=1.0, film="full", seal=mr.EndSeal.clearance(1e-4, 2e-3), preload_y=10.0)
    data = d.model_dump()
    assert data["cavitation"] == "full_film" and data["end_seal"]["seal"] == "clearance"
    assert data["centring_spring"] == {
        "stiffness": 2.5e5,
        "damping": 0.0,
        "preload_x": 0.0,
        "preload_y": 10.0,
    }
    assert data["mr"]["turns"] == 15 and data["mr"]["current"] == 1.0 and d.current == 1.0
    # the model-file form reads back to the same damper
    assert mr.SqueezeFilmDamper.model_validate(data) == d
    cases = [
        (dict(film="half"), "film"),
        (dict(centring_stiffness=-1.0), "centring_spring.stiffness"),
        (dict(fluid=None), "turns"),
        (dict(radius=0.0), "radius"),
        (
            dict(circuit=mr.MagneticCircuit(**{**CIRCUIT, "pole_length": 0.02}, fluid=FK(5, 1))),
            "mr.circuit.pole_length",
        ),
    ]
    for kw, field in cases:
        with pytest.raises(mr.ModelError) as e:
            damper(**kw)
        assert e.value.field == field, e.value
    with pytest.raises(mr.ModelError) as e:
        mr.MagneticCircuit(pole_length=0.01, fluid=mr.BHCurve.linear(0.5))
    assert e.value.field == "relative_permeability"  # the curve is checked on its own
    with pytest.raises(mr.ModelError) as e:
        mr.BHCurve.table([0, 1e3, 2e3], [0.0, 1.0, 0.9])
    assert e.value.field == "flux_density[2]"


def test_force_at_a_current_and_zero_current_is_newtonian():
    d = damper(current=1.0)
    newtonian = mr.SqueezeFilmDamper(node=0, **GEOMETRY, centring_stiffness=2.5e5)
    x, y, vx, vy = 4e-5, -6e-5, 2e-2, 1e-2
    # the current argument is the same law as the spec's current
    for current in (0.0, 0.4, 1.0):
        rebuilt = damper(current=current)
        assert np.array_equal(d.force(x, y, vx, vy, current=current), rebuilt.force(x, y, vx, vy))
        assert np.array_equal(
            d.jacobian(x, y, vx, vy, current=current), rebuilt.jacobian(x, y, vx, vy)
        )
    np.testing.assert_allclose(
        d.force(x, y, vx, vy, current=0.0), newtonian.force(x, y, vx, vy), rtol=1e-13
    )
    # the current broadcasts like the state; the MR force grows with it
    f = d.force(x, y, vx, vy, current=[0.0, 0.5, 1.0])
    assert f.shape == (3, 2) and np.all(np.diff(np.hypot(f[:, 0], f[:, 1])) > 0)
    # a bearing without a coil ignores the current
    assert np.array_equal(newtonian.force(x, y, vx, vy, current=5.0), newtonian.force(x, y, vx, vy))
    # the pressure at a current integrates (z-parabola: 2/3 L p(0)) to the film force
    th = (np.arange(4000) + 0.5) * 2 * np.pi / 4000
    p = d.pressure(x, y, vx, vy, theta=th, current=1.0) * 2 / 3 * d.length
    film = (
        -d.radius * np.array([np.sum(p * np.cos(th)), np.sum(p * np.sin(th))]) * 2 * np.pi / th.size
    )
    spring = -2.5e5 * np.array([x, y])
    no_pull = damper(current=1.0)
    no_pull.mr.magnetic_pull = False
    np.testing.assert_allclose(film + spring, no_pull.force(x, y, vx, vy), rtol=2e-3)


def test_mr_bearing_circuit_is_optional_and_changes_the_field():
    args = dict(
        radius=0.03,
        clearance=1e-4,
        viscosity=0.1,
        yield_coefficient=3.8e-6,
        yield_law="saturating",
        yield_saturation=5e4,
    )
    paper = mr_bearing(**args)
    with_circuit = mr_bearing(**args, circuit=mr.MagneticCircuit(**CIRCUIT, fluid=FK(5.5, 0.9)))
    s = (3e-5, -2e-5, 1e-3, 0.0, 200.0)
    assert paper.circuit is None
    assert not np.allclose(paper.force(*s), with_circuit.force(*s))
    # 0 A: no field either way, the same Newtonian film
    np.testing.assert_allclose(paper.force(*s, current=0.0), with_circuit.force(*s, current=0.0))


def linear_twin(rotor, c):
    """The rotor with its dampers replaced by their linear coefficients at the centre."""
    twin = rotor.model_copy(deep=True)
    twin.bearings = [
        mr.LinearBearing(
            node=b.node,
            kxx=b.centring_spring.stiffness,
            kyy=b.centring_spring.stiffness,
            cxx=c,
            cyy=c,
            support=b.support,
        )
        for b in rotor.bearings
    ]
    return twin


@pytest.mark.parametrize("on_supports", [False, True])
def test_rotor_on_dampers_rings_down_as_its_linear_model(on_supports):
    """Full-film Newtonian dampers at small orbits are linear: F = -k q - c v with the centring
    spring k and c = pi mu R L^3 / c^3 (closed form). A free decay after a small gravity drop
    (1 % of the clearance) has the frequency and damping ratio of the linear model's first mode.
    On pedestals (support masses in series with the dampers: the film acts on the relative
    motion) the first mode is 3.7 % lower and its damping ratio 14 % lower, beyond the test's
    tolerances."""
    rotor = mr.examples.mr_damper_rotor()
    rotor.disks[0].unbalance = 0.0
    rotor.gravity = 0.5
    if on_supports:
        rotor.supports = [mr.Support(mass=1.0, kxx=2e6, kyy=2e6) for _ in rotor.bearings]
    rotor.bearings = [
        mr.SqueezeFilmDamper(
            node=b.node,
            **GEOMETRY,
            film="full",
            centring_stiffness=2.5e5,
            support=k if on_supports else None,
        )
        for k, b in enumerate(rotor.bearings)
    ]

    c_film = np.pi * 0.1 * 0.035 * 0.02**3 / 5e-4**3
    mode = mr.Rotor.modal(linear_twin(rotor, c_film), 0.0).modes[0]
    ds = rotor.simulate(0.0, 0.6, 2e-4, nodes=[5])
    y = ds.y.values[:, 0]
    y_eq = linear_twin(rotor, c_film).static_equilibrium(0.0).y.values[5]
    assert abs(y[-1] - y_eq) < 0.02 * abs(y_eq)
    u = y - y_eq
    t = ds.time.values
    up = np.where((u[:-1] < 0) & (u[1:] >= 0))[0]  # upward zero crossings
    tz = t[up] - u[up] * (t[up + 1] - t[up]) / (u[up + 1] - u[up])
    period = np.mean(np.diff(tz[:6]))
    # damping ratio from the decay of the successive minima
    mins = [u[a:b].min() for a, b in zip(up[:-1], up[1:], strict=True)][:5]
    delta = np.mean(np.log(np.array(mins[:-1]) / np.array(mins[1:])))
    zeta = delta / np.sqrt(4 * np.pi**2 + delta**2)
    print(
        f"free decay: {1 / period:.3f} Hz, zeta {zeta:.4f}; linear model: "
        f"{mode.frequency_hz:.3f} Hz, zeta {mode.damping_ratio:.4f}"
    )
    assert abs(1 / period - mode.frequency_hz) < 0.01 * mode.frequency_hz
    assert abs(zeta - mode.damping_ratio) < 0.05 * mode.damping_ratio


def test_current_schedules_in_simulate():
    rotor = mr.examples.mr_damper_rotor()
    ramp = mr.CurrentRamp(start_current=0.0, end_current=1.0, start_time=0.01, end_time=0.03)
    ds = rotor.simulate(200.0, 0.04, 2e-4, nodes=[0, 5], bearing_forces=True, currents=ramp)
    t = ds.time.values
    want = np.clip((t - 0.01) / 0.02, 0, 1)
    np.testing.assert_allclose(ds.coil_current.values, np.stack([want, want], 1), atol=1e-15)
    assert list(ds.mr_device.values) == [0, 1]
    # a callable of speed is tabulated over the run's speed range; per-bearing dicts
    speed = mr.Ramp(start_speed=100.0, end_speed=300.0, start_time=0.0, end_time=0.04)
    by_speed = rotor.simulate(speed, 0.04, 2e-4, nodes=[5], currents={1: lambda w: w / 300.0})
    w = by_speed.speed.values
    np.testing.assert_allclose(by_speed.coil_current.values[:, 0], w / 300.0, rtol=1e-12)
    # the schedule reaches the force law: at 1 A from the start the response differs from 0 A
    on = rotor.simulate(200.0, 0.04, 2e-4, nodes=[5], currents=1.0)
    off = rotor.simulate(200.0, 0.04, 2e-4, nodes=[5], currents=0.0)
    assert np.max(np.abs(on.y.values - off.y.values)) > 1e-6
    # a number for every device equals the model with that nominal current
    nominal = mr.with_current(rotor, 1.0).simulate(200.0, 0.04, 2e-4, nodes=[5])
    np.testing.assert_array_equal(on.y.values, nominal.y.values)
    for currents, field in (
        ({5: 1.0}, "currents[5]"),
        ("a lot", "currents"),
        (mr.CurrentStep(0.0, float("nan"), 0.1) if False else {0: float("inf")}, "currents[0]"),
    ):
        with pytest.raises(mr.ModelError) as e:
            rotor.simulate(200.0, 0.01, 2e-4, currents=currents)
        assert e.value.field == field
    with pytest.raises(mr.ModelError) as e:
        mr.CurrentRamp(start_current=0.0, end_current=1.0, start_time=1.0, end_time=0.0)
    assert e.value.field == "end_time"
    plain = mr.examples.overhung_rotor()
    with pytest.raises(mr.ModelError, match="no MR bearing"):
        plain.simulate(100.0, 0.01, 1e-3, currents=1.0)


def test_example_run_ups_follow_the_linearized_estimate():
    """0 -> 1 A on the MR-damped example: the linearized estimate (describing function on the
    unbalance orbit, docs/mr-devices.md) gives the first critical speed 31.5 -> 54 Hz (+72 %) and
    the peak disk amplitude 92 -> 34 um (-63 %). Run-ups of 15 Hz/s: critical speeds within 12 %
    and peaks within 15 % of the estimate (the sweep delays the 0 A peak by a few Hz), the
    critical speed up by more than 40 %, the peak down by 63 +- 10 %."""
    rotor = mr.examples.mr_damper_rotor()
    out = {}
    for current in (0.0, 1.0):
        ru = mr.run_up(
            rotor,
            2 * np.pi * 15,
            2 * np.pi * 75,
            4.0,
            node=5,
            steps_per_rev=48,
            progress=False,
            currents=current,
        )
        k = int(np.argmax(ru.amplitude_y_smooth.values))
        out[current] = (ru.speed.values[k] / (2 * np.pi), ru.amplitude_y_smooth.values[k] * 1e6)
    (f0, a0), (f1, a1) = out[0.0], out[1.0]
    print(f"run-ups: 0 A {f0:.1f} Hz {a0:.1f} um; 1 A {f1:.1f} Hz {a1:.1f} um")
    assert abs(f0 / 31.5 - 1) < 0.12 and abs(f1 / 54.0 - 1) < 0.12
    assert abs(a0 / 92.0 - 1) < 0.15 and abs(a1 / 34.0 - 1) < 0.15
    assert f1 / f0 - 1 > 0.40
    assert abs((a1 / a0 - 1) + 0.63) < 0.10


def test_cli_demo_quick(tmp_path, capsys):
    assert main(["demo", "mr-damper", "--quick", "--quiet", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    for name in ("off", "on", "window", "outside"):
        assert (tmp_path / f"mr_damper_{name}.nc").exists()
    assert (tmp_path / "mr_damper.png").exists()
    import json

    merit = json.loads((tmp_path / "mr_damper.json").read_text())
    assert merit["on"]["critical_hz"] > 1.3 * merit["off"]["critical_hz"]
    assert merit["on"]["peak_um"] < 0.5 * merit["off"]["peak_um"]
    assert merit["window"]["peak_um"] < 0.5 * merit["outside"]["peak_um"]
    assert "1 A: peak" in text and "%" in text
    assert main(["demo", "--help"]) == 0  # the CLI turns --help into exit code 0
    assert "mr-damper" in capsys.readouterr().out


def test_cli_current_option(tmp_path, capsys):
    args = ["runup", "mr_damper_rotor", "--quick", "--quiet", "--end", "500", "--out"]
    assert main([*args, str(tmp_path / "a"), "--current", "1.0"]) == 0
    text = capsys.readouterr().out
    assert "largest vertical amplitude" in text
    # a model without a coil refuses a current, in one line
    code = main(
        [
            "simulate",
            "overhung_rotor",
            "--quick",
            "--quiet",
            "--current",
            "1.0",
            "--out",
            str(tmp_path / "b"),
        ]
    )
    assert code == 2
    assert "no MR bearing" in capsys.readouterr().err
