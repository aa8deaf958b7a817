//! Hand-built models and test bearing laws shared by the integrator and equilibrium tests.

use faer::Mat;

use crate::linalg::SparseMatrix;

use crate::bearing::{Bearing, ForceJacobian, JournalState};
use crate::error::{Error, Result};
use crate::fe::assemble::{Assembled, NonlinearBearing, Unbalance};
use crate::integrate::profile::SpeedProfile;
use crate::integrate::run::stepper_for;
use crate::integrate::{InitialState, NewmarkOptions, Outcome, Simulator, Stepper};
use crate::model::{RotorSpec, ShortBearingSpec};

pub fn empty_spec() -> RotorSpec {
    RotorSpec {
        shafts: vec![],
        couplings: vec![],
        disks: vec![],
        bearings: vec![],
        damping_beta: 0.0,
        gravity: 0.0,
        misalignment_model: Default::default(),
        ..Default::default()
    }
}

pub fn diag(v: &[f64]) -> Mat<f64> {
    Mat::from_fn(v.len(), v.len(), |i, j| if i == j { v[i] } else { 0.0 })
}

/// 1 node, 4 uncoupled DOFs: x, y with mass m and stiffness k, rotations stiff and light.
pub fn oscillator(m: f64, k: f64, c: f64) -> Assembled {
    assembled(
        diag(&[m, m, 1e-3, 1e-3]),
        Mat::zeros(4, 4),
        diag(&[k, k, 10.0, 10.0]),
        diag(&[c, c, 0.0, 0.0]),
    )
}

/// The journal bearings of [`short_bearing_rotor`]: R 15 mm, L 10 mm, c 0.1 mm, 0.02 Pa s.
pub fn short_test_bearing(node: usize) -> ShortBearingSpec {
    ShortBearingSpec {
        node,
        support: None,
        radius: 0.015,
        length: 0.01,
        clearance: 1e-4,
        viscosity: 0.02,
    }
}

/// A shaft of 4 elements (0.8 m, 30 mm) with a 5 kg disk at node 2, on two short journal
/// bearings at the ends (R 15 mm, L 10 mm, c 0.1 mm, 0.02 Pa s), gravity, stiffness-proportional
/// damping and an unbalance of 2e-5 kg m at the disk: a strongly nonlinear rotor (eccentricity
/// ratio ~0.7 at 300 rad/s).
pub fn short_bearing_rotor() -> Assembled {
    use crate::bearing::short::ShortBearing;
    let mut asm = shaft(4, 0.2, 0.03, 2, (5.0, 0.02, 0.04), (0.0, 0.0));
    asm.c = asm.k.map(|_, _, v| 1e-5 * v);
    for node in [0, 4] {
        let law = ShortBearing::new(&short_test_bearing(node)).unwrap();
        asm.bearings.push(nonlinear(node, law));
    }
    for i in (1..asm.n_dof).step_by(4) {
        asm.gravity[i] = -9.81 * asm.m[(i, i)];
    }
    asm.unbalances.push(unbalance(2, 2e-5, 0.3));
    asm
}

/// An Assembled value from its (dense) parts (node_dof: one node every 4 DOFs).
pub fn assembled(m: Mat<f64>, g: Mat<f64>, k: Mat<f64>, c: Mat<f64>) -> Assembled {
    from_parts(
        SparseMatrix::from_dense(&m),
        SparseMatrix::from_dense(&g),
        SparseMatrix::from_dense(&k),
        SparseMatrix::from_dense(&c),
    )
}

/// An Assembled value from its sparse parts (node_dof: one node every 4 DOFs).
pub fn from_parts(m: SparseMatrix, g: SparseMatrix, k: SparseMatrix, c: SparseMatrix) -> Assembled {
    let n = m.nrows();
    Assembled {
        spec: empty_spec(),
        n_dof: n,
        node_dof: (0..n / 4).map(|i| 4 * i).collect(),
        m,
        g,
        k,
        c,
        gravity: vec![0.0; n],
        unbalances: vec![],
        bearings: vec![],
        couplings: vec![],
    }
}

/// The step of the Table 1 runs: 256 a revolution at 500 rad/s.
pub const TABLE1_STEP: f64 = 2.0 * std::f64::consts::PI / 500.0 / 256.0;

/// The speed ramp 300 -> 600 rad/s over the first 50 ms.
pub fn ramp_300_600() -> SpeedProfile {
    SpeedProfile::Ramp {
        start_speed: 300.0,
        end_speed: 600.0,
        start_time: 0.0,
        end_time: 0.05,
    }
}

