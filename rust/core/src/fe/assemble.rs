//! Global assembly of the rotor model into the linear part M q'' + (speed G + C) q' + K q.

use faer::Mat;

use crate::bearing::Bearing;
use crate::error::Result;
use crate::model::{RigidCoupling, RotorSpec};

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

/// Assemble a validated model. STUB.
pub fn assemble(_spec: &RotorSpec) -> Result<Assembled> {
    todo!("assembly")
}
