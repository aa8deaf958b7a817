//! One-call entry points: a [`Simulator`] for an assembled rotor with its coupling
//! misalignment loads wired in.

use super::newmark::{ExternalLoad, InitialState, NewmarkOptions, Outcome, Simulator};
use super::profile::SpeedProfile;
use crate::fe::Assembled;
use crate::misalignment::coupling_loads;

/// True when some coupling has a nonzero offset (only then is a per-step load needed).
pub fn has_misalignment(asm: &Assembled) -> bool {
    asm.couplings.iter().any(|c| c.coupling.radial_offset != 0.0 || c.coupling.angular_offset != 0.0)
}

/// The coupling misalignment loads of a model as an [`ExternalLoad`], nonzero only on the rows of
/// the couplings' flange elements.
pub struct CouplingLoads<'a> {
    pub asm: &'a Assembled,
}

impl ExternalLoad for CouplingLoads<'_> {
    fn add_load(&mut self, _t: f64, phi: f64, speed: f64, accel: f64, f: &mut [f64]) {
        coupling_loads(self.asm, phi, speed, accel, f)
    }
    fn rows(&self) -> Option<Vec<usize>> {
        Some(self.asm.couplings.iter().flat_map(|c| c.rows.iter().copied()).collect())
    }
}

/// A simulator for `asm` with every load of the model: gravity, unbalance and (when present) the
/// rigid-coupling misalignment.
pub fn simulator(asm: &Assembled, opts: NewmarkOptions) -> crate::Result<Simulator<'_>> {
    let sim = Simulator::new(asm, opts)?;
    Ok(if has_misalignment(asm) {
        sim.with_external_load(CouplingLoads { asm })
    } else {
        sim
    })
}

/// Integrate `asm` from `initial` to `t_end` with step `dt` under the speed `profile`.
pub fn simulate(
    asm: &Assembled,
    profile: &SpeedProfile,
    t_end: f64,
    dt: f64,
    initial: &InitialState,
    opts: NewmarkOptions,
    callback: &mut dyn FnMut(f64) -> bool,
) -> Outcome {
    match simulator(asm, opts) {
        Ok(mut sim) => sim.run_with_callback(profile, t_end, dt, initial, callback),
        Err(e) => Outcome { response: Default::default(), stats: Default::default(), error: Some(e) },
    }
}
