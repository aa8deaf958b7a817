"""Speed of mrrotor's Rust integrator against the same model and algorithm in NumPy, and against
SciPy's solve_ivp, measured in one run (ratios, since machines are noisy).

    python benches/compare_numpy.py [--duration 0.02]

Model: the paper's Table 1 rotor (mr.examples.misaligned_rotor()) at 500 rad/s with 2 um radial
misalignment, started from the static equilibrium. The NumPy version implements the same Newmark
(beta = 1/4, gamma = 1/2) scheme with Newton condensed on the bearing DOFs; its short-bearing
force is a 64-point Gauss quadrature of the same pi-film pressure on the moving positive arc, with
a finite-difference Jacobian. The solve_ivp version integrates the first-order form with LSODA.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
from scipy.integrate import solve_ivp

import mrrotor as mr

warnings.filterwarnings("ignore", category=mr.ModelWarning)

GX, GW = np.polynomial.legendre.leggauss(64)


def short_force(b, x, y, vx, vy, w):
    """pi-film short-bearing force on the journal by quadrature over the positive arc."""
    R, L, c, mu = b.radius, b.length, b.clearance, b.viscosity
    # p > 0 where g(T) = -(w dh/dT + 2 dh/dt) > 0, g = A cos T + B sin T
    A = w * y + 2 * vx
    B = -w * x + 2 * vy
    if A == 0 and B == 0:
        return np.zeros(2)
    t_star = np.arctan2(B, A)
    T = t_star + 0.5 * np.pi * GX  # [t* - pi/2, t* + pi/2]
    h = c - x * np.cos(T) - y * np.sin(T)
    g = A * np.cos(T) + B * np.sin(T)
    integrand = mu * L**3 / (2 * h**3) * g
    wts = GW * 0.5 * np.pi
    return -R * np.array([np.sum(wts * integrand * np.cos(T)), np.sum(wts * integrand * np.sin(T))])


class NumpyNewmark:
    def __init__(self, rotor, speed, dt):
        m = rotor.matrices()
        self.M, self.K, self.W = m["M"], m["K"], m["W"]
        self.D = m["C"] + speed * m["G"]
        self.rotor, self.w, self.dt = rotor, speed, dt
        beta, gamma = 0.25, 0.5
        self.a0, self.a1 = 1 / (beta * dt**2), gamma / (beta * dt)
        self.a2, self.a3 = 1 / (beta * dt), 1 / (2 * beta) - 1
        self.a4, self.a5 = gamma / beta - 1, dt / 2 * (gamma / beta - 2)
        Kh = self.a0 * self.M + self.a1 * self.D + self.K
        self.Khinv = np.linalg.inv(Kh)
        self.bdofs = []
        for b in rotor.nonlinear_bearings:
            self.bdofs += [rotor.dof(b.node, "x"), rotor.dof(b.node, "y")]
        self.bdofs = np.array(self.bdofs)
        self.S = self.Khinv[np.ix_(self.bdofs, self.bdofs)]
        self.Z = self.Khinv[:, self.bdofs]
        self._core = rotor._core()

    def coupling_load(self, t):
        # the misalignment load of the coupling at constant speed (the core's formula)
        return self._core.coupling_load(self.w * t, self.w, 0.0)

    def forces(self, qb, vb):
        f = np.empty(len(qb))
        for i, b in enumerate(self.rotor.nonlinear_bearings):
            f[2 * i : 2 * i + 2] = short_force(
                b, qb[2 * i], qb[2 * i + 1], vb[2 * i], vb[2 * i + 1], self.w
            )
        return f

    def run(self, q, v, steps):
        M, D = self.M, self.D
        a = np.linalg.solve(
            M, self.W + self.coupling_load(0.0) + self._fb(q, v) - D @ v - self.K @ q
        )
        bd = self.bdofs
        for k in range(steps):
            rhs = (
                self.W
                + self.coupling_load((k + 1) * self.dt)
                + M @ (self.a0 * q + self.a2 * v + self.a3 * a)
                + D @ (self.a1 * q + self.a4 * v + self.a5 * a)
            )
            qlin = self.Khinv @ rhs
            qb = qlin[bd] + self.S @ self.forces(q[bd], v[bd])
            for _ in range(20):
                vb = self.a1 * (qb - q[bd]) - self.a4 * v[bd] - self.a5 * a[bd]
                f = self.forces(qb, vb)
                r = qb - qlin[bd] - self.S @ f
                J = np.empty((len(qb), len(qb)))
                h = 1e-9
                for j in range(len(qb)):
                    e = np.zeros(len(qb))
                    e[j] = h
                    fp = self.forces(
                        qb + e, self.a1 * (qb + e - q[bd]) - self.a4 * v[bd] - self.a5 * a[bd]
                    )
                    J[:, j] = (fp - f) / h
                dq = np.linalg.solve(np.eye(len(qb)) - self.S @ J, -r)
                qb = qb + dq
                if np.max(np.abs(dq)) < 1e-10 * 4.2e-4:
                    break
            vb = self.a1 * (qb - q[bd]) - self.a4 * v[bd] - self.a5 * a[bd]
            qn = qlin + self.Z @ self.forces(qb, vb)
            an = self.a0 * (qn - q) - self.a2 * v - self.a3 * a
            vn = v + self.dt * 0.5 * (a + an)
            q, v, a = qn, vn, an
        return q

    def _fb(self, q, v):
        f = np.zeros_like(q)
        f[self.bdofs] = self.forces(q[self.bdofs], v[self.bdofs])
        return f


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=0.2, help="simulated time, s")
    args = ap.parse_args()
    rotor = mr.examples.misaligned_rotor()
    rotor.couplings[0].radial_offset = 2e-6
    w = 500.0
    dt = 2 * np.pi / w / 256
    steps = int(round(args.duration / dt))
    eq_q = rotor._core().static_equilibrium(w)[0]

    rotor.simulate(w, 10 * dt, dt, initial="equilibrium", nodes=[0])  # warm-up (imports, caches)
    t = time.perf_counter()
    ds = rotor.simulate(w, steps * dt, dt, initial="equilibrium", nodes=[0])
    t_rust = time.perf_counter() - t

    nm = NumpyNewmark(rotor, w, dt)
    n_np = max(steps // 100, 10)
    t = time.perf_counter()
    nm.run(eq_q, np.zeros(rotor.n_dof), n_np)
    t_np = (time.perf_counter() - t) * steps / n_np

    m = rotor.matrices()
    M, K, W = m["M"], m["K"], m["W"]
    D = m["C"] + w * m["G"]
    Minv = np.linalg.inv(M)
    n = rotor.n_dof
    bd = nm.bdofs

    def rhs(t, s):
        q, v = s[:n], s[n:]
        f = W + nm.coupling_load(t) - D @ v - K @ q
        f[bd] += nm.forces(q[bd], v[bd])
        return np.concatenate([v, Minv @ f])

    t_ivp_end = min(args.duration, 0.002)
    t = time.perf_counter()
    sol = solve_ivp(
        rhs,
        (0, t_ivp_end),
        np.concatenate([eq_q, np.zeros(n)]),
        method="LSODA",
        rtol=1e-8,
        atol=1e-12,
    )
    t_ivp = (time.perf_counter() - t) * args.duration / t_ivp_end

    print(f"model: Table 1 rotor, {n} DOFs, 4 short bearings, {w} rad/s, dt = {dt:.3e} s")
    print(
        f"mrrotor (Rust)       {steps / t_rust:12.0f} steps/s   {t_rust:8.3f} s for "
        f"{args.duration} s simulated  ({ds.attrs['stats_newton_evaluations']} evaluations)"
    )
    print(
        f"NumPy, same algorithm {steps / t_np:11.0f} steps/s   {t_np:8.3f} s (extrapolated "
        f"from {n_np} steps)  -> mrrotor is {t_np / t_rust:.0f}x faster"
    )
    print(
        f"SciPy solve_ivp LSODA {'':>11s}            {t_ivp:8.3f} s (extrapolated from "
        f"{t_ivp_end} s, {sol.nfev} evaluations) -> mrrotor is {t_ivp / t_rust:.0f}x faster"
    )


if __name__ == "__main__":
    main()
