//! Global assembly of the rotor model into the linear part M q'' + (speed G + C) q' + K q.

use faer::Mat;

use super::{beam, disk};
use crate::bearing::{self, Bearing};
use crate::error::{Error, Result};
use crate::linalg::SparseMatrix;
use crate::model::{BearingSpec, RigidCoupling, RotorSpec};

/// An unbalance at a node: F = me (speed^2 cos(phi + phase) + accel sin(phi + phase), ...).
#[derive(Debug, Clone, Copy)]
pub struct Unbalance {
    pub dof_x: usize,
    pub dof_y: usize,
    /// kg m
    pub me: f64,
    /// rad
    pub phase: f64,
}

/// A bearing with a force law of its own (a film, or coefficients that follow the speed) acting
/// on the translational DOFs of a node.
///
/// With `support = Some((sx, sy))` the bearing housing sits on a support mass: the law sees the
/// relative state `(q[dof_x] - q[sx], q[dof_y] - q[sy])` (and the relative velocity) and its force
/// acts `+F` on the journal and `-F` on the support.
#[derive(Debug)]
pub struct NonlinearBearing {
    pub node: usize,
    pub dof_x: usize,
    pub dof_y: usize,
    /// DOFs (x, y) of the support mass the housing sits on; None: ground.
    pub support: Option<(usize, usize)>,
    pub law: Box<dyn Bearing>,
}

impl NonlinearBearing {
    /// The rows/columns of the bearing and their signs: (journal x, +1), (journal y, +1) and,
    /// on a support, (support x, -1), (support y, -1).
    pub fn dofs(&self) -> Vec<(usize, f64)> {
        let mut d = vec![(self.dof_x, 1.0), (self.dof_y, 1.0)];
        if let Some((sx, sy)) = self.support {
            d.extend([(sx, -1.0), (sy, -1.0)]);
        }
        d
    }

    /// The relative state of the journal (journal minus support) from the DOF vectors.
    pub fn relative(&self, q: &[f64], v: &[f64]) -> crate::bearing::JournalState {
        let (mut s, (x, y)) = (
            crate::bearing::JournalState::default(),
            (self.dof_x, self.dof_y),
        );
        s.x = q[x];
        s.y = q[y];
        s.vx = v[x];
        s.vy = v[y];
        if let Some((sx, sy)) = self.support {
            s.x -= q[sx];
            s.y -= q[sy];
            s.vx -= v[sx];
            s.vy -= v[sy];
        }
        s
    }
}

/// The loads of a misaligned rigid coupling: the columns of the global matrices that belong to the
/// flange node b (the first node of the right shaft), as contributed by the elements attached to
/// b. With the prescribed offset d(phi) of node b relative to node a, the load on the shared DOFs
/// is -(K_b d + (C_b + speed G_b) d' + M_b d''). Each matrix is n_dof x 4.
#[derive(Debug, Clone)]
pub struct CouplingLoad {
    pub coupling: RigidCoupling,
    pub m_b: Mat<f64>,
    pub c_b: Mat<f64>,
    pub g_b: Mat<f64>,
    pub k_b: Mat<f64>,
    /// Global rows in which the matrices above can be nonzero (the DOFs of the element(s)
    /// attached to node b), so that the per-step load costs O(8 x 4), not O(n_dof x 4).
    pub rows: Vec<usize>,
    /// Global node of flange a (last node of the left shaft).
    pub node_a: usize,
    /// Global node of flange b (first node of the right shaft).
    pub node_b: usize,
}

/// The assembled rotor. The global matrices are sparse (a shaft line is banded; a few thousand
/// DOFs take a few MB); `to_dense()` gives dense copies for small models.
#[derive(Debug)]
pub struct Assembled {
    pub spec: RotorSpec,
    pub n_dof: usize,
    /// Base global DOF index of every node (x, y, rx, ry follow). The two flange nodes of a
    /// coupling share their DOFs.
    pub node_dof: Vec<usize>,
    pub m: SparseMatrix,
    pub g: SparseMatrix,
    /// Structural stiffness plus linear-bearing stiffness.
    pub k: SparseMatrix,
    /// damping_beta * structural stiffness plus linear-bearing damping.
    pub c: SparseMatrix,
    /// Gravity load W (N), along -y on translational DOFs.
    pub gravity: Vec<f64>,
    pub unbalances: Vec<Unbalance>,
    pub bearings: Vec<NonlinearBearing>,
    pub couplings: Vec<CouplingLoad>,
}

/// DOF direction names in node order.
pub const DIRECTIONS: [&str; 4] = ["x", "y", "rx", "ry"];

impl Assembled {
    /// Global DOF index of `node` in direction `dir` (0 = x, 1 = y, 2 = rx, 3 = ry).
    ///
    /// The caller checks the node (see [`Assembled::dof_by_name`] for user input); an out-of-range
    /// node or direction panics.
    pub fn dof(&self, node: usize, dir: usize) -> usize {
        debug_assert!(dir < 4, "DOF direction {dir} out of range 0..4");
        self.node_dof[node] + dir
    }

    /// Global DOF index by direction name ("x", "y", "rx", "ry"), checked.
    pub fn dof_by_name(&self, node: usize, dir: &str) -> Result<usize> {
        if node >= self.node_dof.len() {
            return Err(Error::invalid(
                "node",
                node,
                format!(
                    "the rotor has nodes 0..{}",
                    self.node_dof.len().saturating_sub(1)
                ),
            ));
        }
        match DIRECTIONS.iter().position(|d| *d == dir) {
            Some(k) => Ok(self.node_dof[node] + k),
            None => Err(Error::invalid(
                "direction",
                format!("{dir:?}"),
                "must be one of \"x\", \"y\", \"rx\", \"ry\"",
            )),
        }
    }

