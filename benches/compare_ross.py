"""mrrotor against ROSS on the same rotor: modal analysis, linear unbalance response, linear
time response and a time response on nonlinear (short journal) bearings, times and results,
in one run.

ROSS runs in its own Python (it is not a dependency of mrrotor, and the two need not share a
Python version): this script calls it through a subprocess and runs mrrotor here.

    python benches/compare_ross.py [--ross-python /work/venvs/ross/bin/python] [--speeds 500]
        [--parts linear,time,nonlinear] [--revs 30] [--ross-steps 128,1024,2048]

(about 4 minutes with the defaults on a loaded 2-core machine, most of it ROSS's nonlinear
runs: ``--ross-steps`` and ``--revs`` size them).

Skipped with a message when that Python cannot import ross. Prints the largest relative
differences and the time ratios ROSS / mrrotor (each timing the best of a few repeats, ROSS on
a freshly built rotor each time since it caches results per rotor; its cached repeat is
printed too). Run it on an otherwise idle machine, with OPENBLAS_NUM_THREADS=1.

The rotor is built on the ROSS side from ROSS's own element readers (``read_toml_data`` of
each table of the saved model), with the model's rotor-level stiffness-proportional damping put
on every shaft element, so that ROSS 2.x, whose ``Rotor`` has no rotor-level damping and cannot
load a file saved by ROSS 3.x, runs the same model.

Time responses (ROSS ``Rotor.time_response(..., method="newmark")``, ``ross.utils.newmark``):
ROSS solves the full n x n system of its Newmark step with ``numpy.linalg.solve`` each step
(numba-compiled; the compilation is timed separately, on a first call of a few steps) and takes
the state-dependent forces of ``add_to_RHS`` at the state of the previous step. The nonlinear
case: the linear bearings at nodes 1 and 9 replaced by short (Ocvirk, Gumbel pi-film) journal
bearings, gravity, the unbalance at node 4; on the ROSS side the film forces come from the
vectorized numpy closed form ``FILM_SOURCE`` (checked here against ``mrrotor.ShortBearing``),
on the mrrotor side from ``mr.ShortBearing`` inside ``mr.simulate`` (Newton iteration on the
bearing DOFs at every step).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
MODEL = HERE.parent / "tests" / "fixtures" / "ross" / "stepped_rotor.toml"
UNBALANCE = (4, 1e-4, 0.0)  # node, kg m, rad
SPEEDS_MODAL = [0.0, 500.0, 1500.0]
# the nonlinear case: two short bearings replacing the linear ones (nodes 1 and 9, journal
# diameter 50 mm), gravity, the unbalance above
FILM = {"radius": 0.025, "length": 0.02, "clearance": 1e-4, "viscosity": 0.02}
FILM_NODES = (1, 9)
GRAVITY = 9.81

# Short-bearing film force, the closed form of docs/physics.md section 3, in numpy: what a ROSS
# user writes for add_to_RHS. The arc g > 0 is integrated after the Sommerfeld substitution
# 1 - eps cos(psi) = (1 - eps^2) / (1 + eps cos(gamma)), psi = T - atan2(y, x), where the
# integrands become trigonometric polynomials in gamma.
FILM_SOURCE = r'''
def short_film(x, y, vx, vy, speed, radius, length, clearance, viscosity):
    """Film force (Fx, Fy) on the journal (N) of short bearings, arrays of journal states."""
    eps = np.hypot(x, y) / clearance
    phi = np.arctan2(y, x)
    cp, sp = np.cos(phi), np.sin(phi)
    a = 2 * vx + speed * y
    b = 2 * vy - speed * x
    ar = a * cp + b * sp  # g = ar cos(psi) + bt sin(psi)
    bt = -a * sp + b * cp
    mid = np.arctan2(bt, ar)  # the positive half circle is mid -/+ pi/2
    k = np.sqrt((1 + eps) / (1 - eps))

    def gamma(psi):  # tan(gamma / 2) = k tan(psi / 2), continuous in psi
        return psi + 2 * np.arctan((k - 1) * np.sin(psi) / ((1 + k) + (1 - k) * np.cos(psi)))

    g0, g1 = gamma(mid - np.pi / 2), gamma(mid + np.pi / 2)
    s0, s1, s = np.sin(g0), np.sin(g1), 1 - eps**2
    d2 = np.sin(2 * g1) - np.sin(2 * g0)
    jcc = ((0.5 + eps**2) * (g1 - g0) + 0.25 * d2 + 2 * eps * (s1 - s0)) / s**2.5
    jcs = (0.5 * (s1**2 - s0**2) - eps * (np.cos(g1) - np.cos(g0))) / s**2
    jss = (0.5 * (g1 - g0) - 0.25 * d2) / s**1.5
    f = -viscosity * radius * length**3 / (2 * clearance**3)
    fr = f * (ar * jcc + bt * jcs)
    ft = f * (ar * jcs + bt * jss)
    return fr * cp - ft * sp, fr * sp + ft * cp
'''

ROSS_SCRIPT = r"""
import inspect, json, sys, time, warnings
import numpy as np
warnings.simplefilter("ignore")
import ross as rs
from ross.utils import load_data
import ross.rotor_assembly as ra

