"""Optional dependencies: a clear message naming the extra that brings a missing one; the
optional modules xarray loads on first use, loaded before long computations."""

from __future__ import annotations

import importlib
from types import ModuleType

EXTRAS = {
    "sweep": "Zarr stores of sweeps",
    "dask": "sweeps on a dask cluster",
    "io": "netCDF output",
    "plot": "figures",
}


def require(module: str, extra: str) -> ModuleType:
    """Import ``module`` or raise ImportError saying ``pip install 'mrrotor[extra]'``."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        what = EXTRAS.get(extra, extra)
        raise ImportError(
            f"{module} is needed for {what}: pip install 'mrrotor[{extra}]' (or 'mrrotor[all]')"
        ) from e


def prepare_results() -> None:
    """Have xarray import the optional array modules it looks for (dask, ...) now: it does so
    when it builds its first variable, which can take a second. Called before long
    computations, so that after Ctrl-C their results so far are returned at once."""
    import numpy as np
    import xarray as xr

    xr.Variable("x", np.zeros(1))