    /// Number of nodes (both flange nodes of a coupling counted).
    pub fn n_nodes(&self) -> usize {
        self.node_dof.len()
    }

    /// Translation length scale of the model: the smallest bearing clearance (m), or
    /// `reference` without a finite positive one.
    pub fn length_scale(&self, reference: f64) -> f64 {
        let c = self
            .bearings
            .iter()
            .map(|b| b.law.clearance())
            .filter(|c| c.is_finite() && *c > 0.0)
            .fold(f64::INFINITY, f64::min);
        if c.is_finite() {
            c
        } else {
            reference
        }
    }

    /// Scale of every DOF: [`Assembled::length_scale`] for translations, that over the rotor
    /// length for rotations.
    pub fn q_scale(&self, reference: f64) -> Vec<f64> {
        let c = self.length_scale(reference);
        let z = self.node_positions();
        let length =
            z.iter().fold(0.0f64, |m, v| m.max(*v)) - z.iter().fold(0.0f64, |m, v| m.min(*v));
        let length = if length > 0.0 { length } else { 1.0 };
        let mut s = vec![c; self.n_dof];
        for &b in &self.node_dof {
            for d in [b + 2, b + 3] {
                if d < self.n_dof {
                    s[d] = c / length;
                }
            }
        }
        s
    }

    /// Axial position z (m) of every node, from the left end; the flange nodes of a coupling
    /// share their position.
    pub fn node_positions(&self) -> Vec<f64> {
        node_positions(&self.spec)
    }

    /// Total structural mass of the model, kg: shaft elements with their layers, disks,
    /// couplings, point masses and supports (x masses; bearing mass coefficients, which are
    /// fluid inertia, not counted).
    pub fn total_mass(&self) -> f64 {
        let shafts: f64 = self
            .spec
            .shafts
            .iter()
            .flat_map(|s| s.spans())
            .map(|e| beam::span_mass(&e))
            .sum();
        let disks: f64 = self.spec.disks.iter().map(|d| d.mass).sum();
        let couplings: f64 = self.spec.couplings.iter().map(|c| c.mass).sum();
        let points: f64 = self.spec.point_masses.iter().map(|p| p.mass).sum();
        let supports: f64 = self.spec.supports.iter().map(|s| s.mass).sum();
        shafts + disks + couplings + points + supports
    }

    /// K and C with the speed-dependent (tabulated) bearings at `speed` (rad/s) added; the
    /// film bearings are not included (see the linearization of the static equilibrium).
    pub fn matrices_at(&self, speed: f64) -> (SparseMatrix, SparseMatrix) {
        let (mut k, mut c) = (self.k.clone(), self.c.clone());
        for b in &self.bearings {
            if let Some(j) = b.law.linear_coefficients(speed) {
                add_link(
                    &mut k,
                    b.dof_x,
                    b.dof_y,
                    b.support,
                    [[-j[0][0], -j[0][1]], [-j[1][0], -j[1][1]]],
                );
                add_link(
                    &mut c,
                    b.dof_x,
                    b.dof_y,
                    b.support,
                    [[-j[0][2], -j[0][3]], [-j[1][2], -j[1][3]]],
                );
            }
        }
        (k, c)
    }

    /// DOFs (x, y) of every support.
    pub fn support_dofs(&self) -> Vec<(usize, usize)> {
        self.spec
            .topology()
            .support_dof
            .iter()
            .map(|&b| (b, b + 1))
            .collect()
    }
}

/// Add a 2 x 2 coefficient matrix `a` (force on the journal `-a q`) linking the journal DOFs
/// to ground, or to a support: then on the relative motion, `[a -a; -a a]`.
pub fn add_link<A: std::ops::IndexMut<(usize, usize), Output = f64>>(
    dst: &mut A,
    dx: usize,
    dy: usize,
    support: Option<(usize, usize)>,
    a: [[f64; 2]; 2],
) {
    let mut d = vec![(dx, 1.0), (dy, 1.0)];
    if let Some((sx, sy)) = support {
        d.extend([(sx, -1.0), (sy, -1.0)]);
    }
    for (r, &(ri, sr)) in d.iter().enumerate() {
        for (c, &(ci, sc)) in d.iter().enumerate() {
            dst[(ri, ci)] += sr * sc * a[r % 2][c % 2];
        }
    }
}

/// Axial node positions (m), shafts laid end to end (couplings have no length).
pub fn node_positions(spec: &RotorSpec) -> Vec<f64> {
    spec.topology().positions
}

/// Base DOF of every node and the number of DOFs: flange node b of coupling i reuses the DOFs of
/// flange node a (see [`RotorSpec::topology`]).
pub fn node_dofs(spec: &RotorSpec) -> (Vec<usize>, usize) {
    let t = spec.topology();
    (t.node_dof, t.n_dof)
}

fn add_element<const N: usize>(
    dst: &mut SparseMatrix,
    src: &nalgebra::SMatrix<f64, N, N>,
    dofs: &[usize; N],
    scale: f64,
) {
    for i in 0..N {
        for j in 0..N {
            dst[(dofs[i], dofs[j])] += scale * src[(i, j)];
        }
    }
}

fn element_dofs(node_dof: &[usize], left: usize) -> [usize; 8] {
    let (a, b) = (node_dof[left], node_dof[left + 1]);
    [a, a + 1, a + 2, a + 3, b, b + 1, b + 2, b + 3]
}

