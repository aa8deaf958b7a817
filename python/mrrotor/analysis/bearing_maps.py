"""Maps of a bearing: its static equilibrium locus and linearized coefficients against speed or
load (the eccentricity ratio), for plots and design studies."""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..linear import COEFFS
from ..provenance import provenance


def locus(bearing, load: float, speeds) -> xr.Dataset:
    """Equilibrium of a journal carrying ``load`` (N, along -y) over ``speeds`` (rad/s): the
    position, the eccentricity ratio, the attitude angle and the 8 linearized coefficients."""
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    return _table(bearing, [(float(load), float(w)) for w in speeds], "speed", speeds)


def coefficient_map(bearing, speed: float, loads) -> xr.Dataset:
    """The same over static ``loads`` (N) at one ``speed``: coefficients against the
    eccentricity ratio (a variable of the result)."""
    loads = np.atleast_1d(np.asarray(loads, dtype=float))
    return _table(bearing, [(float(f), float(speed)) for f in loads], "load", loads)


def _table(bearing, cases, dim, coord) -> xr.Dataset:
    rows = []
    for load, w in cases:
        x, y = bearing.equilibrium(load, w)
        rows.append((x, y, bearing.coefficients(x, y, w)))
    x = np.array([r[0] for r in rows])
    y = np.array([r[1] for r in rows])
    data = {
        "x": (dim, x, {"units": "m"}),
        "y": (dim, y, {"units": "m"}),
        "eccentricity_ratio": (dim, np.hypot(x, y) / bearing.clearance),
        # angle between the load line (-y) and the eccentricity
        "attitude_angle": (dim, np.arctan2(x, -y), {"units": "rad"}),
    }
    for name in COEFFS:
        unit = "N/m" if name[0] == "k" else "N s/m"
        data[name] = (dim, np.array([r[2][name] for r in rows]), {"units": unit})
    # the model hashed is the bearing's own spec
    return xr.Dataset(data, coords={dim: coord}, attrs=provenance(bearing))