cfg = json.loads(sys.argv[1])
exec(cfg["film_source"])


def build(drop=()):
    # the saved model from ROSS's element readers, the rotor-level beta on each shaft element
    data = load_data(cfg["model"])
    beta = float(data["parameters"].get("beta") or 0.0)
    shaft, disks, bearings = [], [], []
    for key, d in data.items():
        if key in ("parameters", "ross_version"):
            continue
        cls = getattr(ra, key.split("_")[0])
        if cls is ra.ShaftElement:
            shaft.append(cls.read_toml_data({**d, "beta": d.get("beta") or beta}))
        elif cls is ra.DiskElement:
            disks.append(cls.read_toml_data(d))
        else:
            b = cls.read_toml_data(d)
            if b.n not in drop:
                bearings.append(b)
    return rs.Rotor(shaft, disks, bearings)


def node_xy(y, nd, node, spr):
    # the last revolution of the x, y DOFs of a node
    return y[-spr:, nd * node].tolist(), y[-spr:, nd * node + 1].tolist()


node, me, ph = cfg["unbalance"]
repeats = cfg["repeats"]
out = {"version": rs.__version__}
if "linear" in cfg["parts"]:
    best = float("inf")
    for _ in range(repeats):
        rotor = build()  # a fresh rotor: ROSS caches run_modal per rotor
        t = time.perf_counter()
        res = {}
        for w in cfg["speeds_modal"]:
            m = rotor.run_modal(w, num_modes=48, sparse=False)
            keep = [k for k, s in enumerate(m.shapes)
                    if s.mode_type == "Lateral" and m.damping_ratio[k] < 0.999 and m.wd[k] > 0]
            res[str(w)] = [float(m.wd[k] / (2 * np.pi)) for k in keep][:8]
        best = min(best, time.perf_counter() - t)
    out["modal"] = res
    out["modal_seconds"] = best
    speeds = np.linspace(0.0, cfg["max_speed"], cfg["n_speeds"])
    # the speeds are speed_range in ROSS 3, frequency in ROSS 2
    params = inspect.signature(rs.Rotor.run_unbalance_response).parameters
    kw = {"speed_range" if "speed_range" in params else "frequency": speeds}
    best = float("inf")
    for _ in range(repeats):
        rotor = build()
        t = time.perf_counter()
        r = rotor.run_unbalance_response(int(node), me, ph, **kw)
        best = min(best, time.perf_counter() - t)
    out["unbalance_seconds"] = best
    t = time.perf_counter()  # again on the same rotor: ROSS caches its matrices per speed
    rotor.run_unbalance_response(int(node), me, ph, **kw)
    out["unbalance_cached_seconds"] = time.perf_counter() - t
    fr = r.forced_resp
    out["x"] = [[float(v.real), float(v.imag)] for v in fr[6 * int(node)]]
    out["y"] = [[float(v.real), float(v.imag)] for v in fr[6 * int(node) + 1]]


