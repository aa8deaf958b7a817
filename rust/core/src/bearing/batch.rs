//! Bearings evaluated together: the [`BearingBatch`] trait (force and Jacobian of all the
//! bearings of one kind at once) and the model's bearings grouped into batches ([`Batches`]).
//!
//! The integrator evaluates the nonlinear bearings of a model through [`Batches`] only: every
//! batch is asked for the force and Jacobian of its members at their journal states, and the
//! members a batch leaves out (its bit in the returned mask) and the bearings of no batch are
//! evaluated one by one through their [`Bearing`] law, which is the reference: a batch is a
//! faster way to the same numbers, never a different law. The built-in batches are the lane
//! kernels of the short bearing ([`ShortBatch`]) and of the finite bearing on its force table
//! ([`TableBatch`]), dispatched statically; a new kind adds its own batch through
//! [`Batches::add`] (the integrator's `Stepper::with_bearing_batch`) and touches no integrator
//! code.

use super::finite::batch::TableBatch;
use super::finite::FiniteBearing;
use super::lanes::LANES;
use super::short::{ShortBatch, ShortBearing};
use super::{Bearing, ForceJacobian, JournalState};
use crate::error::{Error, Result};

/// The most members of one batch (the mask of the members left to their scalar law is a
/// `u64`).
pub const MAX_MEMBERS: usize = 64;

/// The force and Jacobian of several bearings at once.
pub trait BearingBatch: Send + Sync + std::fmt::Debug {
    /// The indices of the members among the model's nonlinear bearings, in the order of the
    /// `states` and `out` of [`BearingBatch::eval`]: 1 to [`MAX_MEMBERS`], distinct.
    fn members(&self) -> &[usize];

    /// The force and Jacobian (as [`Bearing::force_jacobian_at`]) of member `k` at `states[k]`
    /// into `out[k]`, at the shaft speed `speed` (rad/s) and the coil current
    /// `currents[members()[k]]` (A; `currents` holds one value per nonlinear bearing of the
    /// model). `states` and `out` have one entry per member. Returns the bit mask of the members
    /// to evaluate through their scalar law instead (a state the batch does not cover, a check
    /// that fails), whose `out` entries are then unspecified.
    fn eval(
        &self,
        states: &[JournalState],
        speed: f64,
        currents: &[f64],
        out: &mut [ForceJacobian],
    ) -> u64;
}

/// A lane kernel: the force law of 1 to [`LANES`] bearings of one kind in one straight-line
/// body over SIMD lanes.
pub trait LaneKernel: Send + Sync + std::fmt::Debug {
    /// Number of bearings.
    fn len(&self) -> usize;

    /// Always false (a kernel has one bearing at least).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Force and Jacobian of bearing i at `s[i]` (i < len) and speed `om` (rad/s) into
    /// `out[i]`. Returns the bit mask of the bearings to evaluate with the scalar law instead
    /// (flagged), whose `out` entries are unspecified.
    fn eval(&self, s: &[JournalState], om: f64, out: &mut [ForceJacobian; LANES]) -> u32;
}

/// A lane kernel of up to [`LANES`] bearings and the indices of its members.
#[derive(Debug, Clone)]
pub struct Lanes<B> {
    kernel: B,
    idx: [usize; LANES],
    n: usize,
    /// The squares of the members' batch radii ([`Bearing::batch_radius`]), m^2, when any is
    /// finite (a film with its contact ring).
    within: Option<[f64; LANES]>,
}

impl<B> Lanes<B> {
    fn new(kernel: B, members: &[usize], laws: &[&dyn Bearing]) -> Self {
        let mut idx = [0; LANES];
        idx[..members.len()].copy_from_slice(members);
        let mut within = [f64::INFINITY; LANES];
        for (w, &i) in within.iter_mut().zip(members) {
            *w = laws[i].batch_radius().powi(2);
        }
        Lanes {
            kernel,
            idx,
            n: members.len(),
            within: within.iter().any(|w| w.is_finite()).then_some(within),
        }
    }

    /// The bits of the members whose journal is at or beyond its batch radius.
    #[inline(always)]
    fn beyond(&self, s: &[JournalState]) -> u64 {
        let Some(within) = &self.within else {
            return 0;
        };
        (0..self.n)
            .filter(|&k| s[k].x * s[k].x + s[k].y * s[k].y >= within[k])
            .fold(0, |m, k| m | 1 << k)
    }
}

impl<B: LaneKernel> BearingBatch for Lanes<B> {
    fn members(&self) -> &[usize] {
        &self.idx[..self.n]
    }
    /// The kernel straight into `out` when it has [`LANES`] entries, else into an array of
    /// [`LANES`] whose members' results are copied out.
    #[inline(always)]
    fn eval(&self, s: &[JournalState], w: f64, _: &[f64], out: &mut [ForceJacobian]) -> u64 {
        let flagged = match <&mut [ForceJacobian; LANES]>::try_from(&mut out[..]) {
            Ok(lanes) => u64::from(self.kernel.eval(s, w, lanes)),
            Err(_) => {
                let mut lanes = [ForceJacobian::default(); LANES];
                let flagged = self.kernel.eval(s, w, &mut lanes);
                out[..self.n].copy_from_slice(&lanes[..self.n]);
                u64::from(flagged)
            }
        };
        flagged | self.beyond(s)
    }
}