/// A stepper of `asm` with `o`, started from rest under `profile` with step `h`, after `steps`
/// steps.
pub fn steps_from_rest<'a>(
    asm: &'a Assembled,
    o: NewmarkOptions,
    profile: &SpeedProfile,
    h: f64,
    steps: usize,
) -> Stepper<'a> {
    scaled_steps_from_rest(asm, o, profile, h, steps, |_| 0.0).0
}

/// [`steps_from_rest`] and the largest `scale_of` the stepper after a step (the scale of a
/// comparison of runs).
pub fn scaled_steps_from_rest<'a>(
    asm: &'a Assembled,
    o: NewmarkOptions,
    profile: &SpeedProfile,
    h: f64,
    steps: usize,
    scale_of: impl Fn(&Stepper<'a>) -> f64,
) -> (Stepper<'a>, f64) {
    let mut st = stepper_for(asm, o).unwrap();
    st.start(profile, &InitialState::Rest, h).unwrap();
    let mut scale = 0.0f64;
    for _ in 0..steps {
        st.step().unwrap();
        scale = scale.max(scale_of(&st));
    }
    (st, scale)
}

/// A simulation of `asm` with `opts` at the constant `speed` from rest to `t_end`, step `dt`.
pub fn run_from_rest(
    asm: &Assembled,
    opts: NewmarkOptions,
    speed: f64,
    t_end: f64,
    dt: f64,
) -> Outcome {
    let mut sim = Simulator::new(asm, opts).unwrap();
    sim.run(
        &SpeedProfile::Constant(speed),
        t_end,
        dt,
        &InitialState::Rest,
    )
}

/// max |a_i|.
pub fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// max |a_i - b_i|.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Isotropic spring-damper with cubic hardening, a cross-coupled stiffness and a wall:
/// F = -(k1 + k3 r^2) (x, y) - kc (y, -x) - cd (vx, vy). Contact error for r >= contact_ratio c.
#[derive(Debug, Clone)]
pub struct CubicBearing {
    pub k1: f64,
    pub k3: f64,
    pub kc: f64,
    pub cd: f64,
    pub clearance: f64,
    pub contact_ratio: f64,
    /// Report a zero Jacobian (turns Newton into the paper's fixed point).
    pub zero_jacobian: bool,
    pub label: String,
}

impl CubicBearing {
    pub fn new(k1: f64, k3: f64, kc: f64, cd: f64, clearance: f64) -> Self {
        CubicBearing {
            k1,
            k3,
            kc,
            cd,
            clearance,
            contact_ratio: 1.0,
            zero_jacobian: false,
            label: "cubic".into(),
        }
    }
}

impl Bearing for CubicBearing {
    fn clearance(&self) -> f64 {
        self.clearance
    }
    fn force(&self, s: &JournalState, speed: f64) -> Result<[f64; 2]> {
        Ok(self.force_jacobian(s, speed)?.force)
    }
    fn force_jacobian(&self, s: &JournalState, _speed: f64) -> Result<ForceJacobian> {
        let r2 = s.x * s.x + s.y * s.y;
        let e = r2.sqrt() / self.clearance;
        if e.is_nan() || e >= self.contact_ratio {
            return Err(Error::Contact {
                bearing: self.name(),
                eccentricity_ratio: e,
            });
        }
        let ks = self.k1 + self.k3 * r2;
        let force = [
            -ks * s.x - self.kc * s.y - self.cd * s.vx,
            -ks * s.y + self.kc * s.x - self.cd * s.vy,
        ];
        let jac = if self.zero_jacobian {
            [[0.0; 4]; 2]
        } else {
            [
                [
                    -ks - 2.0 * self.k3 * s.x * s.x,
                    -2.0 * self.k3 * s.x * s.y - self.kc,
                    -self.cd,
                    0.0,
                ],
                [
                    -2.0 * self.k3 * s.x * s.y + self.kc,
                    -ks - 2.0 * self.k3 * s.y * s.y,
                    0.0,
                    -self.cd,
                ],
            ]
        };
        Ok(ForceJacobian { force, jac })
    }
    fn name(&self) -> String {
        format!("{} test bearing", self.label)
    }
}

pub fn nonlinear(node: usize, law: impl Bearing + 'static) -> NonlinearBearing {
    NonlinearBearing {
        node,
        dof_x: 4 * node,
        dof_y: 4 * node + 1,
        support: None,
        law: Box::new(law),
    }
}

