//! Global assembly of the rotor model into the linear part M q'' + (speed G + C) q' + K q.

use faer::Mat;

use super::{beam, disk};
use crate::bearing::{self, Bearing};
use crate::error::{Error, Result};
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

/// A nonlinear bearing acting on the translational DOFs of a node.
#[derive(Debug)]
pub struct NonlinearBearing {
    pub node: usize,
    pub dof_x: usize,
    pub dof_y: usize,
    pub law: Box<dyn Bearing>,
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

/// The assembled rotor. Matrices are dense (rotor models are small: tens to a few hundred DOFs).
#[derive(Debug)]
pub struct Assembled {
    pub spec: RotorSpec,
    pub n_dof: usize,
    /// Base global DOF index of every node (x, y, rx, ry follow). The two flange nodes of a
    /// coupling share their DOFs.
    pub node_dof: Vec<usize>,
    pub m: Mat<f64>,
    pub g: Mat<f64>,
    /// Structural stiffness plus linear-bearing stiffness.
    pub k: Mat<f64>,
    /// damping_beta * structural stiffness plus linear-bearing damping.
    pub c: Mat<f64>,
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
    /// Panics if `node` or `dir` is out of range.
    pub fn dof(&self, node: usize, dir: usize) -> usize {
        assert!(dir < 4, "DOF direction {dir} out of range 0..4");
        self.node_dof[node] + dir
    }

    /// Global DOF index by direction name ("x", "y", "rx", "ry").
    pub fn dof_by_name(&self, node: usize, dir: &str) -> Result<usize> {
        if node >= self.node_dof.len() {
            return Err(Error::invalid("node", node, format!("the rotor has nodes 0..{}", self.node_dof.len() - 1)));
        }
        match DIRECTIONS.iter().position(|d| *d == dir) {
            Some(k) => Ok(self.dof(node, k)),
            None => Err(Error::invalid("dof", dir, "must be one of \"x\", \"y\", \"rx\", \"ry\"")),
        }
    }

    /// Number of nodes (both flange nodes of a coupling counted).
    pub fn n_nodes(&self) -> usize {
        self.node_dof.len()
    }

    /// Axial position z (m) of every node, from the left end; the flange nodes of a coupling
    /// share their position.
    pub fn node_positions(&self) -> Vec<f64> {
        node_positions(&self.spec)
    }

    /// Total mass of the model, kg: shaft elements, disks and couplings.
    pub fn total_mass(&self) -> f64 {
        let shafts: f64 = self.spec.shafts.iter().flat_map(|s| s.elements.iter()).map(beam::element_mass).sum();
        let disks: f64 = self.spec.disks.iter().map(|d| d.mass).sum();
        let couplings: f64 = self.spec.couplings.iter().map(|c| c.mass).sum();
        shafts + disks + couplings
    }
}

/// Axial node positions (m), shafts laid end to end (couplings have no length).
pub fn node_positions(spec: &RotorSpec) -> Vec<f64> {
    let mut z = Vec::with_capacity(spec.n_nodes());
    let mut z0 = 0.0;
    for s in &spec.shafts {
        z.push(z0);
        for e in &s.elements {
            z0 += e.length;
            z.push(z0);
        }
    }
    z
}

/// Base DOF of every node: flange node b of coupling i reuses the DOFs of flange node a.
pub fn node_dofs(spec: &RotorSpec) -> (Vec<usize>, usize) {
    let mut node_dof = Vec::with_capacity(spec.n_nodes());
    let mut next = 0;
    for (si, s) in spec.shafts.iter().enumerate() {
        for k in 0..=s.elements.len() {
            if k == 0 && si > 0 {
                let a = *node_dof.last().expect("shaft 0 has nodes");
                node_dof.push(a);
            } else {
                node_dof.push(next);
                next += 4;
            }
        }
    }
    (node_dof, next)
}

fn add_element<const N: usize>(dst: &mut Mat<f64>, src: &nalgebra::SMatrix<f64, N, N>, dofs: &[usize; N], scale: f64) {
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

/// Assemble a validated model (the model is validated again here).
pub fn assemble(spec: &RotorSpec) -> Result<Assembled> {
    spec.validate()?;
    let (node_dof, n) = node_dofs(spec);
    debug_assert_eq!(n, 4 * (spec.n_nodes() - spec.couplings.len()));
    let first = spec.shaft_first_nodes();

    let mut m = Mat::<f64>::zeros(n, n);
    let mut g = Mat::<f64>::zeros(n, n);
    let mut k = Mat::<f64>::zeros(n, n);
    for (si, s) in spec.shafts.iter().enumerate() {
        for (ei, e) in s.elements.iter().enumerate() {
            let dofs = element_dofs(&node_dof, first[si] + ei);
            add_element(&mut m, &beam::mass(e), &dofs, 1.0);
            add_element(&mut g, &beam::gyroscopic(e), &dofs, 1.0);
            add_element(&mut k, &beam::stiffness(e), &dofs, 1.0);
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

    let mut c = Mat::<f64>::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            c[(i, j)] = spec.damping_beta * k[(i, j)];
        }
    }

    // Coupling loads use the structural matrices only (bearings are not part of the elements).
    let mut couplings = Vec::with_capacity(spec.couplings.len());
    for (ci, cp) in spec.couplings.iter().enumerate() {
        let node_b = first[ci + 1];
        let e = &spec.shafts[ci + 1].elements[0];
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
        let ke = beam::stiffness(e);
        couplings.push(CouplingLoad {
            coupling: *cp,
            m_b: cols(&beam::mass(e), 1.0),
            c_b: cols(&ke, spec.damping_beta),
            g_b: cols(&beam::gyroscopic(e), 1.0),
            k_b: cols(&ke, 1.0),
            rows: dofs.to_vec(),
            node_a: node_b - 1,
            node_b,
        });
    }

    let mut bearings = Vec::new();
    for b in &spec.bearings {
        let (dx, dy) = (node_dof[b.node()], node_dof[b.node()] + 1);
        if let BearingSpec::Linear(l) = b {
            // Force on the journal -K q - C q' moves to the left-hand side.
            k[(dx, dx)] += l.kxx;
            k[(dx, dy)] += l.kxy;
            k[(dy, dx)] += l.kyx;
            k[(dy, dy)] += l.kyy;
            c[(dx, dx)] += l.cxx;
            c[(dx, dy)] += l.cxy;
            c[(dy, dx)] += l.cyx;
            c[(dy, dy)] += l.cyy;
        }
        if let Some(law) = bearing::build(b)? {
            bearings.push(NonlinearBearing { node: b.node(), dof_x: dx, dof_y: dy, law });
        }
    }

    // W = M g_vec, g_vec = -gravity on every y DOF (gravity acts along -y).
    let mut gravity = vec![0.0; n];
    if spec.gravity != 0.0 {
        for (i, w) in gravity.iter_mut().enumerate() {
            let mut s = 0.0;
            for j in (1..n).step_by(4) {
                s += m[(i, j)];
            }
            *w = -spec.gravity * s;
        }
    }

    let unbalances = spec
        .disks
        .iter()
        .filter(|d| d.unbalance != 0.0)
        .map(|d| Unbalance { dof_x: node_dof[d.node], dof_y: node_dof[d.node] + 1, me: d.unbalance, phase: d.unbalance_phase })
        .collect();

    Ok(Assembled { spec: spec.clone(), n_dof: n, node_dof, m, g, k, c, gravity, unbalances, bearings, couplings })
}