def timed_response(rotor, w, spr, revs, add=None):
    # best of the repeats of one Newmark run from rest, steps per revolution spr
    dt = 2 * np.pi / w / spr
    t = np.arange(spr * revs + 1) * dt
    F = rotor.unbalance_force_over_time([int(node)], [me], [ph], w, t).T
    if add is not None:
        ey = np.zeros(rotor.ndof)
        ey[1::rotor.number_dof] = 1.0
        F = F - cfg["gravity"] * (rotor.M() @ ey)  # W = M g, g along -y
    kw = {} if add is None else {"add_to_RHS": add}
    best = float("inf")
    for _ in range(cfg["time_repeats"]):
        t0 = time.perf_counter()
        _, y, _ = rotor.time_response(w, F, t, method="newmark", **kw)
        best = min(best, time.perf_counter() - t0)
    return best, len(t) - 1, y


t0 = time.perf_counter()  # the first call compiles ross.utils._converge_newmark (numba)
rotor = build()
tt = np.arange(4) * 1e-4
rotor.time_response(100.0, np.zeros((4, rotor.ndof)), tt, method="newmark")
out["newmark_first_call_seconds"] = time.perf_counter() - t0
w = cfg["speed"]
spr = cfg["steps_per_rev"]
if "time" in cfg["parts"]:
    sec, n, y = timed_response(build(), w, spr, cfg["revs"])
    out["time"] = {"seconds": sec, "steps": n, "ndof": int(y.shape[1])}
    out["time"]["x"], out["time"]["y"] = node_xy(y, 6, int(node), spr)
if "nonlinear" in cfg["parts"]:
    rotor = build(drop=cfg["film_nodes"])
    nd = rotor.number_dof
    ix = np.array([nd * n for n in cfg["film_nodes"]])
    iy = ix + 1
    film = cfg["film"]

    def film_force(step, disp_resp, velc_resp, **state):
        f = np.zeros(rotor.ndof)
        x, y, vx, vy = disp_resp[ix], disp_resp[iy], velc_resp[ix], velc_resp[iy]
        f[ix], f[iy] = short_film(x, y, vx, vy, w, **film)
        return f

    out["nonlinear"] = []
    for s in cfg["ross_steps"]:
        sec, n, y = timed_response(rotor, w, s, cfg["revs"], add=film_force)
        run = {"steps_per_rev": s, "seconds": sec, "steps": n, "orbits": {}}
        for k in cfg["orbit_nodes"]:
            run["orbits"][str(k)] = node_xy(y, nd, k, s)
        out["nonlinear"].append(run)
print(json.dumps(out))
"""


def run_ross(python: str, cfg: dict) -> dict | None:
    try:
        probe = subprocess.run([python, "-c", "import ross"], capture_output=True, text=True)
    except OSError:  # no such interpreter
        return None
    if probe.returncode != 0:
        return None
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as f:
        f.write(ROSS_SCRIPT)
    try:
        env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
        out = subprocess.run(
            [python, f.name, json.dumps(cfg)], capture_output=True, text=True, env=env
        )
    finally:
        os.unlink(f.name)
    if out.returncode != 0:
        sys.exit(f"the ROSS run failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def best_of(fn, repeats: int):
    best, res = float("inf"), None
    for _ in range(repeats):
        t = time.perf_counter()
        res = fn()
        best = min(best, time.perf_counter() - t)
    return best, res


def orbit(x, y) -> tuple[float, float, float]:
    """Mean position (x, y) and largest distance from it of an orbit (m)."""
    x, y = np.asarray(x), np.asarray(y)
    return float(x.mean()), float(y.mean()), float(np.hypot(x - x.mean(), y - y.mean()).max())


def film_check(mr) -> float:
    """Largest difference of FILM_SOURCE from mr.ShortBearing over random journal states,
    relative to the force's size."""
    ns: dict = {"np": np}
    exec(FILM_SOURCE, ns)
    rng = np.random.default_rng(0)
    n, c, w = 10000, FILM["clearance"], 300.0
    r, th = rng.uniform(0.0, 0.95, n) * c, rng.uniform(-np.pi, np.pi, n)
    v = rng.normal(0.0, 1.0, (2, n)) * c * w * rng.uniform(0.0, 2.0, n)
    args = (r * np.cos(th), r * np.sin(th), v[0], v[1])
    ref = mr.ShortBearing(node=0, **FILM).force(*args, w)
    fx, fy = ns["short_film"](*args, w, **FILM)
    return float(np.max(np.hypot(fx - ref[..., 0], fy - ref[..., 1]) / np.hypot(*ref.T)))