/// Assemble a model (validated here first).
///
/// * Spans (every layer of every element), disks (at their node), coupling inertias (at the
///   shared joint DOFs), point masses and support masses give M, G and the structural
///   stiffness; C = damping_beta * K_structural.
/// * Supports add their stiffness and damping to ground on their DOFs.
/// * W = M g_vec with -gravity on every y DOF, from the structural masses (before the bearing
///   mass coefficients, which are fluid inertia and weigh nothing).
/// * Linear bearings add their coefficients to K, C and M on the node's x, y DOFs (on the
///   relative motion for a bearing on a support); bearings with a force law are built with
///   [`crate::bearing::build`] and kept in [`Assembled::bearings`], their mass coefficients
///   (constant) in M.
/// * For coupling i the loads use the first element of shaft i + 1 only: disks and bearings put
///   on a flange node sit on the shared joint DOFs and follow flange a (no offset).
pub fn assemble(spec: &RotorSpec) -> Result<Assembled> {
    spec.validate()?;
    let top = spec.topology();
    let (node_dof, n, first) = (
        top.node_dof.clone(),
        top.n_dof,
        top.shaft_first_nodes.clone(),
    );
    let support_dof: Vec<(usize, usize)> = top.support_dof.iter().map(|&b| (b, b + 1)).collect();

    let mut m = SparseMatrix::zeros(n, n);
    let mut g = SparseMatrix::zeros(n, n);
    let mut k = SparseMatrix::zeros(n, n);
    for (si, s) in spec.shafts.iter().enumerate() {
        for (ei, span) in s.spans().iter().enumerate() {
            let dofs = element_dofs(&node_dof, first[si] + ei);
            let e = beam::span_matrices(span);
            add_element(&mut m, &e.m, &dofs, 1.0);
            add_element(&mut g, &e.g, &dofs, 1.0);
            add_element(&mut k, &e.k, &dofs, 1.0);
        }
    }
    let node4 = |node: usize| {
        let b = node_dof[node];
        [b, b + 1, b + 2, b + 3]
    };
    for d in &spec.disks {
        let dofs = node4(d.node);
        add_element(&mut m, &disk::mass(d.mass, d.diametral_inertia), &dofs, 1.0);
        add_element(&mut g, &disk::gyroscopic(d.polar_inertia), &dofs, 1.0);
    }
    for (ci, c) in spec.couplings.iter().enumerate() {
        // At the shared joint: the last node of shaft ci (== first node of shaft ci + 1).
        let dofs = node4(first[ci + 1]);
        add_element(&mut m, &disk::mass(c.mass, c.diametral_inertia), &dofs, 1.0);
        add_element(&mut g, &disk::gyroscopic(c.polar_inertia), &dofs, 1.0);
    }
    for p in &spec.point_masses {
        let b = node_dof[p.node];
        let (mx, my) = p.masses();
        m[(b, b)] += mx;
        m[(b + 1, b + 1)] += my;
        m[(b + 2, b + 2)] += p.diametral_inertia;
        m[(b + 3, b + 3)] += p.diametral_inertia;
    }
    for (sp, &(sx, sy)) in spec.supports.iter().zip(&support_dof) {
        let (mx, my) = sp.masses();
        m[(sx, sx)] += mx;
        m[(sy, sy)] += my;
    }

    let mut c = k.map(|_, _, v| spec.damping_beta * v);

    // Coupling loads use the structural matrices only (bearings are not part of the elements).
    let mut couplings = Vec::with_capacity(spec.couplings.len());
    for (ci, cp) in spec.couplings.iter().enumerate() {
        let node_b = first[ci + 1];
        // validated: every shaft has at least one element
        let Some(span) = spec.shafts[ci + 1].spans().into_iter().next() else {
            continue;
        };
        let e = beam::span_matrices(&span);
        let dofs = element_dofs(&node_dof, node_b);
        let cols = |src: &beam::Matrix8, scale: f64| {
            let mut out = Mat::<f64>::zeros(n, 4);
            for r in 0..8 {
                for j in 0..4 {
                    out[(dofs[r], j)] += scale * src[(r, j)];
                }
            }
            out
        };
        couplings.push(CouplingLoad {
            coupling: *cp,
            m_b: cols(&e.m, 1.0),
            c_b: cols(&e.k, spec.damping_beta),
            g_b: cols(&e.g, 1.0),
            k_b: cols(&e.k, 1.0),
            rows: dofs.to_vec(),
            node_a: node_b - 1,
            node_b,
        });
    }

    // W = M g_vec, g_vec = -gravity on every y DOF (gravity acts along -y).
    let mut gravity = vec![0.0; n];
    if spec.gravity != 0.0 {
        let mut is_y = vec![false; n];
        for j in top.y_dofs() {
            is_y[j] = true;
        }
        for (i, w) in gravity.iter_mut().enumerate() {
            // Sum over the y DOFs (shaft nodes and support masses) of row i.
            let s: f64 = m
                .row(i)
                .iter()
                .filter(|&&(j, _)| is_y[j])
                .map(|&(_, v)| v)
                .sum();
            *w = -spec.gravity * s;
        }
    }

    for (sp, &(sx, sy)) in spec.supports.iter().zip(&support_dof) {
        add_link(&mut k, sx, sy, None, [[sp.kxx, sp.kxy], [sp.kyx, sp.kyy]]);
        add_link(&mut c, sx, sy, None, [[sp.cxx, sp.cxy], [sp.cyx, sp.cyy]]);
    }
    let mut bearings = Vec::new();
    for (i, b) in spec.bearings.iter().enumerate() {
        let (dx, dy) = (node_dof[b.node()], node_dof[b.node()] + 1);
        let support = b.support().map(|s| support_dof[s]);
        if let BearingSpec::Linear(l) = b {
            // Force on the journal -K q - C q' moves to the left-hand side.
            add_link(&mut k, dx, dy, support, [[l.kxx, l.kxy], [l.kyx, l.kyy]]);
            add_link(&mut c, dx, dy, support, [[l.cxx, l.cxy], [l.cyx, l.cyy]]);
        }
        let [mxx, mxy, myx, myy] = b.masses();
        add_link(&mut m, dx, dy, support, [[mxx, mxy], [myx, myy]]);
        if let Some(law) = bearing::build(b).map_err(|e| e.within(&format!("bearings[{i}].")))? {
            bearings.push(NonlinearBearing {
                node: b.node(),
                dof_x: dx,
                dof_y: dy,
                support,
                law,
            });
        }
    }
    check_mass_matrix(spec, &m)?;

    let unbalances = spec
        .disks
        .iter()
        .filter(|d| d.unbalance != 0.0)
        .map(|d| Unbalance {
            dof_x: node_dof[d.node],
            dof_y: node_dof[d.node] + 1,
            me: d.unbalance,
            phase: d.unbalance_phase,
        })
        .collect();

    Ok(Assembled {
        spec: spec.clone(),
        n_dof: n,
        node_dof,
        m,
        g,
        k,
        c,
        gravity,
        unbalances,
        bearings,
        couplings,
    })
}

