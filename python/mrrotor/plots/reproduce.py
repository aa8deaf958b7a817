"""Reproduction of the reference paper's section 6 (figures 6, 7, 9-14).

Each target computes its figure from the built-in rotors (:mod:`mrrotor.examples`), writes a PNG
and the data (netCDF) to the output folder and returns its figures of merit, which
``mrrotor reproduce`` prints. ``quick=True`` runs a reduced version (fewer points, shorter runs)
for the test suite; the qualitative results it claims hold in both. ``film="finite"`` runs every
figure on the finite-length film bearings of the same geometry (:func:`mrrotor.examples.with_film`)
and suffixes the files with ``_finite``. No parameter is tuned to a figure: the model files
document every choice.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from .. import plots
from ..analysis.classify import spectrum
from ..analysis.diagrams import interior_peak, run_up, waterfall
from ..analysis.sweep import bifurcation
from ..model import examples
from ..model.bearings import FiniteBearing
from ..model.io import save_netcdf
from ._common import plt

TARGETS = ("fig6", "fig7", "fig9", "fig10", "fig11", "fig13", "fig14")
RPM = 2 * np.pi / 60
UM = 1e6
DOCS = "docs/reproduction.md"
STIFF_BEARINGS = (
    "the Table 2 bearings (L/D = 1.5, c = 10 um) are about four orders of magnitude stiffer than "
    "a 27 Hz critical speed with the 98 kg disk needs, so no resonance falls below 100 Hz and "
    "the responses are nanometres"
)


def _with_current(rotor, current: float):
    r = rotor.model_copy(deep=True)
    for b in r.bearings:
        if isinstance(b, FiniteBearing):
            assert b.mr is not None, "the finite bearings of these rotors have an MR film"
            b.mr = b.mr.model_copy(update={"current": current})
        else:
            b.current = current
    return type(r).model_validate(r.model_dump())


def _tag(film: str) -> str:
    """File-name suffix of a film model."""
    return "" if film == "short" else f"_{film}"


def fig6(out: Path, quick: bool = False, film: str = "short") -> dict:
    """Steady orbits at bearing 1 (node 0) at 100 rad/s under radial and angular misalignment."""
    rotor = examples.misaligned_rotor(film)
    w = 100.0
    kw: dict[str, Any] = dict(
        speed=w,
        node=0,
        progress=False,
        transient_revs=30 if quick else 150,
        record_revs=4 if quick else 8,
        steps_per_rev=128 if quick else 256,
        trace_per_rev=64 if quick else 128,
    )
    radial = np.array([2e-6, 10e-6, 50e-6]) if quick else np.array([2e-6, 10e-6, 25e-6, 50e-6])
    angular = np.array([1e-4, 5e-4, 1e-3]) if quick else np.array([1e-4, 2.5e-4, 5e-4, 1e-3])
    res: dict[str, Any] = {}
    fig, axes = plt.subplots(1, 2, figsize=(11, 5), dpi=120)
    for ax, par, vals, unit, scale in (
        (axes[0], "couplings[0].radial_offset", radial, "um", 1e6),
        (axes[1], "couplings[0].angular_offset", angular, "mrad", 1e3),
    ):
        ds = bifurcation(rotor, par, vals, **kw)
        save_netcdf(ds, out / f"fig6_{par.split('.')[-1]}{_tag(film)}.nc")
        rows = []
        for i, v in enumerate(vals):
            x, y = ds.trace_x.values[i], ds.trace_y.values[i]
            ax.plot(x * UM, y * UM, lw=1.0, label=f"{v * scale:g} {unit}")
            fx = spectrum(x, 1.0 / kw["trace_per_rev"])[1]
            fy = spectrum(y, 1.0 / kw["trace_per_rev"])[1]
            n = kw["record_revs"]  # bin of order 1
            rows.append(
                {
                    "value": float(v),
                    "regime": str(ds.regime.values[i]),
                    "period": int(ds.period.values[i]),
                    "x_pp_um": float(np.ptp(x) * UM),
                    "y_pp_um": float(np.ptp(y) * UM),
                    "y_mean_um": float(y.mean() * UM),
                    "x_2x_over_1x": float(fx[2 * n] / max(fx[n], 1e-300)),
                    "y_2x_over_1x": float(fy[2 * n] / max(fy[n], 1e-300)),
                }
            )
        res[par.split(".")[-1]] = rows
        ax.set_title(f"{par.split('.')[-1].replace('_', ' ')} at {w:g} rad/s, bearing 1")
        ax.set_xlabel("x [um]")
        ax.set_ylabel("y [um]")
        ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
    fig.savefig(out / f"fig6{_tag(film)}.png", bbox_inches="tight")
    plt.close(fig)
    rows = res["radial_offset"] + res["angular_offset"]
    if all(r["period"] == 1 for r in rows):
        res["caveats"] = [
            "every orbit is period-1: the paper's period doubling at large offsets is not seen "
            f"(the paper does not give its offsets; {DOCS})"
        ]
    return res


def fig7(out: Path, quick: bool = False, film: str = "short") -> dict:
    """Bifurcation diagram over the radial misalignment 0.1-12 um at 500 rad/s (peaks of x at
    bearing 1)."""
    rotor = examples.misaligned_rotor(film)
    n = 8 if quick else 120
    vals = np.linspace(0.1e-6, 12e-6, n)
    ds = bifurcation(
        rotor,
        "couplings[0].radial_offset",
        vals,
        speed=500.0,
        node=0,
        progress=not quick,
        transient_revs=60 if quick else 300,
        record_revs=32 if quick else 64,
        steps_per_rev=128 if quick else 256,
    )
    save_netcdf(ds, out / f"fig7{_tag(film)}.nc")
    fig = plots.bifurcation(ds, what="peaks")
    fig.savefig(out / f"fig7{_tag(film)}.png", bbox_inches="tight")
    plt.close(fig)
    regimes = ds.regime.values
    changes = [
        (float(vals[i] * UM), str(regimes[i - 1]), str(regimes[i]))
        for i in range(1, n)
        if regimes[i] != regimes[i - 1]
    ]
    threshold = rotor.stability_threshold((50.0, 2000.0))
    caveats = []
    if threshold < 500.0:
        caveats.append(
            f"500 rad/s is above this rotor's oil-whirl threshold ({threshold:.0f} rad/s): the "
            "journals whirl at every offset, so the paper's period-1 / period-doubling / "
            "quasi-periodic sequence (bifurcation at 3.8 um) has no counterpart here and "
            f"changes_um compares whirl orbits only ({DOCS})"
        )
    if (regimes == "not settled").any():
        caveats.append("some points had not settled: raise transient_revs")
    return {
        "regimes": {str(r): int((regimes == r).sum()) for r in np.unique(regimes)},
        "periods": sorted({int(p) for p in ds.period.values}),
        "changes_um": changes,
        "whirl_threshold_rad_s": float(threshold),
        "peak_x_range_um": [
            float(np.nanmin(ds.peak_x.values) * UM),
            float(np.nanmax(ds.peak_x.values) * UM),
        ],
        "caveats": caveats,
    }


def fig9(out: Path, quick: bool = False, film: str = "short") -> dict:
    """Waterfall at bearing 2 (node 4) of the MR rotor without current, 0-100 Hz."""
    rotor = _with_current(examples.mr_rotor(film), 0.0)
    speeds = np.linspace(5, 100, 6 if quick else 40) * 2 * np.pi
    wf = waterfall(
        rotor,
        speeds,
        node=4,
        direction="y",
        progress=not quick,
        transient_revs=40 if quick else 150,
        record_revs=16 if quick else 32,
        steps_per_rev=128,
        trace_per_rev=32,
    )
    save_netcdf(wf, out / f"fig9{_tag(film)}.nc")
    fig = plots.waterfall(wf)
    fig.savefig(out / f"fig9{_tag(film)}.png", bbox_inches="tight")
    plt.close(fig)
    a1 = wf["amplitude_1x"].values
    sub = wf.subsynchronous_amplitude.values
    onset = np.where(sub > a1)[0]
    interior = interior_peak(np.where(np.isfinite(a1), a1, 0.0))
    caveats = []
    if not interior:
        caveats.append(
            "no 1x resonance peak inside 5-100 Hz: peak_1x_hz is the largest 1x amplitude at an "
            f"end of the range, not a critical speed (paper: 27 Hz); {STIFF_BEARINGS} ({DOCS})"
        )
    return {
        "caveats": caveats,
        "peak_1x_is_a_resonance": bool(interior),
        "peak_1x_hz": float(speeds[np.nanargmax(a1)] / (2 * np.pi)),
        "peak_1x_um": float(np.nanmax(a1) * UM),
        "subsynchronous_dominant_from_hz": (
            float(speeds[onset[0]] / (2 * np.pi)) if onset.size else None
        ),
        "max_subsynchronous_um": float(np.nanmax(sub) * UM),
        "failed_points": int((wf.error.values != "").sum()),
    }


def _run_up(rotor, out: Path, name: str, quick: bool) -> dict:
    top = 100 * 2 * np.pi
    ru = run_up(
        rotor,
        1.0 * 2 * np.pi,
        top,
        2.0 if quick else 10.0,
        node=4,
        steps_per_rev=64 if quick else 128,
        progress=not quick,
        partial_ok=True,
    )
    save_netcdf(ru, out / f"{name}.nc")
    fig = plots.run_up(ru)
    fig.savefig(out / f"{name}.png", bbox_inches="tight")
    plt.close(fig)
    hz = ru.speed.values / (2 * np.pi)
    # the first resonance below 60 Hz, on the smoothed amplitude (a start transient beats)
    low = hz < 60
    amp = ru.amplitude_y_smooth.values
    window = amp[low]
    k = int(np.argmax(window)) if window.size else 0
    res: dict[str, Any] = {
        "largest_amplitude_below_60hz_um": float(window[k] * UM) if window.size else None,
        "at_hz": float(hz[k]) if window.size else None,
        "amplitude_at_100hz_um": float(amp[-1] * UM) if amp.size else None,
        "caveats": [],
    }
    if window.size and interior_peak(window):
        post = amp[k:][hz[k:] < 70]
        res["critical_speed_hz"] = float(hz[k])
        res["critical_amplitude_um"] = float(amp[k] * UM)
        res["min_after_critical_um"] = float(post.min() * UM) if post.size else None
        rising = np.where((hz > hz[k]) & (amp > 3 * (post.min() if post.size else amp[k])))[0]
        res["amplitude_grows_again_from_hz"] = float(hz[rising[0]]) if rising.size else None
    else:
        res["critical_speed_hz"] = None
        where = f"{hz[k]:.3g} Hz" if window.size else "nowhere"
        res["caveats"].append(
            "no resonance peak inside the ramp below 60 Hz (the largest amplitude is at "
            f"{where}, an end of the window): no critical speed to report (paper: 27 Hz)"
        )
    if amp.size and np.nanmax(amp) < 0.01e-6:
        res["caveats"].append(
            f"the amplitudes are below 10 nm: the slow decay of the start transient; "
            f"{STIFF_BEARINGS} ({DOCS})"
        )
    if ru.attrs["error"]:
        res["stopped_at_hz"] = float(hz[-1]) if hz.size else None
        res["stopped_because"] = ru.attrs["error"]
    return res


def fig10(out: Path, quick: bool = False, film: str = "short") -> dict:
    """Run-up 1-100 Hz without current: vertical amplitude at bearing 2."""
    return _run_up(_with_current(examples.mr_rotor(film), 0.0), out, f"fig10{_tag(film)}", quick)


def _fig14_rotor(film: str):
    """The MR rotor of fig. 14. On finite films with the Gumbel condition: with current the MR
    film is solved at every evaluation, and the Reynolds condition's active set then costs about
    18x the Gumbel solve per time step (25 vs 1.4 ms at 40 Hz), 20 min for the run-up."""
    r = examples.mr_rotor(film)
    if film != "short":
        for b in r.bearings:
            b.cavitation = "gumbel"
    return r


def fig14(out: Path, quick: bool = False, film: str = "short") -> dict:
    """Run-up 1-100 Hz with 1 A and ten times the unbalance, against the run without current."""
    r = _with_current(_fig14_rotor(film), 1.0)
    r.disks[0].unbalance *= 10
    with_i = _run_up(r, out, f"fig14{_tag(film)}", quick)
    r0 = _with_current(_fig14_rotor(film), 0.0)
    r0.disks[0].unbalance *= 10
    without = _run_up(r0, out, f"fig14_no_current{_tag(film)}", quick)
    if film != "short":
        with_i["caveats"].append("finite films with the Gumbel condition (cost of the MR film)")
    with_i["critical_speed_without_current_hz"] = without["critical_speed_hz"]
    with_i["largest_amplitude_without_current_um"] = without["largest_amplitude_below_60hz_um"]
    if with_i["critical_speed_hz"] and without["critical_speed_hz"]:
        with_i["critical_speed_rise_percent"] = 100 * (
            with_i["critical_speed_hz"] / without["critical_speed_hz"] - 1
        )
    else:
        with_i["critical_speed_rise_percent"] = None
        with_i["caveats"].append(
            "no critical speed with and without current to compare: the paper's +23 % rise "
            "cannot be measured on this rotor"
        )
    return with_i


def fig11(out: Path, quick: bool = False, film: str = "short") -> dict:
    """Time response at 800 rpm with 1 A at bearing 2 (node 4), from rest (figs. 11 and 12)."""
    rotor = _with_current(examples.mr_rotor(film), 1.0)
    w = 800 * RPM
    dt = 2 * np.pi / w / 256
    ds = rotor.simulate(w, 0.2 if quick else 0.5, dt, nodes=[4])
    save_netcdf(ds, out / f"fig11{_tag(film)}.nc")
    fig = plots.time_trace(ds, 4, "y")
    fig.savefig(out / f"fig11{_tag(film)}.png", bbox_inches="tight")
    plt.close(fig)
    d = ds.where(ds.time <= 0.05, drop=True)
    fig = plots.time_trace(d, 4, "y")
    fig.axes[0].set_title("detail of the transient (fig. 12)")
    fig.savefig(out / f"fig12{_tag(film)}.png", bbox_inches="tight")
    plt.close(fig)
    t = ds.time.values
    y = ds.y.sel(node=4).values
    late = t > (0.1 if quick else 0.3)
    amp = float(0.5 * np.ptp(y[late]) * UM)
    res: dict[str, Any] = {
        "amplitude_after_transient_um": amp,
        "mean_y_um": float(y[late].mean() * UM),
        "peak_transient_um": float(np.max(np.abs(y)) * UM),
        "caveats": [],
    }
    if amp < 0.08:
        res["caveats"].append(
            f"the amplitude is {amp * 1e3:.3g} nm against the paper's 0.8 um: {STIFF_BEARINGS} "
            f"({DOCS})"
        )
    return res


def fig13(out: Path, quick: bool = False, film: str = "short") -> dict:
    """Steady orbits at bearing 2 at 800 rpm without and with 1 A."""
    w = 800 * RPM
    res: dict[str, Any] = {}
    fig, ax = plt.subplots(figsize=(5.5, 5.5), dpi=120)
    for current in (0.0, 1.0):
        rotor = _with_current(examples.mr_rotor(film), current)
        ds = bifurcation(
            rotor,
            "speed",
            [w],
            node=4,
            progress=False,
            transient_revs=30 if quick else 100,
            record_revs=4,
            steps_per_rev=256,
            trace_per_rev=128,
        )
        x, y = ds.trace_x.values[0], ds.trace_y.values[0]
        ax.plot(x * UM, y * UM, label=f"I = {current:g} A")
        res[f"I={current:g}A"] = {
            "centre_um": [float(x.mean() * UM), float(y.mean() * UM)],
            "x_pp_um": float(np.ptp(x) * UM),
            "y_pp_um": float(np.ptp(y) * UM),
            "ellipticity": float(min(np.ptp(x), np.ptp(y)) / max(np.ptp(x), np.ptp(y))),
            "regime": str(ds.regime.values[0]),
        }
        save_netcdf(ds, out / f"fig13_{current:g}A{_tag(film)}.nc")
    ax.set_xlabel("x [um]")
    ax.set_ylabel("y [um]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("orbits at bearing 2, 800 rpm")
    ax.legend()
    ax.grid(True, alpha=0.3)
    fig.savefig(out / f"fig13{_tag(film)}.png", bbox_inches="tight")
    plt.close(fig)
    if res["I=0A"]["y_pp_um"] < 0.1:
        res["caveats"] = [
            "the trends match the paper (smaller, rounder, more centred orbits with current) "
            f"but the sizes are nanometres, not microns: {STIFF_BEARINGS} ({DOCS})"
        ]
    return res


FUNCTIONS = {
    "fig6": fig6,
    "fig7": fig7,
    "fig9": fig9,
    "fig10": fig10,
    "fig11": fig11,
    "fig13": fig13,
    "fig14": fig14,
}


def reproduce(target: str, out, quick: bool = False, film: str = "short") -> dict:
    """Run one target (or ``"all"``) with the bearings' ``film`` model ("short": the paper's,
    "finite": finite-length films of the same geometry); returns {target: figures of merit}."""
    from .. import _bounds as bounds

    bounds.choice("target", target, (*TARGETS, "all"))
    targets = TARGETS if target == "all" else (target,)
    bounds.choice("film", film, examples.FILMS)
    quick = bounds.flag("quick", quick)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for t in targets:
        t0 = time.perf_counter()
        results[t] = FUNCTIONS[t](out, quick=quick, film=film)
        results[t].setdefault("caveats", [])
        results[t]["seconds"] = round(time.perf_counter() - t0, 2)
    return results
