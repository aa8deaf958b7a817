"""Sweeps of steady responses: bifurcation diagrams over any model parameter.

Each point is a steady response (transient discarded, whole revolutions recorded) computed in the
Rust core; independent points run in parallel there (rayon, GIL released), one batch per call so
that progress and Ctrl-C work between batches. With ``store=`` every finished point is written to
a Zarr store at once: a killed sweep loses nothing finished, and the same call resumes it. With
``client=`` (a ``dask.distributed.Client``) the batches run on the cluster; results are identical.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, replace

import numpy as np
import xarray as xr

from .. import _bounds as bounds
from .. import _core
from .._extras import prepare_results, require
from ..provenance import provenance, steady_dt
from .classify import REGIMES, classify
from .params import get_parameter, with_parameter
from .store import (
    Point,
    ResultTable,
    StoreError,
    _quiet_zarr,
    check_store,
    fingerprint,
    read_store,
    table_bytes,
    table_shapes,
)

MAX_TRANSIENT_REVS = 1_000_000
MAX_RECORD_REVS = 100_000
MAX_STEPS_PER_REV = 65_536
MAX_HALVINGS = 30
MAX_VALUES = 1_000_000
MAX_BATCH = 100_000
MAX_THREADS = 1024
CORE_BYTES_PER_STEP = 100
"""Memory the core holds per recorded step of a point in flight (time, angle, speed, x, y and
their velocities, and the columns sampled from them), bytes."""


@dataclass(frozen=True)
class SteadyOptions:
    """How each steady point is computed."""

    transient_revs: int = 200
    """revolutions integrated and discarded"""
    record_revs: int = 64
    """revolutions recorded: one section point each"""
    steps_per_rev: int = 256
    """time steps per revolution"""
    trace_per_rev: int = 32
    """samples per revolution kept for spectra (divides steps_per_rev)"""
    section_angle: float = 0.0
    """shaft angle of the Poincare section, rad"""
    tolerance: float = 1e-10
    """Newton increment tolerance relative to the clearance"""
    max_halvings: int = 6
    rho_inf: float = 1.0
    """spectral radius at infinite step of the generalized-alpha method, in [0, 1] (1: average
    acceleration, the default)"""

    def validate(self) -> SteadyOptions:
        """These options checked (whole numbers in their ranges, finite values) and normalized
        (ints, the section angle reduced to [0, 2 pi)); raises :class:`mrrotor.ModelError` (a
        ``ValueError``) naming the option and the value.

        Ranges: transient_revs 0..1e6, record_revs 1..1e5, steps_per_rev 8..65536,
        trace_per_rev 1..steps_per_rev (a divisor of it), max_halvings 0..30, tolerance in
        (0, 1), rho_inf in [0, 1], section_angle finite.
        """
        w = bounds.whole
        spr = w("steps_per_rev", self.steps_per_rev, 8, MAX_STEPS_PER_REV)
        tpr = w("trace_per_rev", self.trace_per_rev, 1, spr)
        if spr % tpr:
            raise bounds.bad(
                "trace_per_rev", self.trace_per_rev, f"must divide steps_per_rev = {spr}"
            )
        tol = bounds.number(
            "tolerance", self.tolerance, low=0.0, high=1.0, low_open=True, high_open=True
        )
        rho = bounds.number("rho_inf", self.rho_inf, low=0.0, high=1.0)
        return replace(
            self,
            transient_revs=w("transient_revs", self.transient_revs, 0, MAX_TRANSIENT_REVS),
            record_revs=w("record_revs", self.record_revs, 1, MAX_RECORD_REVS),
            steps_per_rev=spr,
            trace_per_rev=tpr,
            section_angle=bounds.angle("section_angle", self.section_angle),
            tolerance=tol,
            max_halvings=w("max_halvings", self.max_halvings, 0, MAX_HALVINGS),
            rho_inf=rho,
        )

    def settings_json(self, nodes) -> str:
        d = asdict(self)
        if d["rho_inf"] == 1.0:
            # the default is left out, so that a store written before the option existed
            # (always average acceleration) still resumes
            del d["rho_inf"]
        d["nodes"] = [int(n) for n in nodes]
        return json.dumps(d)


def run_points(models, speeds, initials, settings: dict, threads: int = 0):
    """Compute steady points (module-level so that dask can ship it to workers)."""
    return _core.steady_points(
        list(models), [float(w) for w in speeds], list(initials), settings, threads
    )


def _point(res: _core.SteadyPoint) -> Point:
    err = res.error
    final = None
    if err is None:
        final = (
            float(res.final_time),
            float(res.final_phi),
            np.asarray(res.final_q),
            np.asarray(res.final_v),
        )
    return Point(
        section=np.asarray(res.section)[:, 0, :],
        peaks=np.asarray(res.peaks),
        trace=np.asarray(res.trace)[:, 0, :],
        final=final,
        error="" if err is None else str(err),
    )


def _shapes(n: int, opts: SteadyOptions, n_dof: int) -> dict:
    return table_shapes(n, opts.record_revs, opts.record_revs * opts.trace_per_rev, n_dof)


def _check_size(n: int, opts: SteadyOptions, n_dof: int, in_flight: int):
    bounds.memory(
        f"the result table of {n} points",
        table_bytes(n, opts.record_revs, opts.record_revs * opts.trace_per_rev, n_dof),
        "use fewer values, record_revs or trace_per_rev",
        name="record_revs",
    )
    bounds.memory(
        f"{in_flight} points in flight with {opts.record_revs} x {opts.steps_per_rev} "
        "recorded steps each",
        in_flight * opts.record_revs * opts.steps_per_rev * CORE_BYTES_PER_STEP,
        "use fewer record_revs, steps_per_rev or threads",
        name="steps_per_rev",
    )


def bifurcation(
    rotor,
    parameter: str,
    values,
    speed: float | None = None,
    node: int = 0,
    *,
    options: SteadyOptions | None = None,
    continuation: bool = False,
    store=None,
    client=None,
    batch_size: int | None = None,
    threads: int = 0,
    progress: bool = True,
    **option_overrides,
) -> xr.Dataset:
    """Bifurcation diagram: steady responses of ``rotor`` over ``values`` of ``parameter``.

    ``parameter`` is a path into the model (``"couplings[0].radial_offset"``,
    ``"bearings[1].current"``, ``"disks[0].unbalance"``, ...) or ``"speed"`` (rad/s); ``speed``
    (rad/s) is the running speed for other parameters. ``node`` is the node sampled. With
    ``continuation`` each point starts from the last state of the previous one (run the values
    forwards and backwards to reveal hysteresis); otherwise every point starts at rest and the
    points run in parallel. ``options`` (or keyword overrides such as ``record_revs=128``) set the
    steady-state settings, see :class:`SteadyOptions`.

    Returns an ``xarray.Dataset`` over (value, sample): the section points ``x``, ``y`` (m, one per
    recorded revolution), ``peak_x`` (local maxima of x), and per value ``period`` (0 when not
    periodic), ``regime``, ``k01`` (0-1 test) and ``error`` (empty unless the point failed: the
    sweep goes on). With ``store`` (a path) every finished point is written to a Zarr store at
    once and the same call on an existing store resumes it, recomputing nothing finished.
    """
    if options is not None and not isinstance(options, SteadyOptions):
        raise bounds.bad("options", options, "expected a SteadyOptions (or keyword overrides)")
    opts = options or SteadyOptions()
    if option_overrides:
        unknown = sorted(set(option_overrides) - set(asdict(opts)))
        if unknown:
            raise bounds.bad(
                unknown[0],
                option_overrides[unknown[0]],
                f"unknown option: expected keywords of SteadyOptions ({', '.join(asdict(opts))})",
            )
        opts = SteadyOptions(**{**asdict(opts), **option_overrides})
    if not isinstance(parameter, str):
        raise bounds.bad("parameter", parameter, "expected 'speed' or a model path")
    if parameter != "speed":
        get_parameter(rotor, parameter)  # the path exists, before the options are checked
    opts = opts.validate()
    node = bounds.node_index(rotor, node)
    threads = bounds.whole("threads", threads, 0, MAX_THREADS)
    if batch_size is not None:
        batch_size = bounds.whole("batch_size", batch_size, 1, MAX_BATCH)
    values = bounds.values("values", values, MAX_VALUES)
    continuation = bounds.flag("continuation", continuation)
    progress = bounds.flag("progress", progress)
    size = batch_size or max(2, 6 * (threads or os.cpu_count() or 1))
    in_flight = 1 if continuation else min(size, threads or os.cpu_count() or 1)
    _check_size(values.size, opts, rotor.n_dof, in_flight)
    if parameter == "speed":
        if np.any(values == 0):
            i = int(np.argmax(values == 0))
            raise bounds.bad(f"values[{i}]", 0.0, "a steady state needs a nonzero speed")
        for i in np.nonzero(np.abs(values) > bounds.MAX_SPEED)[0][:1]:
            bounds.speed(f"values[{i}]", float(values[i]))
        models = [rotor] * values.size
        speeds = values
    else:
        if speed is None:
            raise bounds.bad("speed", speed, "give the running speed (rad/s, nonzero)")
        speed = bounds.number("speed", speed, "rad/s")
        if speed == 0:
            raise bounds.bad("speed", speed, "give the running speed (rad/s, nonzero)")
        models = [with_parameter(rotor, parameter, float(v)) for v in values]
        speeds = np.full(values.size, float(speed))
    model_json = [m.model_dump() for m in models]
    settings = opts.settings_json([node])
    core_settings = {**asdict(opts), "nodes": [int(node)]}
    meta = {
        "model": rotor._core_json(),
        "parameter": parameter,
        "values": values.tolist(),
        "speed": None if speed is None else float(speed),
        "node": int(node),
        "continuation": bool(continuation),
        "settings": settings,
    }
    meta["fingerprint"] = fingerprint(meta)
    meta["provenance"] = provenance(rotor, **steady_dt(speeds, opts.steps_per_rev), **asdict(opts))
    table = ResultTable(values.size, _shapes(values.size, opts, rotor.n_dof), store, meta)
    prepare_results()
    try:
        interrupted = _run(
            table, model_json, speeds, core_settings, threads, size, continuation, client, progress
        )
    finally:
        table.close()
    ds = _dataset(table.arrays_np(), table.errors_map, values, parameter, meta, opts)
    ds.attrs["interrupted"] = int(interrupted)
    if table.damaged:
        ds.attrs["recomputed_damaged_points"] = [i for i, _ in table.damaged]
    return ds


def _run(table, model_json, speeds, core_settings, threads, size, continuation, client, progress):
    """Compute the unfinished points into ``table``; True when interrupted (Ctrl-C)."""
    n = len(model_json)
    done = table.done()
    todo = [i for i in range(n) if not done[i]]
    bar = None
    if progress and todo:
        from tqdm.auto import tqdm

        bar = tqdm(total=n, initial=n - len(todo), desc="bifurcation", unit="pt")
    try:
        if continuation:
            for i in todo:
                init = table.final_state(i - 1) if i > 0 else None
                res = run_points([model_json[i]], [speeds[i]], [init], core_settings, threads)[0]
                table.write(i, _point(res))
                if bar is not None:
                    bar.update(1)
        else:
            # several points per thread and batch: rayon balances uneven points within a batch
            batches = [todo[k : k + size] for k in range(0, len(todo), size)]

            def args(b):
                return (
                    [model_json[i] for i in b],
                    [speeds[i] for i in b],
                    [None] * len(b),
                    core_settings,
                    threads,
                )

            if client is not None:
                as_completed = require("distributed", "dask").as_completed

                futs = {client.submit(run_points, *args(b), pure=False): b for b in batches}
                for fut in as_completed(list(futs)):
                    for i, res in zip(futs[fut], fut.result(), strict=True):
                        table.write(i, _point(res))
                    if bar is not None:
                        bar.update(len(futs[fut]))
            else:
                for b in batches:
                    for i, res in zip(b, run_points(*args(b)), strict=True):
                        table.write(i, _point(res))
                    if bar is not None:
                        bar.update(len(b))
    except KeyboardInterrupt:
        return True
    finally:
        if bar is not None:
            bar.close()
    return False


def _dataset(arrays: dict, errors: dict, values, parameter, meta, opts) -> xr.Dataset:
    sx, sy = arrays["section_x"], arrays["section_y"]
    tx, ty = arrays["trace_x"], arrays["trace_y"]
    done = np.asarray(arrays["done"], dtype=bool)
    period = np.zeros(values.size, dtype=np.int64)
    regime = np.array(["undetermined"] * values.size, dtype=object)
    k01 = np.full(values.size, np.nan)
    drift = np.full(values.size, np.nan)
    err = np.array([errors.get(i, "") for i in range(values.size)], dtype=object)
    for i in range(values.size):
        if not done[i]:
            regime[i] = "not computed"
            continue
        if err[i]:
            regime[i] = "failed"
            continue
        pts = np.stack([sx[i], sy[i]], axis=1)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        c = classify(pts, trace=np.stack([tx[i], ty[i]], axis=1))
        period[i], regime[i], k01[i], drift[i] = c.period, c.regime, c.k01, c.drift
    revs = sx.shape[1]
    ntr = tx.shape[1]
    ds = xr.Dataset(
        {
            "x": (("value", "sample"), sx, {"units": "m", "long_name": "section x"}),
            "y": (("value", "sample"), sy, {"units": "m", "long_name": "section y"}),
            "peak_x": (("value", "peak"), arrays["peak_x"], {"units": "m"}),
            "trace_x": (("value", "trace_time"), tx, {"units": "m"}),
            "trace_y": (("value", "trace_time"), ty, {"units": "m"}),
            "period": ("value", period),
            "regime": ("value", regime.astype(str)),
            "k01": ("value", k01),
            "drift": (
                "value",
                drift,
                {"long_name": "change of the section between the record's halves / its size"},
            ),
            "error": ("value", err.astype(str)),
            "done": ("value", done),
        },
        coords={
            "value": values,
            "sample": np.arange(revs),
            "trace_time": (
                "trace_time",
                np.arange(ntr) / opts.trace_per_rev,
                {"units": "revolutions"},
            ),
        },
        attrs={
            "parameter": parameter,
            "node": meta["node"],
            "speed": np.nan if meta["speed"] is None else meta["speed"],
            "continuation": int(meta["continuation"]),
            "settings": meta["settings"],
            "model": meta["model"],
            "regimes": ", ".join(REGIMES),
            **meta.get("provenance", {}),
        },
    )
    return ds


def open_sweep(store) -> xr.Dataset:
    """Read the results of a (possibly unfinished) sweep from its Zarr store, verified.

    Raises :class:`mrrotor.analysis.store.StoreError` (a ``ValueError``) naming the store, the
    array and the point when the store is damaged; running the same sweep on the store again
    recomputes the damaged points.
    """
    meta, g = read_store(store)
    try:
        s = json.loads(meta["settings"])
        s.pop("nodes")
        opts = SteadyOptions(**s).validate()
        values = np.asarray(meta["values"], dtype=float)
        with _quiet_zarr():
            n_dof = int(g["final_q"].shape[1]) if "final_q" in set(g.array_keys()) else 0
    except (ValueError, TypeError, KeyError) as e:
        raise StoreError(
            f"store = {str(store)!r} is damaged: unreadable settings ({e})",
            store=str(store),
            reason="damaged metadata",
        ) from None
    arrays, errors = check_store(
        g, _shapes(values.size, opts, n_dof), meta, str(store), values.size
    )
    return _dataset(arrays, errors, values, meta["parameter"], meta, opts)