/// With bearing mass coefficients the mass matrix could lose its definiteness (a large negative
/// added mass): refused, naming the bearings that carry mass coefficients.
fn check_mass_matrix(spec: &RotorSpec, m: &SparseMatrix) -> Result<()> {
    let with_mass: Vec<usize> = spec
        .bearings
        .iter()
        .enumerate()
        .filter(|(_, b)| b.masses().iter().any(|v| *v != 0.0))
        .map(|(i, _)| i)
        .collect();
    if with_mass.is_empty() {
        return Ok(());
    }
    let n = m.nrows();
    let sym = Mat::from_fn(n, n, |i, j| 0.5 * (m.get(i, j) + m.get(j, i)));
    if sym.llt(faer::Side::Lower).is_ok() {
        return Ok(());
    }
    let i = with_mass[0];
    Err(Error::invalid(
        format!("bearings[{i}]"),
        format!("{:?} kg", spec.bearings[i].masses()),
        "with the bearing mass coefficients the mass matrix is not positive definite (negative added masses larger than the structure's)",
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{
        Disk, Element, LinearBearing, MisalignmentModel, PerElement, Shaft, ShortBearingSpec,
    };
    use nalgebra::{DMatrix, DVector};

    use crate::fe::tests::{frequencies, lin, steel};

    fn shaft(n: usize, length: f64, d_o: f64, d_i: f64) -> Shaft {
        let e = Element {
            length: length / n as f64,
            outer_diameter: d_o,
            inner_diameter: d_i,
            material: steel(),
        };
        Shaft::from_elements(&vec![e; n])
    }

    fn rotor(shafts: Vec<Shaft>) -> RotorSpec {
        let nc = shafts.len() - 1;
        RotorSpec {
            shafts,
            couplings: vec![RigidCoupling::default(); nc],
            disks: vec![],
            bearings: vec![],
            damping_beta: 0.0,
            gravity: 0.0,
            misalignment_model: MisalignmentModel::Constraint,
            ..Default::default()
        }
    }

    fn na(a: &SparseMatrix) -> DMatrix<f64> {
        DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
    }

    fn nad(a: &Mat<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
    }

    fn max_abs(a: &DMatrix<f64>) -> f64 {
        a.iter().fold(0.0, |s, x| s.max(x.abs()))
    }

    /// A stepped, hollow, two-shaft rotor with disks, coupling inertia and bearings.
    fn busy_rotor() -> RotorSpec {
        let mut s0 = shaft(6, 0.6, 0.05, 0.0);
        if let PerElement::Each(d) = &mut s0.outer_diameters {
            d[2] = 0.07;
        }
        let s1 = shaft(5, 0.4, 0.06, 0.02);
        let mut spec = rotor(vec![s0, s1]);
        spec.couplings[0] = RigidCoupling {
            mass: 3.0,
            polar_inertia: 0.02,
            diametral_inertia: 0.012,
            ..Default::default()
        };
        spec.disks = vec![
            Disk {
                node: 3,
                mass: 12.0,
                polar_inertia: 0.3,
                diametral_inertia: 0.16,
                unbalance: 1e-4,
                unbalance_phase: 0.3,
            },
            Disk {
                node: 10,
                mass: 5.0,
                polar_inertia: 0.1,
                diametral_inertia: 0.05,
                unbalance: 0.0,
                unbalance_phase: 0.0,
            },
        ];
        spec.bearings = vec![
            lin(0, 1e7),
            BearingSpec::Linear(LinearBearing {
                node: 5,
                kxx: 2e7,
                kxy: 3e6,
                kyx: -1e6,
                kyy: 4e7,
                cxx: 1e3,
                cxy: 50.0,
                cyx: 50.0,
                cyy: 2e3,
                ..Default::default()
            }),
            BearingSpec::Short(ShortBearingSpec {
                node: 12,
                support: None,
                radius: 0.03,
                length: 0.02,
                clearance: 1e-4,
                viscosity: 0.01,
            }),
        ];
        spec.damping_beta = 2.5e-4;
        spec.gravity = 9.81;
        spec
    }

    /// Rigid rotation about z = 0 in the x-z plane (x = z theta, ry = theta) or the y-z plane
    /// (y = z theta, rx = -theta).
    fn rigid_rotation(a: &Assembled, plane_y: bool) -> DVector<f64> {
        let z = a.node_positions();
        let mut v = DVector::zeros(a.n_dof);
        for (node, zi) in z.iter().enumerate() {
            if plane_y {
                v[a.dof(node, 1)] = *zi;
                v[a.dof(node, 2)] = -1.0;
            } else {
                v[a.dof(node, 0)] = *zi;
                v[a.dof(node, 3)] = 1.0;
            }
        }
        v
    }

    fn rigid_translation(a: &Assembled, dir: usize) -> DVector<f64> {
        let mut v = DVector::zeros(a.n_dof);
        for node in 0..a.n_nodes() {
            v[a.dof(node, dir)] = 1.0;
        }
        v
    }

    #[test]
    fn global_matrices_symmetric_skew_and_definite() {
        let a = assemble(&busy_rotor()).unwrap();
        let (m, k, c, g) = (na(&a.m), na(&a.k), na(&a.c), na(&a.g));
        assert!(max_abs(&(&m - m.transpose())) <= 1e-14 * max_abs(&m));
        // K and C contain the (nonsymmetric) cross-coupled bearing terms: check the structural part.
        let mut ks = k.clone();
        let (dx, dy) = (a.dof(5, 0), a.dof(5, 1));
        ks[(dx, dy)] -= 3e6;
        ks[(dy, dx)] += 1e6;
        assert!(max_abs(&(&ks - ks.transpose())) <= 1e-14 * max_abs(&ks));
        assert!(max_abs(&(&c - c.transpose())) <= 1e-14 * max_abs(&c));
        assert!(max_abs(&(&g + g.transpose())) <= 1e-14 * max_abs(&g));
        assert!(max_abs(&g) > 0.0);
        assert!(
            m.clone().cholesky().is_some(),
            "M must be positive definite"
        );
        // Supported by bearings on both shafts: the symmetric part of K is positive definite.
        let ksym = (&k + k.transpose()) * 0.5;
        assert!(
            ksym.cholesky().is_some(),
            "constrained K must be positive definite"
        );
    }

    #[test]
    fn bookkeeping_bearings_unbalance_gravity() {
        let spec = busy_rotor();
        let a = assemble(&spec).unwrap();
        assert_eq!(a.n_nodes(), 13);
        assert_eq!(a.n_dof, 4 * 12);
        assert_eq!(a.node_dof[6], a.node_dof[7]);
        assert_eq!(a.dof(7, 3), a.dof(6, 3));
        assert_eq!(a.dof_by_name(12, "y").unwrap(), a.n_dof - 3);
        assert!(a.dof_by_name(12, "z").is_err());
        assert!(a.dof_by_name(13, "x").is_err());
        // The short bearing is a nonlinear one, on node 12; it adds nothing to K.
        assert_eq!(a.bearings.len(), 1);
        assert_eq!(
            (a.bearings[0].node, a.bearings[0].dof_x, a.bearings[0].dof_y),
            (12, a.dof(12, 0), a.dof(12, 1))
        );
        let mut free = spec.clone();
        free.bearings.clear();
        let f = assemble(&free).unwrap();
        let (dx, dy) = (a.dof(5, 0), a.dof(5, 1));
        let dk = |i: usize, j: usize| a.k[(i, j)] - f.k[(i, j)];
        let dc = |i: usize, j: usize| a.c[(i, j)] - f.c[(i, j)];
        assert_eq!(
            [dk(dx, dx), dk(dx, dy), dk(dy, dx), dk(dy, dy)],
            [2e7, 3e6, -1e6, 4e7]
        );
        assert_eq!(
            [dc(dx, dx), dc(dx, dy), dc(dy, dx), dc(dy, dy)],
            [1e3, 50.0, 50.0, 2e3]
        );
        let d12 = a.dof(12, 0);
        assert_eq!(a.k[(d12, d12)], f.k[(d12, d12)]);
        // C = beta K_structural + bearing damping.
        let i = a.dof(2, 3);
        assert!((a.c[(i, i)] - 2.5e-4 * f.k[(i, i)]).abs() < 1e-12 * a.c[(i, i)]);
        // Unbalance only for the disk that has one.
        assert_eq!(a.unbalances.len(), 1);
        assert_eq!(
            (a.unbalances[0].dof_x, a.unbalances[0].me),
            (a.dof(3, 0), 1e-4)
        );
        // Gravity: total weight along -y, nothing along x, no net moment on rotations beyond M g.
        let total = a.total_mass();
        let wy: f64 = (0..a.n_nodes())
            .filter(|n| *n != 7)
            .map(|n| a.gravity[a.dof(n, 1)])
            .sum();
        let wx: f64 = (0..a.n_nodes())
            .filter(|n| *n != 7)
            .map(|n| a.gravity[a.dof(n, 0)])
            .sum();
        assert!(
            (wy + 9.81 * total).abs() < 1e-10 * total,
            "{wy} vs {}",
            -9.81 * total
        );
        assert_eq!(wx, 0.0);
    }

    #[test]
    fn rigid_motions_mass_and_stiffness() {
        let mut spec = busy_rotor();
        spec.bearings.clear();
        let a = assemble(&spec).unwrap();
        let (m, k) = (na(&a.m), na(&a.k));
        let z = a.node_positions();
        // Exact mass and inertia about z = 0 of the rigid rotor.
        let mut mass = 0.0;
        let mut inertia = 0.0;
        let mut z0 = 0.0;
        for e in spec.shafts.iter().flat_map(|s| s.elements()) {
            let s = beam::section(&e);
            let rho = e.material.density;
            let z1 = z0 + e.length;
            mass += rho * s.area * e.length;
            inertia +=
                rho * s.area * (z1.powi(3) - z0.powi(3)) / 3.0 + rho * s.second_moment * e.length;
            z0 = z1;
        }
        for d in &spec.disks {
            mass += d.mass;
            inertia += d.mass * z[d.node].powi(2) + d.diametral_inertia;
        }
        let c = spec.couplings[0];
        mass += c.mass;
        inertia += c.mass * z[6].powi(2) + c.diametral_inertia;
        assert!((a.total_mass() - mass).abs() < 1e-12 * mass);
        for dir in [0, 1] {
            let t = rigid_translation(&a, dir);
            let mt = (t.transpose() * &m * &t)[0];
            assert!((mt - mass).abs() < 1e-12 * mass, "{mt} vs {mass}");
            assert!((&k * &t).amax() < 1e-6 * max_abs(&k), "K t != 0");
        }
        for plane_y in [false, true] {
            let r = rigid_rotation(&a, plane_y);
            let j = (r.transpose() * &m * &r)[0];
            assert!((j - inertia).abs() < 1e-12 * inertia, "{j} vs {inertia}");
            assert!((&k * &r).amax() < 1e-6 * max_abs(&k), "K r != 0");
        }
        // The polar inertia of the rigid rotor is the gyroscopic coupling between the two tilts.
        let ip: f64 = spec
            .shafts
            .iter()
            .flat_map(|s| s.elements())
            .map(|e| 2.0 * e.material.density * beam::section(&e).second_moment * e.length)
            .sum::<f64>()
            + 0.3
            + 0.1
            + 0.02;
        let gp = -(rigid_rotation(&a, true).transpose() * na(&a.g) * rigid_rotation(&a, false))[0];
        assert!((gp - ip).abs() < 1e-12 * ip, "{gp} vs {ip}");
    }

    /// Sorted natural frequencies (rad/s) of K v = w^2 M v restricted to the DOFs `keep`.
    fn natural_frequencies(a: &Assembled, keep: &[usize]) -> Vec<f64> {
        frequencies(&na(&a.m), &na(&a.k), keep)
    }

    fn distinct(w: &[f64], rel: f64) -> Vec<f64> {
        let mut out: Vec<f64> = Vec::new();
        for &x in w {
            if out.last().is_none_or(|l| (x - l).abs() > rel * x) {
                out.push(x);
            }
        }
        out
    }

    /// Pinned-pinned Timoshenko beam, mode n (first spectrum): lower root w^2 of
    /// E I a^4 - w^2 (rho A + rho I a^2 (1 + E / (k G))) + w^4 rho^2 I / (k G) = 0, a = n pi / L.
    fn timoshenko_pinned(e: &Element, length: f64, n: usize) -> f64 {
        let s = beam::section(e);
        let (rho, ym, kg) = (
            e.material.density,
            e.material.youngs_modulus,
            s.kappa * e.material.shear_modulus(),
        );
        let a = n as f64 * std::f64::consts::PI / length;
        let c2 = rho * rho * s.second_moment / kg;
        let c1 = rho * s.area + rho * s.second_moment * a * a * (1.0 + ym / kg);
        let c0 = ym * s.second_moment * a.powi(4);
        // Lower root in the cancellation-free form 2 c0 / (c1 + sqrt(c1^2 - 4 c0 c2)).
        (2.0 * c0 / (c1 + (c1 * c1 - 4.0 * c0 * c2).sqrt())).sqrt()
    }

    fn pinned_pinned_errors(n_el: usize, length: f64, d: f64, modes: usize) -> Vec<f64> {
        let spec = rotor(vec![shaft(n_el, length, d, 0.0)]);
        let a = assemble(&spec).unwrap();
        let fixed = [a.dof(0, 0), a.dof(0, 1), a.dof(n_el, 0), a.dof(n_el, 1)];
        let keep: Vec<usize> = (0..a.n_dof).filter(|i| !fixed.contains(i)).collect();
        let w = natural_frequencies(&a, &keep);
        // Isotropic beam: every frequency appears twice (x-z and y-z planes).
        for pair in w.chunks(2).take(modes) {
            assert!((pair[0] - pair[1]).abs() < 1e-8 * pair[1]);
        }
        let w = distinct(&w, 1e-8);
        let e = spec.shafts[0].elements()[0];
        (1..=modes)
            .map(|n| {
                (w[n - 1] - timoshenko_pinned(&e, length, n)) / timoshenko_pinned(&e, length, n)
            })
            .collect()
    }

    #[test]
    fn closed_form_reduces_to_euler_bernoulli_when_slender() {
        let e = Element {
            length: 1.0,
            outer_diameter: 0.001,
            inner_diameter: 0.0,
            material: steel(),
        };
        let s = beam::section(&e);
        let eb = (std::f64::consts::PI / 1.0).powi(2)
            * (e.material.youngs_modulus * s.second_moment / (e.material.density * s.area)).sqrt();
        let w = timoshenko_pinned(&e, 1.0, 1);
        assert!(w < eb && (w - eb).abs() < 1e-5 * eb, "{w} vs {eb}");
    }

    #[test]
    fn pinned_pinned_timoshenko_frequencies() {
        for (length, d) in [(1.0, 0.05), (0.25, 0.05)] {
            let err = pinned_pinned_errors(40, length, d, 4);
            eprintln!("pinned-pinned L = {length} m, d = {d} m, 40 elements, relative errors modes 1-4: {:?}", err.iter().map(|e| format!("{e:.3e}")).collect::<Vec<_>>());
            for (i, e) in err.iter().enumerate() {
                assert!(e.abs() < 2e-3, "mode {} error {e:e}", i + 1);
            }
        }
        // Shear matters in the stubby case: the Euler-Bernoulli value is well above it.
        let e = Element {
            length: 0.25 / 40.0,
            outer_diameter: 0.05,
            inner_diameter: 0.0,
            material: steel(),
        };
        let s = beam::section(&e);
        let eb = (4.0 * std::f64::consts::PI / 0.25).powi(2)
            * (e.material.youngs_modulus * s.second_moment / (e.material.density * s.area)).sqrt();
        assert!(eb > 1.2 * timoshenko_pinned(&e, 0.25, 4));
    }

    #[test]
    fn mesh_convergence_mode_1() {
        let errs: Vec<f64> = [10, 20, 40]
            .iter()
            .map(|&n| pinned_pinned_errors(n, 1.0, 0.05, 1)[0].abs())
            .collect();
        eprintln!(
            "mode 1 errors for 10, 20, 40 elements: {:?}",
            errs.iter().map(|e| format!("{e:.3e}")).collect::<Vec<_>>()
        );
        assert!(errs[0] > errs[1] && errs[1] > errs[2], "{errs:?}");
        // Stubby beam (L / d = 5), mode 4: the shear-dominated case converges too.
        let errs: Vec<f64> = [20, 40, 80]
            .iter()
            .map(|&n| pinned_pinned_errors(n, 0.25, 0.05, 4)[3].abs())
            .collect();
        eprintln!(
            "stubby mode 4 errors for 20, 40, 80 elements: {:?}",
            errs.iter().map(|e| format!("{e:.3e}")).collect::<Vec<_>>()
        );
        assert!(errs[0] > errs[1] && errs[1] > errs[2], "{errs:?}");
    }

    /// Damped eigenvalues of the state-space system at `speed`: (w, whirl) with w = Im(lambda) > 0
    /// and the whirl measure at `node` in [-1, 1]: +1 circular forward (the orbit turns from +x to
    /// +y), -1 circular backward.
    fn whirl_modes(a: &Assembled, speed: f64, node: usize) -> Vec<(f64, f64)> {
        let n = a.n_dof;
        let m = na(&a.m);
        let minv = m.clone().cholesky().unwrap().inverse();
        let d = na(&a.g) * speed + na(&a.c);
        let mk = -(&minv * na(&a.k));
        let md = -(&minv * d);
        let st = faer::Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - n == i)),
            (false, true) => mk[(i - n, j)],
            (false, false) => md[(i - n, j - n)],
        });
        let evd = st.eigen().unwrap();
        let (s, u) = (evd.S(), evd.U());
        let (ix, iy) = (a.dof(node, 0), a.dof(node, 1));
        let mut out: Vec<(f64, f64)> = (0..2 * n)
            .filter(|&i| s[i].im > 1e-6)
            .map(|i| {
                let (x, y) = (u[(ix, i)], u[(iy, i)]);
                // x = Re(X e^{iwt}), y = Re(Y e^{iwt}); forward (x = cos, y = sin) has Y = -i X.
                let whirl = -2.0 * (x.re * y.im - x.im * y.re) / (x.norm_sqr() + y.norm_sqr());
                (s[i].im, whirl)
            })
            .collect();
        out.sort_by(|p, q| p.0.total_cmp(&q.0));
        out
    }

    #[test]
    fn gyroscopic_split_forward_rises_backward_falls() {
        // Overhung disk with a large polar inertia on a shaft with stiff isotropic bearings.
        let mut spec = rotor(vec![shaft(8, 0.8, 0.05, 0.0)]);
        spec.bearings = vec![lin(0, 1e9), lin(5, 1e9)];
        spec.disks = vec![Disk {
            node: 8,
            mass: 10.0,
            polar_inertia: 0.5,
            diametral_inertia: 0.25,
            unbalance: 0.0,
            unbalance_phase: 0.0,
        }];
        let a = assemble(&spec).unwrap();
        let w0 = whirl_modes(&a, 0.0, 8);
        assert!(
            (w0[0].0 - w0[1].0).abs() < 1e-6 * w0[0].0,
            "isotropic rotor at rest: modes in pairs"
        );
        let mut prev = (w0[0].0, w0[1].0);
        for speed in [200.0, 500.0, 1000.0] {
            let w = whirl_modes(&a, speed, 8);
            let (bwd, fwd) = (w[0], w[1]);
            assert!(
                bwd.0 < prev.0 && fwd.0 > prev.1,
                "speed {speed}: {bwd:?} {fwd:?} (before {prev:?})"
            );
            assert!(
                bwd.1 < -0.9 && fwd.1 > 0.9,
                "whirl directions at {speed}: {bwd:?} {fwd:?}"
            );
            prev = (bwd.0, fwd.0);
        }
    }

    #[test]
    fn massless_coupling_is_an_exact_rigid_tie() {
        let one = assemble(&rotor(vec![shaft(10, 1.0, 0.05, 0.01)])).unwrap();
        let two_spec = rotor(vec![shaft(6, 0.6, 0.05, 0.01), shaft(4, 0.4, 0.05, 0.01)]);
        let two = assemble(&two_spec).unwrap();
        assert_eq!(two.n_nodes(), 12);
        assert_eq!(two.n_dof, 4 * (12 - 1));
        assert_eq!(two.n_dof, one.n_dof);
        assert_eq!(two.node_dof[6], two.node_dof[7]);
        assert_eq!(two.couplings.len(), 1);
        assert_eq!((two.couplings[0].node_a, two.couplings[0].node_b), (6, 7));
        for (p, q, name) in [
            (&one.m, &two.m, "M"),
            (&one.k, &two.k, "K"),
            (&one.g, &two.g, "G"),
        ] {
            let (p, q) = (na(p), na(q));
            assert!(max_abs(&(&p - &q)) <= 1e-12 * max_abs(&p), "{name} differs");
        }
    }

    /// Static response to the misalignment on stiff linear bearings, no gravity: bearing reactions
    /// at the bearing nodes as (node, Fx, Fy).
    fn static_reactions(dr: f64, da: f64, phi: f64) -> Vec<(usize, f64, f64)> {
        let mut spec = rotor(vec![shaft(6, 0.6, 0.05, 0.0), shaft(6, 0.6, 0.05, 0.0)]);
        spec.couplings[0] = RigidCoupling {
            radial_offset: dr,
            radial_phase: 0.4,
            angular_offset: da,
            angular_phase: 1.3,
            ..Default::default()
        };
        let nodes = [1, 5, 8, 12];
        spec.bearings = nodes.iter().map(|&n| lin(n, 1e9)).collect();
        spec.misalignment_model = MisalignmentModel::StiffnessOnly;
        let a = assemble(&spec).unwrap();
        let mut f = vec![0.0; a.n_dof];
        crate::misalignment::coupling_loads(&a, phi, 0.0, 0.0, &mut f);
        let q = na(&a.k).lu().solve(&DVector::from_vec(f)).unwrap();
        nodes
            .iter()
            .map(|&n| (n, -1e9 * q[a.dof(n, 0)], -1e9 * q[a.dof(n, 1)]))
            .collect()
    }

    #[test]
    fn misalignment_static_reactions_balance_and_scale() {
        let z = node_positions(&rotor(vec![
            shaft(6, 0.6, 0.05, 0.0),
            shaft(6, 0.6, 0.05, 0.0),
        ]));
        for (dr, da) in [(5e-6, 0.0), (0.0, 1e-4), (5e-6, 1e-4)] {
            for phi in [0.0, 1.0, 2.5] {
                let r = static_reactions(dr, da, phi);
                let fmax = r
                    .iter()
                    .fold(0.0_f64, |s, &(_, fx, fy)| s.max(fx.abs()).max(fy.abs()));
                assert!(fmax > 1.0, "misalignment must load the bearings: {r:?}");
                let (sx, sy): (f64, f64) =
                    (r.iter().map(|p| p.1).sum(), r.iter().map(|p| p.2).sum());
                let (mx, my): (f64, f64) = (
                    r.iter().map(|p| z[p.0] * p.1).sum(),
                    r.iter().map(|p| z[p.0] * p.2).sum(),
                );
                assert!(
                    sx.abs() < 1e-9 * fmax && sy.abs() < 1e-9 * fmax,
                    "net force {sx} {sy} of {fmax}"
                );
                assert!(
                    mx.abs() < 1e-9 * fmax && my.abs() < 1e-9 * fmax,
                    "net moment {mx} {my}"
                );
                // Linear in the offsets.
                let r2 = static_reactions(2.0 * dr, 2.0 * da, phi);
                for (p, q) in r.iter().zip(&r2) {
                    assert!(
                        (q.1 - 2.0 * p.1).abs() < 1e-9 * fmax
                            && (q.2 - 2.0 * p.2).abs() < 1e-9 * fmax
                    );
                }
            }
        }
        // Radial offset: the reactions turn with the shaft (1x): half a turn flips them.
        let (r0, r1) = (
            static_reactions(5e-6, 0.0, 0.3),
            static_reactions(5e-6, 0.0, 0.3 + std::f64::consts::PI),
        );
        for (p, q) in r0.iter().zip(&r1) {
            assert!(
                (p.1 + q.1).abs() < 1e-9 * p.1.abs().max(1.0)
                    && (p.2 + q.2).abs() < 1e-9 * p.2.abs().max(1.0)
            );
        }
    }

    #[test]
    fn constraint_load_includes_inertia_and_gyroscopic_terms() {
        let mut spec = rotor(vec![shaft(4, 0.4, 0.05, 0.0), shaft(4, 0.4, 0.05, 0.0)]);
        spec.couplings[0] = RigidCoupling {
            radial_offset: 1e-5,
            angular_offset: 1e-4,
            ..Default::default()
        };
        spec.damping_beta = 1e-4;
        let a = assemble(&spec).unwrap();
        let (phi, w, al) = (0.9, 300.0, 50.0);
        let mut f = vec![0.0; a.n_dof];
        crate::misalignment::coupling_loads(&a, phi, w, al, &mut f);
        // Reference: the same expression with dense products over all rows.
        let cl = &a.couplings[0];
        let (d, v, acc) = crate::misalignment::offset(&cl.coupling, phi, w, al);
        let (d, v, acc) = (
            DVector::from_row_slice(&d),
            DVector::from_row_slice(&v),
            DVector::from_row_slice(&acc),
        );
        let want =
            -(nad(&cl.k_b) * &d + (nad(&cl.c_b) + nad(&cl.g_b) * w) * &v + nad(&cl.m_b) * &acc);
        let fmax = want.amax();
        for i in 0..a.n_dof {
            assert!((f[i] - want[i]).abs() <= 1e-12 * fmax, "row {i}");
        }
        // The dynamic terms matter at speed; the stiffness-only model omits them.
        let mut s2 = spec.clone();
        s2.misalignment_model = MisalignmentModel::StiffnessOnly;
        let b = assemble(&s2).unwrap();
        let mut g = vec![0.0; b.n_dof];
        crate::misalignment::coupling_loads(&b, phi, w, al, &mut g);
        let kd = -(nad(&cl.k_b) * &d);
        assert!(g
            .iter()
            .zip(kd.iter())
            .all(|(x, y)| (x - y).abs() <= 1e-12 * fmax));
        assert!(f.iter().zip(&g).any(|(x, y)| (x - y).abs() > 1e-3 * fmax));
        // Rows outside the elements of shaft 1 next to the joint stay zero.
        assert_eq!(f[a.dof(0, 0)], 0.0);
        assert_eq!(f[a.dof(7, 1)], 0.0);
    }
}