/// One batch: a built-in lane kernel (static dispatch) or a batch of another kind.
#[derive(Debug)]
pub enum Batch<'a> {
    /// Short bearings ([`ShortBatch`]).
    Short(Lanes<ShortBatch>),
    /// Finite bearings on their force tables ([`TableBatch`]).
    Table(Lanes<TableBatch>),
    /// Any other kind.
    Custom(Box<dyn BearingBatch + 'a>),
}

impl BearingBatch for Batch<'_> {
    #[inline(always)]
    fn members(&self) -> &[usize] {
        match self {
            Batch::Short(b) => b.members(),
            Batch::Table(b) => b.members(),
            Batch::Custom(b) => b.members(),
        }
    }
    #[inline(always)]
    fn eval(&self, s: &[JournalState], w: f64, cur: &[f64], out: &mut [ForceJacobian]) -> u64 {
        match self {
            Batch::Short(b) => b.eval(s, w, cur, out),
            Batch::Table(b) => b.eval(s, w, cur, out),
            Batch::Custom(b) => b.eval(s, w, cur, out),
        }
    }
}

/// The nonlinear bearings of a model in batches, and the bearings evaluated one by one.
#[derive(Debug)]
pub struct Batches<'a> {
    batches: Vec<Batch<'a>>,
    single: Vec<usize>,
    n_bearings: usize,
    width: usize,
}

impl<'a> Batches<'a> {
    /// The built-in batches of `laws` (the model's nonlinear bearings in order): the short
    /// bearings in groups of up to [`LANES`], then the finite bearings on their force tables
    /// likewise (groups of one are left single, a batch does not pay for them); the others
    /// single. Without `enabled` every bearing is single.
    pub fn builtin(laws: &[&dyn Bearing], enabled: bool) -> Self {
        let nb = laws.len();
        let mut batched = vec![false; nb];
        let mut groups = |of: &dyn Fn(usize) -> bool| -> Vec<Vec<usize>> {
            let members: Vec<usize> = if enabled {
                (0..nb).filter(|&i| of(i)).collect()
            } else {
                Vec::new()
            };
            let chunks: Vec<Vec<usize>> = members
                .chunks(LANES)
                .filter(|c| c.len() > 1)
                .map(|c| c.to_vec())
                .collect();
            chunks.iter().flatten().for_each(|&i| batched[i] = true);
            chunks
        };
        let mut batches = Vec::new();
        for chunk in groups(&|i| laws[i].as_short().is_some()) {
            let group: Vec<&ShortBearing> = chunk
                .iter()
                .map(|&i| laws[i].as_short().expect("short"))
                .collect();
            let kernel = ShortBatch::new(&group).expect("1..=LANES bearings");
            batches.push(Batch::Short(Lanes::new(kernel, &chunk, laws)));
        }
        for chunk in groups(&|i| laws[i].as_table_batchable().is_some()) {
            let group: Vec<&FiniteBearing> = chunk
                .iter()
                .map(|&i| laws[i].as_table_batchable().expect("table"))
                .collect();
            let kernel = TableBatch::new(&group).expect("1..=LANES bearings on tables");
            batches.push(Batch::Table(Lanes::new(kernel, &chunk, laws)));
        }
        let width = batches.iter().map(|b| b.members().len()).max().unwrap_or(0);
        Batches {
            batches,
            single: (0..nb).filter(|&i| !batched[i]).collect(),
            n_bearings: nb,
            width,
        }
    }

    /// Evaluate the members of `batch` (bearings evaluated one by one so far, distinct, 1 to
    /// [`MAX_MEMBERS`]) together through it.
    pub fn add(&mut self, batch: Box<dyn BearingBatch + 'a>) -> Result<()> {
        let m = batch.members();
        if m.is_empty() || m.len() > MAX_MEMBERS {
            return Err(Error::invalid(
                "bearing batch",
                format!("{} members", m.len()),
                format!("a batch has 1 to {MAX_MEMBERS} members"),
            ));
        }
        for (k, &i) in m.iter().enumerate() {
            if i >= self.n_bearings {
                return Err(Error::invalid(
                    "bearing batch",
                    format!("member {i}"),
                    format!("the model has {} nonlinear bearings", self.n_bearings),
                ));
            }
            if m[..k].contains(&i) || !self.single.contains(&i) {
                return Err(Error::invalid(
                    "bearing batch",
                    format!("member {i}"),
                    "already in a batch (each bearing belongs to one batch at most)",
                ));
            }
        }
        self.single.retain(|i| !m.contains(i));
        self.width = self.width.max(m.len());
        self.batches.push(Batch::Custom(batch));
        Ok(())
    }

    /// The batches, in the order of evaluation.
    pub fn batches(&self) -> &[Batch<'a>] {
        &self.batches
    }

    /// The bearings of no batch (evaluated one by one through their law).
    pub fn single(&self) -> &[usize] {
        &self.single
    }

    /// The most members of a batch (the length of the buffers of an evaluation).
    pub fn width(&self) -> usize {
        self.width
    }
}
