"""Waterfall (cascade) and run-up diagrams, orbits."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import _bounds as bounds
from ..provenance import carried
from .classify import spectrum
from .sweep import MAX_RECORD_REVS, MAX_STEPS_PER_REV, MAX_VALUES, SteadyOptions, bifurcation

MEASURABLE = 1e-12
"""Amplitude (m) below which a run-up shows rounding, not vibration: no peak is reported."""
RUN_UP_BYTES_PER_STEP = 64
"""Memory of one recorded step of a run-up (time, speed, angle, x, y and their copies), bytes."""
MIN_REVOLUTIONS = 2
"""Fewest shaft revolutions of a run-up: one whole revolution besides the first and the last,
which the diagram leaves out (the last is partial)."""


def waterfall(
    rotor, speeds, node: int, *, direction: str = "y", progress: bool = True, **steady
) -> xr.Dataset:
    """Spectra of the steady responses over ``speeds`` (rad/s) at ``node``.

    The records span whole revolutions, so the spectral lines fall on orders k / record_revs of
    the speed (``record_revs`` >= 2, ``trace_per_rev`` >= 5: the 0.5x and 2x lines). The speeds
    are sorted (increasing) and must be distinct and nonzero. Returns an ``xarray.Dataset`` over
    (speed, order) with the amplitude (m) and the frequency (Hz) of every bin, the 0.5x, 1x and
    2x amplitudes per speed, and the dominant subsynchronous component (order and amplitude)
    per speed. ``steady`` keywords go to :func:`mrrotor.bifurcation` (``transient_revs``,
    ``record_revs``, ...). Ctrl-C stops and
    returns the speeds computed so far (``attrs["interrupted"]`` 1).
    """
    bounds.choice("direction", direction, ("x", "y"))
    node = bounds.node_index(rotor, node)
    speeds = bounds.values("speeds", speeds, MAX_VALUES, unit="rad/s")
    for i, w in enumerate(speeds):
        bounds.speed(f"speeds[{i}]", float(w))
        if w == 0:
            raise bounds.bad(f"speeds[{i}]", 0.0, "a steady state needs a nonzero speed")
    # a diagram over increasing speed, whatever order the speeds come in (each point of a
    # waterfall starts at rest: the order changes nothing else)
    speeds = np.sort(speeds)
    if np.any(np.diff(speeds) == 0):
        w = float(speeds[np.argmax(np.diff(speeds) == 0)])
        raise bounds.bad("speeds", w, "appears twice: a waterfall needs distinct speeds")
    # the spectrum's lines lie at orders k / record_revs up to trace_per_rev / 2: a waterfall
    # needs a subsynchronous line (record_revs >= 2) and the 2x line (trace_per_rev >= 5)
    opts = steady.get("options") or SteadyOptions()
    bounds.whole(
        "record_revs",
        steady.get("record_revs", getattr(opts, "record_revs", 64)),
        2,
        MAX_RECORD_REVS,
    )
    bounds.whole(
        "trace_per_rev",
        steady.get("trace_per_rev", getattr(opts, "trace_per_rev", 32)),
        5,
        MAX_STEPS_PER_REV,
    )
    ds = bifurcation(rotor, "speed", speeds, node=node, progress=progress, **steady)
    trace = ds[f"trace_{direction}"].values
    per_rev = int(round(1.0 / float(ds.trace_time.values[1] - ds.trace_time.values[0])))
    n = trace.shape[1]
    orders = np.fft.rfftfreq(n, 1.0 / per_rev)  # in multiples of the speed
    amp = np.full((speeds.size, orders.size), np.nan)
    for i in range(speeds.size):
        if ds.error.values[i] == "" and np.all(np.isfinite(trace[i])):
            amp[i] = spectrum(trace[i], 1.0 / per_rev)[1]

    def at(order):
        j = int(np.argmin(np.abs(orders - order)))
        return amp[:, j]

    sub = orders < 0.95
    sub[0] = False
    j_sub = np.where(sub)[0]
    k = np.nanargmax(np.where(np.isfinite(amp[:, j_sub]), amp[:, j_sub], -1), axis=1)
    out = xr.Dataset(
        {
            "amplitude": (("speed", "order"), amp, {"units": "m"}),
            "frequency_hz": (
                ("speed", "order"),
                speeds[:, None] * orders[None, :] / (2 * np.pi),
                {"units": "Hz"},
            ),
            "amplitude_0.5x": ("speed", at(0.5), {"units": "m"}),
            "amplitude_1x": ("speed", at(1.0), {"units": "m"}),
            "amplitude_2x": ("speed", at(2.0), {"units": "m"}),
            "subsynchronous_order": ("speed", orders[j_sub][k]),
            "subsynchronous_amplitude": (
                "speed",
                amp[np.arange(speeds.size), j_sub[k]],
                {"units": "m"},
            ),
            "regime": ("speed", ds.regime.values),
            "error": ("speed", ds.error.values),
        },
        coords={"speed": ("speed", speeds, {"units": "rad/s"}), "order": orders},
        attrs={
            "node": int(node),
            "direction": direction,
            "model": ds.attrs["model"],
            # Ctrl-C: the speeds not computed have no spectrum (regime "not computed")
            "interrupted": int(ds.attrs.get("interrupted", 0)),
            **carried(ds.attrs),
        },
    )
    return out


def run_up(
    rotor,
    start_speed: float,
    end_speed: float,
    duration: float,
    node: int,
    *,
    steps_per_rev: int = 128,
    initial="equilibrium",
    progress: bool = True,
    partial_ok: bool = False,
    smooth_revs: int | None = None,
    **simulate_kw,
) -> xr.Dataset:
    """Response under a linear speed ramp from ``start_speed`` to ``end_speed`` (rad/s) over
    ``duration`` (s): the amplitude (half peak-to-peak over each revolution) of x and y at
    ``node`` against the speed, and the speed of the largest amplitude. The speeds are >= 0 and
    differ (a run-down ends at a lower speed), and the ramp turns the shaft at least
    :data:`MIN_REVOLUTIONS` times.

    The step is ``2 pi / (max speed * steps_per_rev)``, fixed over the run (``steps_per_rev``
    8..65536; the run's recorded steps must fit in memory). With ``partial_ok`` a run that fails
    (e.g. journal contact) returns the diagram up to the failure, with the reason in
    ``attrs["error"]``; otherwise :class:`mrrotor.SimulationError` is raised.

    The amplitude of each revolution is also given smoothed (``amplitude_y_smooth``,
    :func:`smoothed` over ``smooth_revs`` revolutions, default about 1 % of the revolutions of
    the run, at least 5), which removes the beat of a start transient and the alternation from a
    component near half the speed without shifting a resonance peak; the speed of the largest
    smoothed amplitude is ``attrs["peak_speed_y"]``, and ``attrs["peak_interior_y"]`` says
    whether it is a measurable peak (above a picometre) inside the ramp (a peak at an end of
    the ramp is no critical speed). Ctrl-C stops the run and returns the diagram up to the
    speed reached (``attrs["interrupted"]`` 1).
    """
    from ..errors import SimulationError
    from .simulate import Ramp

    start_speed = bounds.speed("start_speed", start_speed, low=0.0)
    end_speed = bounds.speed("end_speed", end_speed, low=0.0)
    if end_speed == start_speed:
        raise bounds.bad(
            "end_speed", end_speed, "must differ from start_speed (a run-up changes the speed)"
        )
    duration = bounds.positive("duration", duration, "s")
    node = bounds.node_index(rotor, node)
    steps_per_rev = bounds.whole("steps_per_rev", steps_per_rev, 8, MAX_STEPS_PER_REV)
    progress = bounds.flag("progress", progress)
    partial_ok = bounds.flag("partial_ok", partial_ok)
    if simulate_kw.get("currents") is not None:  # checked with the other options, not after
        from .simulate import current_schedules

        current_schedules(rotor, simulate_kw["currents"], max(start_speed, end_speed))
    if smooth_revs is not None:
        smooth_revs = bounds.whole("smooth_revs", smooth_revs, 1, 100_001)
    # the diagram has one point per whole revolution; the first and the last are partial
    revolutions = 0.5 * (start_speed + end_speed) * duration / (2 * np.pi)
    if revolutions < MIN_REVOLUTIONS:
        raise bounds.bad(
            "duration",
            duration,
            f"the ramp turns the shaft {revolutions:.3g} times: a run-up diagram needs at least "
            f"{MIN_REVOLUTIONS} revolutions (a longer duration or higher speeds)",
        )
    top = max(start_speed, end_speed)
    dt = 2 * np.pi / (top * steps_per_rev)
    bounds.memory(
        f"a run-up of {duration / dt:.3g} steps",
        duration / dt * RUN_UP_BYTES_PER_STEP,
        "use a shorter duration, a lower end speed or fewer steps_per_rev",
        name="duration",
    )
    ramp = Ramp(start_speed=start_speed, end_speed=end_speed, start_time=0.0, end_time=duration)
    error = ""
    try:
        ds = rotor.simulate(
            ramp, duration, dt, initial=initial, nodes=[node], progress=progress, **simulate_kw
        )
    except SimulationError as e:
        if not partial_ok:
            raise
        ds, error = e.result, str(e)
    w, ax, ay, xm, ym = _per_revolution(ds)
    if w.size == 0 and not error:
        raise bounds.bad("duration", duration, "the run holds no whole revolution of the shaft")
    if smooth_revs is None:
        smooth_revs = max(5, int(0.01 * w.size))
    out = xr.Dataset(
        {
            "amplitude_x": ("speed", ax, {"units": "m"}),
            "amplitude_y": ("speed", ay, {"units": "m"}),
            "amplitude_x_smooth": ("speed", smoothed(ax, smooth_revs), {"units": "m"}),
            "amplitude_y_smooth": ("speed", smoothed(ay, smooth_revs), {"units": "m"}),
            "mean_x": ("speed", np.array(xm), {"units": "m"}),
            "mean_y": ("speed", np.array(ym), {"units": "m"}),
        },
        coords={"speed": ("speed", w, {"units": "rad/s"})},
        attrs={
            "node": int(node),
            "duration": float(duration),
            "model": ds.attrs["model"],
            "error": error,
            "smooth_revs": int(smooth_revs),
            # Ctrl-C: the diagram up to the speed reached
            "interrupted": int(bool(ds.attrs.get("interrupted", False))),
            **carried(ds.attrs, steps_per_rev=steps_per_rev),
        },
    )
    if w.size:
        for d in ("x", "y"):
            smooth = out[f"amplitude_{d}_smooth"].values
            out.attrs[f"peak_speed_{d}"] = float(w[int(np.argmax(smooth))])
            # below a picometre a "peak" is the integrator's rounding, not a vibration
            measurable = float(np.max(smooth)) > MEASURABLE
            out.attrs[f"peak_interior_{d}"] = int(measurable and interior_peak(smooth))
    return out


def _per_revolution(ds: xr.Dataset):
    """Mean speed, half peak-to-peak x and y and mean x and y over every whole revolution of a
    run (the samples grouped by the revolution the shaft angle is in, in one pass)."""
    rev = np.floor(ds.phi.values / (2 * np.pi)).astype(np.int64)
    if rev.size == 0:
        return (np.zeros(0),) * 5
    order = np.argsort(rev, kind="stable")  # already sorted for a ramp up
    r = rev[order]
    starts = np.flatnonzero(np.r_[True, r[1:] != r[:-1]])
    count = np.diff(np.r_[starts, r.size])
    whole = (r[starts] > 0) & (r[starts] < r[-1])  # the first and the last may be partial

    def reduce(ufunc, a):
        return ufunc.reduceat(np.asarray(a)[order], starts)[whole]

    def mean(a):
        return reduce(np.add, a) / count[whole]

    x, y = ds.x.values[:, 0], ds.y.values[:, 0]
    half_range = [0.5 * (reduce(np.maximum, a) - reduce(np.minimum, a)) for a in (x, y)]
    return mean(ds.speed.values), half_range[0], half_range[1], mean(x), mean(y)


def running_median(a: np.ndarray, width: int) -> np.ndarray:
    """Running median over ``width`` samples (made odd), the window shrunk at the ends."""
    a = np.asarray(a, dtype=float)
    half = max(int(width) // 2, 0)
    if a.size == 0 or half == 0:
        return a.copy()
    from numpy.lib.stride_tricks import sliding_window_view

    padded = np.pad(a, half, mode="edge")
    return np.median(sliding_window_view(padded, 2 * half + 1), axis=1)


def smoothed(a: np.ndarray, width: int) -> np.ndarray:
    """Running median over ``width`` samples (rejects isolated spikes), then a running mean over
    an even number of samples (cancels a period-2 alternation, which a median keeps)."""
    m = running_median(a, width)
    if m.size < 2:
        return m
    even = max(2, 2 * (int(width) // 2))
    kernel = np.ones(even) / even
    # mean over samples k - even/2 .. k + even/2 - 1: centred to half a sample
    padded = np.pad(m, (even // 2, even // 2 - 1), mode="edge")
    return np.convolve(padded, kernel, mode="valid")


def interior_peak(a: np.ndarray, margin: float = 0.02, prominence: float = 1.2) -> bool:
    """Whether the largest value of ``a`` is a peak inside the range: not within ``margin`` of
    either end, and at least ``prominence`` times the lowest value on each side of it (the
    curve falls on both sides: a curve that still rises at an end of the range has no peak)."""
    a = np.asarray(a, dtype=float)
    if a.size < 5 or not np.any(np.isfinite(a)):
        return False
    k = int(np.nanargmax(a))
    m = max(1, int(margin * a.size))
    if k < m or k >= a.size - m:
        return False
    return bool(
        a[k] >= prominence * np.nanmin(a[:k]) and a[k] >= prominence * np.nanmin(a[k + 1 :])
    )
