//! An iterative solver that did not converge: which one, why, and its last iterate where known.

use super::Error;

/// The iterative solver that failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Solver {
    /// The static equilibrium's Newton iteration (also the residual of an equilibrium branch).
    Equilibrium,
    /// Shooting for a periodic orbit (also the residual of a periodic branch).
    Shooting,
    /// The first point of a continuation (the start and its retries, the first orbit).
    ContinuationStart,
    /// The pseudo-arclength corrector of a continuation, or its tangent.
    ContinuationCorrector,
    /// Branch switching at a Hopf or period-doubling point.
    BranchSwitch,
    /// The normal form (criticality) of a bifurcation point.
    NormalForm,
    /// Eigenvalues or eigenvectors of a dense matrix (QR, inverse-iteration refinement).
    Eigen,
    /// The spectrum of the linearized system (the shifted, inverted pencil).
    Spectrum,
    /// The Floquet multipliers of a monodromy matrix.
    Floquet,
    /// The Reynolds film of a finite bearing (cavitation active set, film matrix).
    ReynoldsFilm,
    /// The force table of a finite bearing.
    ForceTable,
}

impl Solver {
    /// The name used across the boundary ("equilibrium", "shooting", "continuation_start",
    /// "continuation_corrector", "branch_switch", "normal_form", "eigen", "spectrum",
    /// "floquet", "reynolds_film", "force_table").
    pub fn name(self) -> &'static str {
        match self {
            Solver::Equilibrium => "equilibrium",
            Solver::Shooting => "shooting",
            Solver::ContinuationStart => "continuation_start",
            Solver::ContinuationCorrector => "continuation_corrector",
            Solver::BranchSwitch => "branch_switch",
            Solver::NormalForm => "normal_form",
            Solver::Eigen => "eigen",
            Solver::Spectrum => "spectrum",
            Solver::Floquet => "floquet",
            Solver::ReynoldsFilm => "reynolds_film",
            Solver::ForceTable => "force_table",
        }
    }

    /// Every solver, in declaration order.
    pub const ALL: [Solver; 11] = [
        Solver::Equilibrium,
        Solver::Shooting,
        Solver::ContinuationStart,
        Solver::ContinuationCorrector,
        Solver::BranchSwitch,
        Solver::NormalForm,
        Solver::Eigen,
        Solver::Spectrum,
        Solver::Floquet,
        Solver::ReynoldsFilm,
        Solver::ForceTable,
    ];
}

/// A solver that did not converge. `reason` is the whole message after "no convergence: ";
/// the other fields are `None` where the solver does not know them.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergenceFailure {
    pub solver: Solver,
    pub reason: String,
    /// Newton (or inner) iterations made.
    pub iterations: Option<usize>,
    /// The last residual or correction norm (in the solver's own scaling).
    pub residual: Option<f64>,
    /// The continuation parameter's value (or the speed, rad/s) at the failure.
    pub parameter: Option<f64>,
    /// The period (s) of the last iterate of an orbit.
    pub period: Option<f64>,
    /// The last iterate (the solver's unknowns, SI units).
    pub state: Option<Vec<f64>>,
}

impl ConvergenceFailure {
    /// A failure of `solver` with nothing known but the reason.
    pub fn new(solver: Solver, reason: impl Into<String>) -> Self {
        ConvergenceFailure {
            solver,
            reason: reason.into(),
            iterations: None,
            residual: None,
            parameter: None,
            period: None,
            state: None,
        }
    }

    pub fn with_iterations(mut self, n: usize) -> Self {
        self.iterations = Some(n);
        self
    }

    pub fn with_residual(mut self, r: f64) -> Self {
        self.residual = Some(r);
        self
    }

    pub fn with_parameter(mut self, p: f64) -> Self {
        self.parameter = Some(p);
        self
    }

    pub fn with_period(mut self, t: f64) -> Self {
        self.period = Some(t);
        self
    }

    pub fn with_state(mut self, x: Vec<f64>) -> Self {
        self.state = Some(x);
        self
    }
}

impl std::fmt::Display for ConvergenceFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "no convergence: {}", self.reason)
    }
}

impl From<ConvergenceFailure> for Error {
    fn from(f: ConvergenceFailure) -> Self {
        Error::NoConvergence(Box::new(f))
    }
}

impl Error {
    /// [`Error::NoConvergence`] of `solver` with only a reason.
    pub fn no_convergence(solver: Solver, reason: impl Into<String>) -> Self {
        ConvergenceFailure::new(solver, reason).into()
    }

    /// The solver of a convergence failure.
    pub fn solver(&self) -> Option<Solver> {
        match self {
            Error::NoConvergence(f) => Some(f.solver),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_convergence_failure_keeps_the_message_and_its_fields() {
        let e: Error = ConvergenceFailure::new(Solver::ContinuationCorrector, "corrector: x")
            .with_iterations(7)
            .with_residual(1e-3)
            .with_parameter(250.0)
            .with_state(vec![1.0, 2.0])
            .into();
        assert_eq!(e.to_string(), "no convergence: corrector: x");
        assert_eq!(e.solver(), Some(Solver::ContinuationCorrector));
        let Error::NoConvergence(f) = e else {
            unreachable!()
        };
        assert_eq!(
            (f.iterations, f.residual, f.parameter),
            (Some(7), Some(1e-3), Some(250.0))
        );
        assert_eq!(f.state.as_deref(), Some(&[1.0, 2.0][..]));
        let names: Vec<_> = Solver::ALL.iter().map(|s| s.name()).collect();
        let mut unique = names.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(names.len(), unique.len());
    }
}
