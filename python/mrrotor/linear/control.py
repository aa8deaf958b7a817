"""Closed-loop linear analysis of rotors on active magnetic bearings.

Every magnetic bearing gives two channels (its x and y axes). About the centre the actuator is
``f = ks q_rel + ki i`` (ks, ki from the core's linearisation): ``-ks`` enters K on the
journal's motion relative to its support, and ``ki i`` is the force of the control current.
Each channel's sensor gives ``y = gain q`` (or ``gain v``) at the sensor node; the channel's
controller chain, from y to the control current command u (``i = -u``), is the series of the
sensor's filter ``1 / (tau s + 1)``, the delay and the controller ``K(s)``. A sampling period T
with zero-order hold counts as the delay T / 2 (the hold's phase lag at low frequency); the
delay ``delay + T / 2`` is replaced by its [N/N] Pade approximant (``pade_order`` N, default 2),
valid well below the Nyquist frequency 1 / (2 T).

The rotor with every loop closed is the descriptor system ``E x' = A x`` over
``x = (q, v, controller states)`` with ``E = diag(I, M, I)``:

    M v' = -(K - ks links) q - (C + speed G) v + B_f i,   i = -(C_c x_c + D_c (C_q q + C_v v))
    x_c' = A_c x_c + B_c (C_q q + C_v v)

Its eigenvalues are those of :func:`mrrotor.linear.modal` for such a rotor (also in the
Campbell diagram), and its frequency response the dynamic stiffness that
:func:`mrrotor.linear.unbalance_response` adds. :func:`sensitivity` gives the sensitivity
functions of ISO 14839-3 per channel: the loop opened at that channel's controller output with
every other loop closed, ``S_jj = [(I + L)^-1]_jj`` with the return ratio ``L = K G`` at the
plant input, its peak and zone, and the channel's gain and phase margins.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from .. import _bounds as bounds
from ..provenance import provenance
from .matrices import _magnetic, _magnetic_dofs, linearized_matrices

ZONE_LIMITS = (3.0, 4.0, 5.0)
"""Peak sensitivity limits of the zones A/B, B/C and C/D of ISO 14839-3:2006 (9.5, 12, 14 dB)."""
ZONES = ("A", "B", "C", "D")
MAX_PADE_ORDER = 8
MAX_FREQUENCIES = 100_000
"""Most frequencies of a sensitivity function (one dense solve each)."""
DEFAULT_FREQUENCIES_HZ = (1.0, 5000.0, 2001)
"""Default frequency grid of :func:`sensitivity`: log-spaced from 1 Hz to 5 kHz, 2001 points."""


def zone(peak: float) -> str:
    """The ISO 14839-3 zone of a peak sensitivity (absolute, not dB): A below 3, B below 4,
    C below 5, D from 5 (and for an unstable closed loop, whose sensitivity has no meaning)."""
    if not math.isfinite(peak):
        return "D"
    for z, lim in zip(ZONES, ZONE_LIMITS, strict=False):
        if peak < lim:
            return z
    return "D"


# ---------------------------------------------------------------------------------------------
# SISO state-space pieces (A, B, C, D) with B a column and C a row


def _ss(a, b, c, d) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    a = np.asarray(a, dtype=float).reshape(len(a), len(a))
    n = a.shape[0]
    return a, np.asarray(b, dtype=float).reshape(n, 1), np.asarray(c, float).reshape(1, n), float(d)


def _series(first, second):
    """The system ``second(first(y))`` of two SISO systems."""
    a1, b1, c1, d1 = first
    a2, b2, c2, d2 = second
    n1, n2 = a1.shape[0], a2.shape[0]
    a = np.block([[a1, np.zeros((n1, n2))], [b2 @ c1, a2]])
    b = np.vstack([b1, b2 * d1])
    c = np.hstack([d2 * c1, c2])
    return a, b, c, d2 * d1


def _pid(kp: float, ki: float, kd: float, tau: float):
    """K = kp + ki / s + kd s / (tau s + 1): the integral state (only with ki != 0) and the
    derivative filter's state xd' = (y - xd) / tau, kd s / (tau s + 1) = (kd / tau)(1 - 1 / (tau s
    + 1))."""
    a, b, c = [-1.0 / tau], [1.0 / tau], [-kd / tau]
    if ki != 0.0:
        a, b, c = [0.0, *a], [1.0, *b], [ki, *c]
    return _ss(np.diag(a), b, c, kp + kd / tau)


def pade(delay: float, order: int):
    """The [N/N] Pade approximant of exp(-s delay) as a SISO state space (N = ``order``; the
    identity for a zero delay or order 0)."""
    if delay == 0.0 or order == 0:
        return _ss(np.zeros((0, 0)), [], [], 1.0)
    import scipy.signal as sig

    n = order
    c = [
        math.factorial(2 * n - k)
        * math.factorial(n)
        / (math.factorial(2 * n) * math.factorial(k) * math.factorial(n - k))
        for k in range(n + 1)
    ]
    # numerator sum c_k (-delay s)^k, denominator sum c_k (delay s)^k, highest power first
    num = [c[k] * (-delay) ** k for k in range(n, -1, -1)]
    den = [c[k] * delay**k for k in range(n, -1, -1)]
    a, b, cc, d = sig.tf2ss(num, den)
    return _ss(a, b, cc, float(np.asarray(d).ravel()[0]))


def controller_chain(bearing, pade_order: int = 2):
    """The SISO system from a magnetic bearing's sensor signal to its control current command
    u (``i = -u``): the sensor filter, the delay (``delay + sampling_period / 2``, Pade
    [N/N]) and the controller, as (A, B, C, D)."""
    ctl = bearing.controller
    if ctl.kind == "pid":
        k = _pid(ctl.kp, ctl.ki, ctl.kd, ctl.derivative_time_constant)
    else:
        n = len(ctl.a)
        k = _ss(
            np.asarray(ctl.a, dtype=float).reshape(n, n),
            np.asarray(ctl.b, dtype=float).reshape(n, 1) if n else [],
            np.asarray(ctl.c, dtype=float).reshape(1, n) if n else [],
            float(ctl.d[0][0]),
        )
    chain = _ss(np.zeros((0, 0)), [], [], 1.0)
    tau = bearing.sensor.filter_time_constant
    if tau is not None:
        chain = _ss([[-1.0 / tau]], [1.0 / tau], [1.0], 0.0)
    delay = bearing.delay + 0.5 * (bearing.sampling_period or 0.0)
    chain = _series(chain, pade(delay, pade_order))
    return _series(chain, k)


def _chain_response(chain, s: np.ndarray) -> np.ndarray:
    """K(s) = C (s I - A)^-1 B + D of a SISO system at the complex frequencies ``s``."""
    a, b, c, d = chain
    n = a.shape[0]
    out = np.full(s.shape, d, dtype=complex)
    if n:
        eye = np.eye(n)
        for i, si in enumerate(s):
            out[i] += (c @ np.linalg.solve(si * eye - a, b))[0, 0]
    return out


# ---------------------------------------------------------------------------------------------
# the plant and the closed loop


@dataclass(frozen=True)
class Channel:
    """One axis of one magnetic bearing."""

    bearing: int
    """index in ``rotor.bearings``"""
    axis: str
    """"x" or "y\""""
    ks: float
    """the actuator's stiffness about the centre, N/m (-ks enters K)"""
    ki: float
    """the actuator's current gain, N/A"""


