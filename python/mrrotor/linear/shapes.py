"""Mode shapes along the shaft: the damped modes' node displacements interpolated within the
beam elements."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import _bounds as bounds
from ..provenance import provenance
from .modes import modal
from .response import _orbit
from .speeds import MAX_MODES, RPM, _scalar, _speed_array


# -- mode shapes ----------------------------------------------------------------------------
def _shear_coefficient(nu: float, ratio: float) -> float:
    """Shear coefficient of a hollow circle (Cowper 1966), ratio = inner / outer diameter."""
    m2 = ratio * ratio
    a = (1.0 + m2) ** 2
    return 6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m2)


def _elements(rotor):
    """(left node, length, shear parameter Phi) of every beam element, left to right."""
    out, first = [], 0
    for s in rotor.shafts:
        n = s.n_elements

        def per(v, n=n):
            return list(v) if isinstance(v, list) else [v] * n

        do, di, mat = per(s.outer_diameters), per(s.inner_diameters), per(s.material)
        for k, length in enumerate(s.element_lengths):
            area = np.pi * (do[k] ** 2 - di[k] ** 2) / 4
            inertia = np.pi * (do[k] ** 4 - di[k] ** 4) / 64
            kappa = _shear_coefficient(mat[k].poisson_ratio, di[k] / do[k])
            phi = (
                12
                * mat[k].youngs_modulus
                * inertia
                / (kappa * mat[k].shear_modulus * area * length**2)
            )
            out.append((first + k, float(length), float(phi)))
        first += n + 1
    return out


def _interpolate_plane(w1, b1, w2, b2, length, phi, xi):
    """Deflection inside a Timoshenko element from the end deflections w and section rotations
    b = dw/dz (without shear) with the element's own cubic shape functions (Przemieniecki
    1968; Friswell et al. 2010, sec. 5.4.3), xi in [0, 1]."""
    c = 1.0 / (1.0 + phi)
    x2, x3 = xi * xi, xi * xi * xi
    n1 = c * (1 - 3 * x2 + 2 * x3 + phi * (1 - xi))
    n2 = c * length * (xi - 2 * x2 + x3 + 0.5 * phi * (xi - x2))
    n3 = c * (3 * x2 - 2 * x3 + phi * xi)
    n4 = c * length * (-x2 + x3 + 0.5 * phi * (x2 - xi))
    return n1 * w1 + n2 * b1 + n3 * w2 + n4 * b2


def mode_shapes(
    rotor,
    speed: float = 0.0,
    n_modes: int | None = 6,
    *,
    rpm: bool = False,
    points_per_element: int = 10,
) -> xr.Dataset:
    """Damped mode shapes at ``speed`` (rad/s, rpm with ``rpm=True``) for display and tables.

    Each mode is scaled so that its largest translation is 1 (real): the motion is
    x(t) = Re(x e^{lambda t}), and at t = 0 that node is at its largest excursion. Between the
    nodes the deflection is interpolated with the element's cubic shape functions from the
    nodal translations and rotations (ry = dx/dz, rx = -dy/dz).

    Returns an ``xarray.Dataset`` with per ``mode``: ``frequency_hz``, ``damping_ratio``,
    ``log_dec``, ``whirl``; per (mode, node): complex ``x``, ``y``, the orbit's
    ``major_axis``, ``minor_axis`` (semi-axes, in units of the scale), ``major_axis_angle``
    (rad), ``node_whirl``; per (mode, station) along the shaft: complex ``x_line``, ``y_line``
    with coordinate ``z_line`` (m). Complex variables do not go into netCDF files: save
    ``ds.x.real`` and ``ds.x.imag`` if needed.
    """
    w = float(_speed_array(_scalar("speed", speed), rpm, "speed")[0])
    ppe = bounds.whole("points_per_element", points_per_element, 1, 200)
    if n_modes is not None:
        n_modes = bounds.whole("n_modes", n_modes, 1, MAX_MODES)
    m = modal(rotor, w)
    if n_modes is not None:
        m = m[:n_modes]
    if not len(m):
        raise bounds.bad("speed", w, "the rotor has no mode of vibration at this speed (rad/s)")
    z = rotor.node_positions
    X = np.array([mode.shape[:, 0] for mode in m])
    Y = np.array([mode.shape[:, 1] for mode in m])
    RX = np.array([mode.rotation[:, 0] for mode in m])
    RY = np.array([mode.rotation[:, 1] for mode in m])
    xi = np.linspace(0.0, 1.0, ppe + 1)
    zl: list[np.ndarray] = []
    xl: list[np.ndarray] = []
    yl: list[np.ndarray] = []
    for k, (a, length, phi) in enumerate(_elements(rotor)):
        b = a + 1
        shared = k > 0 and np.isclose(z[a], zl[-1][-1], rtol=0, atol=1e-12)
        s = xi[1:] if shared else xi  # a node shared by two elements appears once
        zl.append(z[a] + s * length)
        ux = _interpolate_plane(X[:, [a]], RY[:, [a]], X[:, [b]], RY[:, [b]], length, phi, s)
        uy = _interpolate_plane(Y[:, [a]], -RX[:, [a]], Y[:, [b]], -RX[:, [b]], length, phi, s)
        xl.append(ux)
        yl.append(uy)
    major, minor, angle, nwhirl = _orbit(X, Y)
    ds = xr.Dataset(
        {
            "frequency_hz": ("mode", m.frequency_hz.values, {"units": "Hz"}),
            "damping_ratio": ("mode", m.damping_ratio.values),
            "log_dec": ("mode", m.log_dec.values),
            "whirl": ("mode", np.array(m.whirl.values, dtype=str)),
            "x": (("mode", "node"), X),
            "y": (("mode", "node"), Y),
            "major_axis": (("mode", "node"), major),
            "minor_axis": (("mode", "node"), minor),
            "major_axis_angle": (("mode", "node"), angle, {"units": "rad"}),
            "node_whirl": (("mode", "node"), nwhirl.astype(str)),
            "x_line": (("mode", "station"), np.concatenate(xl, axis=1)),
            "y_line": (("mode", "station"), np.concatenate(yl, axis=1)),
        },
        coords={
            "mode": np.arange(len(m)),
            "node": np.arange(rotor.n_nodes),
            "z": ("node", z, {"units": "m"}),
            "z_line": ("station", np.concatenate(zl), {"units": "m"}),
        },
        attrs={"speed": w, "speed_rpm": w * RPM, "speed_units": "rad/s", **provenance(rotor)},
    )
    return ds
