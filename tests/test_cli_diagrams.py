"""Waterfall, run-up and the command line."""

import numpy as np
import pytest
import xarray as xr
from rotors import FAST, journal_rotor

import mrrotor as mr
from mrrotor.cli import main


def test_waterfall_shows_half_speed_whirl_above_threshold():
    r = journal_rotor()
    threshold = r.stability_threshold((10.0, 3000.0))
    speeds = [0.6 * threshold, 1.4 * threshold]
    wf = mr.waterfall(r, speeds, node=2, progress=False, **{**FAST, "transient_revs": 150})
    below, above = wf.subsynchronous_amplitude.values
    assert above > 10 * below
    # oil whirl: the dominant subsynchronous line sits a little below half the speed
    assert 0.35 <= wf.subsynchronous_order.values[1] <= 0.5
    assert wf["amplitude_1x"].values[0] > 0


def test_run_up_peaks_near_the_critical_speed():
    r = journal_rotor()
    r.bearings = [
        mr.LinearBearing(node=0, kxx=2e5, kyy=2e5, cxx=20, cyy=20),
        mr.LinearBearing(node=4, kxx=2e5, kyy=2e5, cxx=20, cyy=20),
    ]
    crit = r.campbell(np.linspace(0, 600, 61), n_modes=2)["critical_speeds_1x"].values[0]
    ru = mr.run_up(r, 0.5 * crit, 1.5 * crit, 12.0, node=2, progress=False, initial=None)
    # a slow ramp passes the resonance a little late (the lag grows with the acceleration)
    assert ru.attrs["peak_speed_y"] == pytest.approx(crit, rel=0.03)
    assert ru.attrs["peak_speed_y"] > crit


def test_cli_help_and_errors(capsys):
    assert main(["--help"]) == 0
    assert "campbell" in capsys.readouterr().out
    for cmd in ("campbell", "simulate", "sweep", "plot", "waterfall", "runup", "reproduce"):
        assert main([cmd, "--help"]) == 0
    assert main(["sweep", "misaligned_rotor", "--parameter", "speed", "--values", "1:2"]) == 2
    assert "--values" in capsys.readouterr().err
    assert main(["campbell", "no_such_model"]) == 2
    assert "neither a file nor a built-in" in capsys.readouterr().err


def test_cli_campbell_and_simulate(tmp_path, capsys):
    assert main(["campbell", "overhung_rotor", "--out", str(tmp_path), "--points", "11"]) == 0
    assert (tmp_path / "campbell.png").stat().st_size > 1000
    camp = xr.open_dataset(tmp_path / "campbell.nc", engine="h5netcdf")
    assert camp.frequency_hz.shape == (11, 8)
    out = tmp_path / "sim"
    assert (
        main(
            [
                "simulate",
                "overhung_rotor",
                "--speed",
                "3000",
                "--rpm",
                "--duration",
                "0.02",
                "--dt",
                "1e-4",
                "--nodes",
                "16",
                "--out",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )
    ds = xr.open_dataset(out / "simulation.nc", engine="h5netcdf")
    assert ds.speed.values[0] == pytest.approx(3000 * 2 * np.pi / 60)
    assert main(["plot", str(out / "simulation.nc"), "--out", str(tmp_path / "p")]) == 0
    assert (tmp_path / "p" / "simulation.png").exists()


def test_plots_render(tmp_path):
    from mrrotor import plots

    r = journal_rotor()
    ds = r.simulate(300.0, 0.2, 2e-4, nodes=[2], initial="equilibrium")
    for name, fig in (
        ("orbit", plots.orbit(ds, 2)),
        ("trace", plots.time_trace(ds, 2)),
        ("full", plots.full_spectrum(ds, 2)),
        ("spec", plots.spectrum_plot(*mr.analysis.spectrum(ds.y.values[:, 0], 2e-4))),
    ):
        fig.savefig(tmp_path / f"{name}.png")
        assert (tmp_path / f"{name}.png").stat().st_size > 5000


def test_cli_waterfall_and_runup(tmp_path):
    wf = tmp_path / "wf"
    assert (
        main(
            [
                "waterfall",
                "overhung_rotor",
                "--speeds",
                "100:300:3",
                "--node",
                "16",
                "--transient-revs",
                "20",
                "--record-revs",
                "8",
                "--out",
                str(wf),
                "--quiet",
            ]
        )
        == 0
    )
    assert xr.open_dataset(wf / "waterfall.nc", engine="h5netcdf").amplitude.shape[0] == 3
    ru = tmp_path / "ru"
    assert (
        main(
            [
                "runup",
                "overhung_rotor",
                "--start",
                "10",
                "--end",
                "300",
                "--duration",
                "0.5",
                "--node",
                "16",
                "--out",
                str(ru),
                "--quiet",
            ]
        )
        == 0
    )
    assert (ru / "runup.png").exists()


def test_smoothed_run_up_amplitude_keeps_the_peak_and_drops_the_alternation():
    from mrrotor.analysis.diagrams import interior_peak, smoothed

    k = np.arange(400)
    resonance = 1.0 / np.sqrt((1 - (k / 250) ** 2) ** 2 + (2 * 0.05 * k / 250) ** 2)
    alternating = resonance + 0.5 * (-1.0) ** k  # a component near half the speed
    s = smoothed(alternating, 9)
    assert abs(int(np.argmax(s)) - int(np.argmax(resonance))) <= 1
    away = (k > 10) & (np.abs(k - 250) > 60) & (k < 390)
    assert np.max(np.abs(s - resonance)[away]) < 0.05  # the +-0.5 alternation is gone
    assert interior_peak(s)
    rising = np.linspace(1, 2, 100) + 0.3 * (-1.0) ** np.arange(100)
    assert not interior_peak(smoothed(rising, 5))  # rises to the end of the window
    assert not interior_peak(np.linspace(2, 1, 100))  # falls from the start