pub fn unbalance(node: usize, me: f64, phase: f64) -> Unbalance {
    Unbalance {
        dof_x: 4 * node,
        dof_y: 4 * node + 1,
        me,
        phase,
    }
}

/// A steel shaft of `n_el` Euler-Bernoulli elements (length l each, diameter d), with a disk
/// (mass, Id, Ip) at `disk_node` and optional linear support springs (k, c) at the end nodes.
/// DOFs [x, y, rx, ry] per node, ry = du/dz, rx = -dv/dz.
pub fn shaft(
    n_el: usize,
    l: f64,
    d: f64,
    disk_node: usize,
    disk: (f64, f64, f64),
    support: (f64, f64),
) -> Assembled {
    let nn = n_el + 1;
    let n = 4 * nn;
    let (rho, e) = (7800.0, 2.1e11);
    let area = std::f64::consts::PI * d * d / 4.0;
    let inertia = std::f64::consts::PI * d.powi(4) / 64.0;
    let mut m = SparseMatrix::zeros(n, n);
    let mut k = SparseMatrix::zeros(n, n);
    let mut g = SparseMatrix::zeros(n, n);
    let mut c = SparseMatrix::zeros(n, n);
    let ke = {
        let f = e * inertia / l.powi(3);
        [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
        ]
        .map(|r| r.map(|v| v * f))
    };
    let me = {
        let f = rho * area * l / 420.0;
        [
            [156.0, 22.0 * l, 54.0, -13.0 * l],
            [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
            [54.0, 13.0 * l, 156.0, -22.0 * l],
            [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
        ]
        .map(|r| r.map(|v| v * f))
    };
    for el in 0..n_el {
        let (a, b) = (4 * el, 4 * (el + 1));
        // x-z plane: (x, ry) ; y-z plane: (y, -rx)
        let xz = [(a, 1.0), (a + 3, 1.0), (b, 1.0), (b + 3, 1.0)];
        let yz = [(a + 1, 1.0), (a + 2, -1.0), (b + 1, 1.0), (b + 2, -1.0)];
        for plane in [xz, yz] {
            for (i, &(di, si)) in plane.iter().enumerate() {
                for (j, &(dj, sj)) in plane.iter().enumerate() {
                    k[(di, dj)] += si * sj * ke[i][j];
                    m[(di, dj)] += si * sj * me[i][j];
                }
            }
        }
    }
    let (md, id, ip) = disk;
    let dn = 4 * disk_node;
    m[(dn, dn)] += md;
    m[(dn + 1, dn + 1)] += md;
    m[(dn + 2, dn + 2)] += id;
    m[(dn + 3, dn + 3)] += id;
    g[(dn + 2, dn + 3)] += ip;
    g[(dn + 3, dn + 2)] -= ip;
    for node in [0, n_el] {
        for dof in [4 * node, 4 * node + 1] {
            k[(dof, dof)] += support.0;
            c[(dof, dof)] += support.1;
        }
    }
    from_parts(m, g, k, c)
}

/// Isotropic spring stiffening towards the wall: F = -k1 (x, y) / (1 - r^2 / c^2) - cd (vx, vy).
#[derive(Debug, Clone)]
pub struct WallBearing {
    pub k1: f64,
    pub cd: f64,
    pub clearance: f64,
}

impl Bearing for WallBearing {
    fn clearance(&self) -> f64 {
        self.clearance
    }
    fn force(&self, s: &JournalState, speed: f64) -> Result<[f64; 2]> {
        Ok(self.force_jacobian(s, speed)?.force)
    }
    fn force_jacobian(&self, s: &JournalState, _speed: f64) -> Result<ForceJacobian> {
        let c2 = self.clearance * self.clearance;
        let rho = (s.x * s.x + s.y * s.y) / c2;
        if rho.is_nan() || rho >= 1.0 {
            return Err(Error::Contact {
                bearing: self.name(),
                eccentricity_ratio: rho.sqrt(),
            });
        }
        let ks = self.k1 / (1.0 - rho);
        // d ks / d x = k1 (2 x / c^2) / (1 - rho)^2
        let g = 2.0 * self.k1 / (c2 * (1.0 - rho) * (1.0 - rho));
        let force = [-ks * s.x - self.cd * s.vx, -ks * s.y - self.cd * s.vy];
        let jac = [
            [-ks - g * s.x * s.x, -g * s.x * s.y, -self.cd, 0.0],
            [-g * s.x * s.y, -ks - g * s.y * s.y, 0.0, -self.cd],
        ];
        Ok(ForceJacobian { force, jac })
    }
    fn name(&self) -> String {
        "wall test bearing".into()
    }
}