def compare_linear(mr, rotor, ross, args) -> None:
    t_modal, modal = best_of(lambda: {w: rotor.modal(w)[:8] for w in SPEEDS_MODAL}, args.repeats)
    speeds = np.linspace(0.0, args.max_speed, args.speeds)
    node = UNBALANCE[0]
    t_unb, resp = best_of(
        lambda: rotor.unbalance_response(speeds, nodes=[node], unbalances=[UNBALANCE]),
        args.repeats,
    )
    df = 0.0
    for w in SPEEDS_MODAL:
        f = np.asarray(ross["modal"][str(w)])
        k = min(f.size, len(modal[w]))
        df = max(df, float(np.max(np.abs(f[:k] / modal[w].frequency_hz[:k] - 1))))
    d = resp.sel(node=node)
    rx = np.array([complex(*v) for v in ross["x"]])
    ry = np.array([complex(*v) for v in ross["y"]])
    mx = d.x_amplitude.values * np.exp(1j * d.x_phase.values)
    my = d.y_amplitude.values * np.exp(1j * d.y_phase.values)
    scale = max(np.abs(rx).max(), np.abs(ry).max())
    du = max(np.abs(rx - mx).max(), np.abs(ry - my).max()) / scale
    print(f"modal, 3 speeds:       largest relative frequency difference {df:.2e}")
    print(
        f"  ROSS {ross['modal_seconds'] * 1e3:8.1f} ms   mrrotor {t_modal * 1e3:8.1f} ms   "
        f"ratio {ross['modal_seconds'] / t_modal:6.2f}"
    )
    print(f"unbalance response, {args.speeds} speeds: largest difference {du:.2e} of the peak")
    print(
        f"  ROSS {ross['unbalance_seconds'] * 1e3:8.1f} ms   mrrotor {t_unb * 1e3:8.1f} ms   "
        f"ratio {ross['unbalance_seconds'] / t_unb:6.2f}   (solver: {resp.attrs['solver']})"
    )
    cached = ross["unbalance_cached_seconds"]
    print(
        f"  ROSS again on the same rotor (its cache) {cached * 1e3:8.1f} ms   "
        f"ratio {cached / t_unb:6.2f}"
    )


def timed_simulate(rotor, speed: float, spr: int, revs: int, nodes, repeats: int):
    """Best time of mrrotor.simulate from rest over ``revs`` revolutions at ``spr`` steps per
    revolution (after one short warm-up run), and the response."""
    dt = 2 * np.pi / speed / spr
    rotor.simulate(speed, 8 * dt, dt, nodes=nodes)  # warm-up: first-call costs are not steps
    return best_of(lambda: rotor.simulate(speed, revs * spr * dt, dt, nodes=nodes), repeats)