@dataclass
class ClosedLoop:
    """The linearised rotor with its magnetic bearings' loops at one speed.

    The plant (the rotor with -ks in K, no controller) is ``M q'' + D q' + K q = B_f i`` with
    ``D = C + speed G``, sensed as ``y = C_q q + C_v v``; ``chains[j]`` is channel j's
    controller chain (A, B, C, D) from y_j to u_j, ``i = -u``."""

    speed: float
    M: np.ndarray
    D: np.ndarray
    K: np.ndarray
    Bf: np.ndarray
    """(n_dof, n_channels), N/A"""
    Cq: np.ndarray
    """(n_channels, n_dof)"""
    Cv: np.ndarray
    """(n_channels, n_dof)"""
    channels: list[Channel]
    chains: list
    pade_order: int

    @property
    def n_controller_states(self) -> int:
        return sum(c[0].shape[0] for c in self.chains)

    def _blocks(self):
        """The controller chains in block-diagonal form (A_c, B_c, C_c, D_c)."""
        nc = self.n_controller_states
        ac = np.zeros((nc, nc))
        bc = np.zeros((nc, len(self.chains)))
        cc = np.zeros((len(self.chains), nc))
        dc = np.zeros(len(self.chains))
        k = 0
        for j, (a, b, c, d) in enumerate(self.chains):
            m = a.shape[0]
            ac[k : k + m, k : k + m] = a
            bc[k : k + m, j] = b[:, 0]
            cc[j, k : k + m] = c[0]
            dc[j] = d
            k += m
        return ac, bc, cc, dc

    def descriptor(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, E) of the closed loop E x' = A x, x = (q, v, controller states)."""
        n = self.M.shape[0]
        nc = self.n_controller_states
        ac, bc, cc, dc = self._blocks()
        bfd = self.Bf * dc  # B_f D_c
        A = np.block(
            [
                [np.zeros((n, n)), np.eye(n), np.zeros((n, nc))],
                [-self.K - bfd @ self.Cq, -self.D - bfd @ self.Cv, -self.Bf @ cc],
                [bc @ self.Cq, bc @ self.Cv, ac],
            ]
        )
        E = np.eye(2 * n + nc)
        E[n : 2 * n, n : 2 * n] = self.M
        return A, E

    def pencil(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The closed loop as the quadratic pencil lambda^2 M_a + lambda D_a + K_a over
        z = (q, x_c), the controller states massless:

            M q'' + (D + B_f D_c C_v) q' + (K + B_f D_c C_q) q + B_f C_c x_c = 0,
            x_c' - B_c C_v q' - B_c C_q q - A_c x_c = 0."""
        n = self.M.shape[0]
        nc = self.n_controller_states
        ac, bc, cc, dc = self._blocks()
        bfd = self.Bf * dc
        Ma = np.zeros((n + nc, n + nc))
        Da, Ka = np.zeros_like(Ma), np.zeros_like(Ma)
        Ma[:n, :n] = self.M
        Da[:n, :n] = self.D + bfd @ self.Cv
        Ka[:n, :n] = self.K + bfd @ self.Cq
        Ka[:n, n:] = self.Bf @ cc
        Da[n:, n:] = np.eye(nc)
        Da[n:, :n] = -bc @ self.Cv
        Ka[n:, n:] = -ac
        Ka[n:, :n] = -bc @ self.Cq
        return Ma, Da, Ka

    def eigen(self) -> tuple[np.ndarray, np.ndarray]:
        """The finite eigenvalues (1/s) of the closed loop and the rotor's displacement rows
        (n_dof) of their eigenvectors.

        The eigen path of :func:`mrrotor.linear.modal` (the core's inverted pencil polished by
        Newton) on :meth:`pencil`: a stiff shaft costs the loops' poles no accuracy, where the
        QZ of the first-order :meth:`descriptor` would lose digits to the shaft's stiffness.
        The massless controller states add infinite eigenvalues, which come back as the
        ``n_controller_states`` largest ones and are left out; should they not stand apart
        (1e3 times the largest finite one), the descriptor's QZ is used instead."""
        from .. import _core

        n = self.M.shape[0]
        nc = self.n_controller_states
        sp = _core.pencil_eigen(*self.pencil())
        lam = sp.eig_re + 1j * sp.eig_im
        vec = (sp.vectors_re + 1j * sp.vectors_im)[:n]
        if nc == 0:
            return lam, vec
        order = np.argsort(np.abs(lam))
        keep, drop = order[: lam.size - nc], order[lam.size - nc :]
        if keep.size and np.min(np.abs(lam[drop])) > 1e3 * np.max(np.abs(lam[keep])):
            return lam[keep], vec[:, keep]
        import scipy.linalg

        A, E = self.descriptor()
        w, v = scipy.linalg.eig(A, E)
        ok = np.isfinite(w)
        return w[ok], v[:n, ok]

    def plant_response(self, s: complex) -> np.ndarray:
        """G(s) from the control currents to the sensor signals, (n_channels, n_channels)."""
        P = self.K + s * self.D + s * s * self.M
        Q = np.linalg.solve(P, self.Bf.astype(complex))
        return (self.Cq + s * self.Cv) @ Q

    def controller_response(self, s: np.ndarray) -> np.ndarray:
        """K_j(s) of every channel, (len(s), n_channels)."""
        return np.stack([_chain_response(c, s) for c in self.chains], axis=1)

    def dynamic_stiffness(self, s: complex) -> np.ndarray:
        """The loops' dynamic stiffness Z(s) (N/m): with the loops closed, the rotor's
        ``(K + s D + s^2 M + Z(s)) q = f`` (K with -ks already), Z = B_f K(s) (C_q + s C_v)."""
        kc = np.array([_chain_response(c, np.array([s]))[0] for c in self.chains])
        return (self.Bf * kc) @ (self.Cq + s * self.Cv)


def closed_loop(rotor, speed: float = 0.0, pade_order: int = 2) -> ClosedLoop:
    """The closed loop of a rotor with magnetic bearings at ``speed`` (rad/s)."""
    speed = bounds.speed("speed", speed)
    pade_order = bounds.whole("pade_order", pade_order, 0, MAX_PADE_ORDER)
    mags = _magnetic(rotor)
    if not mags:
        raise bounds.bad("rotor", "<no magnetic bearing>", "has no magnetic bearing to close")
    mats = linearized_matrices(rotor, speed)  # K with -ks on every magnetic bearing
    M, K = np.asarray(mats["M"], float), np.asarray(mats["K"], float)
    D = np.asarray(mats["C"], float) + speed * np.asarray(mats["G"], float)
    n = M.shape[0]
    channels, chains, bf, cq, cv = [], [], [], [], []
    for i, b in mags:
        ks, ki = b.linearization
        chain = controller_chain(b, pade_order)
        jx, jy, sx, sy = _magnetic_dofs(rotor, b)
        snode = b.node if b.sensor.node is None else b.sensor.node
        for axis, journal, support in (("x", jx, sx), ("y", jy, sy)):
            f = np.zeros(n)
            f[journal] += ki
            y = np.zeros(n)
            y[rotor.dof(snode, axis)] += b.sensor.gain
            if support >= 0:
                f[support] -= ki
                y[support] -= b.sensor.gain
            bf.append(f)
            zero = np.zeros(n)
            cq.append(zero if b.sensor.measures == "velocity" else y)
            cv.append(y if b.sensor.measures == "velocity" else zero)
            channels.append(Channel(bearing=i, axis=axis, ks=ks, ki=ki))
            chains.append(chain)
    return ClosedLoop(
        speed=float(speed),
        M=M,
        D=D,
        K=K,
        Bf=np.array(bf).T,
        Cq=np.array(cq),
        Cv=np.array(cv),
        channels=channels,
        chains=chains,
        pade_order=pade_order,
    )


# ---------------------------------------------------------------------------------------------
# sensitivity and margins


def _crossings(x: np.ndarray, f: np.ndarray) -> list[tuple[int, float]]:
    """(index, fraction) where ``x`` changes sign between f[k] and f[k + 1] (linear in x)."""
    out = []
    for k in np.nonzero(np.signbit(x[:-1]) != np.signbit(x[1:]))[0]:
        d = x[k] - x[k + 1]
        out.append((int(k), float(x[k] / d) if d != 0 else 0.0))
    return out


def _margins(L: np.ndarray, f: np.ndarray) -> dict:
    """Gain and phase margins of the loop gain L(j 2 pi f) of one channel on the grid: at every
    phase crossover (L real and negative) the factor 1 / |L| that puts L on -1 (above 1: an
    upper margin, below 1: a lower margin, as for an open-loop unstable plant); at every gain
    crossover (|L| = 1) the phase distance to -180 degrees."""
    up, low, pm = math.inf, 0.0, math.inf
    f_up, f_low, f_pm = math.nan, math.nan, math.nan
    for k, t in _crossings(L.imag, f):
        lk = L[k] + t * (L[k + 1] - L[k])
        if lk.real >= 0:
            continue
        g = 1.0 / abs(lk.real)
        fk = f[k] * (f[k + 1] / f[k]) ** t
        if g > 1.0 and g < up:
            up, f_up = g, fk
        elif g < 1.0 and g > low:
            low, f_low = g, fk
    mag = np.abs(L)
    for k, t in _crossings(mag - 1.0, f):
        lk = L[k] + t * (L[k + 1] - L[k])
        p = 180.0 - abs(math.degrees(np.angle(lk)))
        if p < pm:
            pm, f_pm = p, f[k] * (f[k + 1] / f[k]) ** t
    db = lambda g: 20.0 * math.log10(g) if g > 0 and math.isfinite(g) else math.nan  # noqa: E731
    return {
        "gain_margin_upper_db": db(up),
        "gain_margin_upper_hz": f_up,
        "gain_margin_lower_db": db(low),
        "gain_margin_lower_hz": f_low,
        "phase_margin_deg": pm if math.isfinite(pm) else math.nan,
        "phase_margin_hz": f_pm,
    }


def sensitivity(rotor, speed: float = 0.0, frequencies=None, *, pade_order: int = 2) -> xr.Dataset:
    """The sensitivity functions of ISO 14839-3 of every magnetic-bearing channel (each bearing,
    each axis) at ``speed`` (rad/s), over ``frequencies`` (Hz; default log-spaced 1 Hz .. 5 kHz,
    2001 points).

    Channel j's loop is opened at its controller output with every other loop closed:
    ``S_j = [(I + L)^-1]_jj``, L = K G the return ratio at the plant input (G from the control
    currents to the sensor signals, K the controller chains); its loop gain is
    ``L_j = 1 / S_j - 1``. Returns an ``xarray.Dataset`` over (channel, frequency):
    ``sensitivity_magnitude`` (-), ``sensitivity_db`` (dB), ``sensitivity_phase`` (rad),
    ``loop_gain_magnitude``, ``loop_gain_phase``; per channel ``peak_sensitivity`` (-),
    ``peak_sensitivity_db``, ``peak_frequency_hz``, ``zone`` (A-D: peak below 3, 4, 5, above),
    ``gain_margin_upper_db`` / ``gain_margin_lower_db`` (the factor above / below 1 that
    destabilises the channel, in dB; NaN where the Nyquist curve has no such crossing in the
    range), ``phase_margin_deg`` and the frequencies of each (``..._hz``); coordinates
    ``bearing`` and ``axis`` of each channel; ``closed_loop_stable`` (attribute, 0/1: the
    margins and zones have their meaning for a stable closed loop) and ``max_growth_rate``
    (1/s, of the closed loop's eigenvalues).
    """
    if frequencies is None:
        lo, hi, num = DEFAULT_FREQUENCIES_HZ
        f = np.geomspace(lo, hi, int(num))
    else:
        f = bounds.values("frequencies", frequencies, MAX_FREQUENCIES, unit="Hz")
        if np.any(f <= 0) or np.any(np.diff(f) <= 0):
            raise bounds.bad(
                "frequencies", bounds._short(f), "need increasing frequencies > 0 (Hz)"
            )
    cl = closed_loop(rotor, speed, pade_order)
    s = 2j * np.pi * f
    kc = cl.controller_response(s)
    nch = len(cl.channels)
    S = np.zeros((nch, f.size), dtype=complex)
    eye = np.eye(nch)
    for m, sm in enumerate(s):
        L = kc[m][:, None] * cl.plant_response(sm)
        S[:, m] = np.diag(np.linalg.inv(eye + L))
    with np.errstate(divide="ignore", invalid="ignore"):
        Lj = 1.0 / S - 1.0
    lam, _ = cl.eigen()
    growth = float(np.max(lam.real)) if lam.size else -math.inf
    mag = np.abs(S)
    peak_i = np.argmax(mag, axis=1)
    peak = mag[np.arange(nch), peak_i]
    margins = [_margins(Lj[j], f) for j in range(nch)]
    ds = xr.Dataset(
        {
            "sensitivity_magnitude": (("channel", "frequency"), mag, {"units": "1"}),
            "sensitivity_db": (("channel", "frequency"), 20 * np.log10(mag), {"units": "dB"}),
            "sensitivity_phase": (("channel", "frequency"), np.angle(S), {"units": "rad"}),
            "loop_gain_magnitude": (("channel", "frequency"), np.abs(Lj), {"units": "1"}),
            "loop_gain_phase": (("channel", "frequency"), np.angle(Lj), {"units": "rad"}),
            "peak_sensitivity": ("channel", peak, {"units": "1"}),
            "peak_sensitivity_db": ("channel", 20 * np.log10(peak), {"units": "dB"}),
            "peak_frequency_hz": ("channel", f[peak_i], {"units": "Hz"}),
            "zone": ("channel", np.array([zone(p) if growth < 0 else "D" for p in peak])),
        },
        coords={
            "frequency": ("frequency", f, {"units": "Hz"}),
            "channel": np.arange(nch),
            "bearing": ("channel", np.array([c.bearing for c in cl.channels])),
            "axis": ("channel", np.array([c.axis for c in cl.channels])),
        },
        attrs={
            "speed": float(cl.speed),
            "closed_loop_stable": int(growth < 0),
            "max_growth_rate": growth,
            "zone_limits": "A < 3 (9.5 dB) <= B < 4 (12 dB) <= C < 5 (14 dB) <= D (ISO 14839-3)",
            **provenance(
                rotor, speed=float(cl.speed), pade_order=cl.pade_order, n_frequencies=int(f.size)
            ),
        },
    )
    units = {"db": "dB", "deg": "deg", "hz": "Hz"}
    for key in margins[0]:
        ds[key] = (
            "channel",
            np.array([m[key] for m in margins]),
            {"units": units[key.rsplit("_", 1)[1]]},
        )
    return ds
