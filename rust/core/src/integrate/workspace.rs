//! The buffers of a step: allocated once, so that a step never allocates.

use crate::bearing::{ForceJacobian, JournalState};

/// The buffers of the condensed Newton iteration (nb bearing DOFs).
#[derive(Debug, Clone)]
pub(super) struct NewtonWork {
    /// the bearing positions of the iterate
    pub qb: Vec<f64>,
    /// v_B - a1 q_B on the bearing DOFs
    pub vc: Vec<f64>,
    /// residual and increment
    pub r: Vec<f64>,
    pub dq: Vec<f64>,
    /// per bearing: dF/dq + a1 dF/dv and dF/dv of the last iterate
    pub jq: Vec<[[f64; 2]; 2]>,
    pub jv: Vec<[[f64; 2]; 2]>,
    /// the Newton matrix (more than 4 bearings) and the row exchanges of its LU
    pub jmat: Vec<f64>,
    pub piv: Vec<usize>,
    /// the journal states and results of one bearing batch
    pub states: Vec<JournalState>,
    pub out: Vec<ForceJacobian>,
}

impl NewtonWork {
    /// Buffers for `nb` bearing DOFs and batches of up to `width` members.
    pub fn new(nb: usize, width: usize) -> Self {
        NewtonWork {
            qb: vec![0.0; nb],
            vc: vec![0.0; nb],
            r: vec![0.0; nb],
            dq: vec![0.0; nb],
            jq: vec![[[0.0; 2]; 2]; nb / 2],
            jv: vec![[[0.0; 2]; 2]; nb / 2],
            jmat: vec![0.0; nb * nb],
            piv: vec![0; nb],
            states: vec![JournalState::default(); width],
            out: vec![ForceJacobian::default(); width],
        }
    }

    /// Room for batches of up to `width` members.
    pub fn fit_batches(&mut self, width: usize) {
        if self.states.len() < width {
            self.states.resize(width, JournalState::default());
            self.out.resize(width, ForceJacobian::default());
        }
    }
}

/// The buffers of a step: the linear predictor's and the Newton iteration's.
#[derive(Debug, Clone)]
pub(super) struct Workspace {
    /// the linear predictor without (`qlin_base`) and with (`qlin`) the speed-difference term
    pub qlin_base: Vec<f64>,
    pub qlin: Vec<f64>,
    /// the speed-difference term and a velocity, n each
    pub corr: Vec<f64>,
    pub vtmp: Vec<f64>,
    /// [s_n | t_n], the right-hand side M s_n + D t_n
    pub st: Vec<f64>,
    /// the external load, and its values on the rows it declares
    pub fext: Vec<f64>,
    pub fext_rows: Vec<f64>,
    /// band path: s_n and t_n in the band order, padded by b zeros at both ends, and the
    /// padded work vector of the band solve (length n + 2b)
    pub sp: Vec<f64>,
    pub tp: Vec<f64>,
    pub wp: Vec<f64>,
    pub newton: NewtonWork,
}

impl Workspace {
    /// Buffers for `n` DOFs, the band padding `pad` and `wpad` (0 without a band), and `newton`.
    pub fn new(n: usize, pad: usize, wpad: usize, newton: NewtonWork) -> Self {
        Workspace {
            qlin_base: vec![0.0; n],
            qlin: vec![0.0; n],
            corr: vec![0.0; n],
            vtmp: vec![0.0; n],
            st: vec![0.0; 2 * n],
            fext: vec![0.0; n],
            fext_rows: Vec::new(),
            sp: vec![0.0; pad],
            tp: vec![0.0; pad],
            wp: vec![0.0; wpad],
            newton,
        }
    }
}