def compare_time(mr, rotor, ross, args) -> None:
    """Linear bearings: both Newmark runs from rest against each other and against the
    frequency-domain steady state (which the runs approach as the transient decays)."""
    node, me, ph = UNBALANCE
    d = rotor.model_dump()
    disk = next(k for k in d["disks"] if k["node"] == node)
    disk["unbalance"], disk["unbalance_phase"] = me, ph
    unb = mr.Rotor.model_validate(d)
    spr, w, revs = args.steps_per_rev, args.speed, args.revs
    sec, res = timed_simulate(unb, w, spr, revs, [node], args.repeats)
    n = revs * spr
    mx, my = res.x.sel(node=node).values[-spr:], res.y.sel(node=node).values[-spr:]
    rt = ross["time"]
    rx, ry = np.asarray(rt["x"]), np.asarray(rt["y"])
    h = rotor.unbalance_response([w], nodes=[node], unbalances=[UNBALANCE]).sel(node=node)
    ax, ay = float(h.x_amplitude.values[0]), float(h.y_amplitude.values[0])
    scale = max(ax, ay)
    dmr = max(np.abs(mx - rx).max(), np.abs(my - ry).max()) / scale

    def amp_err(x, y):
        return max(abs((x.max() - x.min()) / 2 - ax), abs((y.max() - y.min()) / 2 - ay)) / scale

    print(
        f"linear time response, {w:g} rad/s, {spr} steps/rev, {revs} revs from rest "
        f"(ROSS {rt['ndof']} DOFs, mrrotor {rotor.n_dof}):"
    )
    print(
        f"  last revolution at node {node}: largest difference ROSS - mrrotor {dmr:.2e} of the "
        f"amplitude; half peak-to-peak against the frequency-domain amplitude: ROSS "
        f"{amp_err(rx, ry):.2e}, mrrotor {amp_err(mx, my):.2e}"
    )
    print(
        f"  ROSS {rt['steps'] / rt['seconds']:10.0f} steps/s   mrrotor {n / sec:10.0f} steps/s"
        f"   ratio {rt['seconds'] / sec * n / rt['steps']:6.1f}"
    )


def nonlinear_rotor(mr, rotor):
    d = rotor.model_dump()
    node, me, ph = UNBALANCE
    d["bearings"] = [
        {"kind": "short", "node": b["node"], **FILM} if b["node"] in FILM_NODES else b
        for b in d["bearings"]
    ]
    disk = next(k for k in d["disks"] if k["node"] == node)
    disk["unbalance"], disk["unbalance_phase"] = me, ph
    d["gravity"] = GRAVITY
    return mr.Rotor.model_validate(d)


def compare_nonlinear(mr, rotor, ross, args) -> None:
    """Short bearings: steady orbits after ``revs`` revolutions from rest, each side at its own
    steps per revolution, against mrrotor at the finest step as the reference."""
    nl = nonlinear_rotor(mr, rotor)
    w, revs = args.speed, args.revs
    nodes = [FILM_NODES[0], UNBALANCE[0], FILM_NODES[1]]
    c = FILM["clearance"]
    own = sorted({args.steps_per_rev, args.reference_steps})
    runs = {s: timed_simulate(nl, w, s, revs, nodes, args.repeats) for s in own}
    ref = runs[args.reference_steps][1]

    def orbits_mr(res, s):
        return {
            k: orbit(res.x.sel(node=k).values[-s:], res.y.sel(node=k).values[-s:]) for k in nodes
        }

    oref = orbits_mr(ref, args.reference_steps)

    def errs(o):
        # mean position relative to the clearance, orbit radius relative to the reference's
        dm = max(np.hypot(o[k][0] - oref[k][0], o[k][1] - oref[k][1]) / c for k in nodes)
        dr = max(abs(o[k][2] / oref[k][2] - 1) for k in nodes)
        return dm, dr

    print(
        f"short bearings (nodes {FILM_NODES[0]}, {FILM_NODES[1]}: R {FILM['radius']} m, "
        f"L {FILM['length']} m, c {c} m, mu {FILM['viscosity']} Pa s), gravity, unbalance "
        f"{UNBALANCE[1]} kg m at node {UNBALANCE[0]}, {w:g} rad/s, {revs} revs from rest:"
    )
    print(f"  film closed form in numpy against mr.ShortBearing: {film_check(mr):.1e} relative")
    k = UNBALANCE[0]
    print(
        f"  reference: mrrotor at {args.reference_steps} steps/rev, node {k} orbit mean "
        f"({oref[k][0]:.4e}, {oref[k][1]:.4e}) m, radius {oref[k][2]:.4e} m"
    )
    print(
        "  run                      steps/s   mean - ref [c]   radius / ref - 1   "
        "(largest over nodes " + ", ".join(map(str, nodes)) + ")"
    )
    for s in own:
        sec, res = runs[s]
        dm, dr = errs(orbits_mr(res, s))
        print(f"  mrrotor {s:6d} steps/rev {revs * s / sec:10.0f}   {dm:12.2e}   {dr:14.2e}")
    sec_mr = runs[args.steps_per_rev][0] / (revs * args.steps_per_rev)
    for run in ross["nonlinear"]:
        s = run["steps_per_rev"]
        o = {k: orbit(*run["orbits"][str(k)]) for k in nodes}
        dm, dr = errs(o)
        sec = run["seconds"] / run["steps"]
        print(
            f"  ROSS    {s:6d} steps/rev {1 / sec:10.0f}   {dm:12.2e}   {dr:14.2e}   "
            f"time per step {sec / sec_mr:6.1f} x mrrotor's at {args.steps_per_rev}"
        )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ross-python", default="/work/venvs/ross/bin/python")
    ap.add_argument("--parts", default="linear,time,nonlinear", help="comma-separated")
    ap.add_argument("--speeds", type=int, default=500, help="speeds of the unbalance response")
    ap.add_argument("--max-speed", type=float, default=3000.0, help="rad/s")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument(
        "--time-repeats", type=int, default=1, help="repeats of each ROSS time response (long runs)"
    )
    ap.add_argument("--speed", type=float, default=300.0, help="rad/s, time responses")
    ap.add_argument("--revs", type=int, default=30, help="revolutions of the time responses")
    ap.add_argument(
        "--steps-per-rev", type=int, default=128, help="mrrotor's step and the linear runs'"
    )
    ap.add_argument("--reference-steps", type=int, default=2048, help="mrrotor's reference")
    ap.add_argument(
        "--ross-steps", default="128,1024,2048", help="ROSS's steps/rev, nonlinear case"
    )
    args = ap.parse_args()
    parts = [p for p in args.parts.split(",") if p]
    cfg = {
        "model": str(MODEL),
        "parts": parts,
        "unbalance": list(UNBALANCE),
        "repeats": args.repeats,
        "time_repeats": args.time_repeats,
        "speeds_modal": SPEEDS_MODAL,
        "n_speeds": args.speeds,
        "max_speed": args.max_speed,
        "speed": args.speed,
        "revs": args.revs,
        "steps_per_rev": args.steps_per_rev,
        "ross_steps": [int(s) for s in args.ross_steps.split(",") if s],
        "film": FILM,
        "film_nodes": list(FILM_NODES),
        "orbit_nodes": [FILM_NODES[0], UNBALANCE[0], FILM_NODES[1]],
        "gravity": GRAVITY,
        "film_source": FILM_SOURCE,
    }
    ross = run_ross(args.ross_python, cfg)
    if ross is None:
        print(f"skipped: {args.ross_python} cannot import ross (pip install ross-rotordynamics)")
        return 0

    import mrrotor as mr

    rotor = mr.Rotor.from_ross(MODEL)
    print(f"model: {MODEL.name} ({rotor.n_dof} DOFs in mrrotor), ROSS {ross['version']}")
    print(
        f"ROSS's first Newmark call (numba compilation of its step): "
        f"{ross['newmark_first_call_seconds']:.1f} s, not counted below"
    )
    if "linear" in parts:
        compare_linear(mr, rotor, ross, args)
    if "time" in parts:
        compare_time(mr, rotor, ross, args)
    if "nonlinear" in parts:
        compare_nonlinear(mr, rotor, ross, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
