//! Detection, location and criticality of the special points of a branch, between the engine
//! (which knows no bifurcations) and the problems (which know no steps).
//!
//! * [`track`]: every mode followed from point to point by its value and eigenvector.
//! * Detection (here): a fold where the tangent's parameter component changes sign; a
//!   stability change where a tracked, resolved mode crosses the boundary (the unit circle, or
//!   the imaginary axis), its kind read from that mode: through +1 (or 0) a fold or branch
//!   point, through -1 a period doubling, a complex pair a Neimark-Sacker or Hopf point. The
//!   step is refused while a mode near the boundary moves more than half its distance to it
//!   (at least [`FLOOR`]) or cannot be matched clearly, so that no pair of close crossings is
//!   jumped over; the refusal is the engine's step control.
//! * [`locate`]: each event refined on the branch to `refine_rtol` in the parameter; one that
//!   does not refine is reported as unresolved, with why, never as a bifurcation.
//! * [`criticality`]: the normal-form coefficients.
//! * [`mode`]: forward/backward, cylindrical/conical labels of the critical mode.

pub mod criticality;
pub mod locate;
pub mod mode;
pub mod track;

use super::engine::{Check, Engine, Monitor, Point};
use super::problem::{NormalForm, Problem};
use super::{ContinuationOptions, Progress, SpecialKind};
use crate::analysis::spectrum::Mode;
use track::{assign, distance, WINDOW_MARGIN};

/// Near the boundary a mode may move this much per step (in |mu| or in damping ratio) even when
/// it is closer to the boundary than that.
pub const FLOOR: f64 = 0.02;

/// A crossing mode may move this much in the step that crosses, so that its location starts
/// from a close bracket.
const CROSS: f64 = 0.25;

/// A located special point, before it is described.
pub struct Located {
    pub kind: SpecialKind,
    pub at: Point,
    /// The critical mode at the point (none for a fold without a real mode at +1).
    pub mode: Option<Mode>,
    /// Index of the branch point before it.
    pub after: usize,
    /// The criticality coefficient, or why there is none.
    pub normal_form: std::result::Result<NormalForm, String>,
    /// +1 when the crossing mode is beyond the boundary above the point's parameter, -1 below,
    /// 0 for a fold.
    pub unstable_side: f64,
}

/// A stability change seen between two points that could not be located.
#[derive(Debug, Clone, PartialEq)]
pub struct Unresolved {
    pub kind: SpecialKind,
    /// Index of the branch point before it.
    pub after: usize,
    /// The parameter at the two points around it.
    pub lo: f64,
    pub hi: f64,
    pub reason: String,
}

/// What is to be located between two points.
#[derive(Debug, Clone)]
pub struct Event {
    pub kind: SpecialKind,
    /// The tracked mode: its index at the first and at the second point (none: a fold found by
    /// the tangent alone).
    pub mode: Option<(usize, usize)>,
    /// Located by the tangent's parameter component (a fold) rather than by a mode's margin.
    pub by_tangent: bool,
}

/// A real value: |Im| below this times max(1, |value|) (two real multipliers near 1 come out of
/// the eigen solver as a pair with Im ~ sqrt(rounding)).
pub const REAL: f64 = 1e-6;

pub fn is_real(z: faer::c64) -> bool {
    z.im.abs() <= REAL * z.norm().max(1.0)
}

/// Within this distance of +1 a multiplier crosses as a real one (a fold or branch point): two
/// multipliers at 1 (a fold of limit cycles next to the trivial one) form a Jordan block, which
/// rounding splits into a pair 1 +- O(sqrt(eps)) i, not a Neimark-Sacker pair.
pub const NEAR_ONE: f64 = 0.02;

fn plus_one_like(z: faer::c64, discrete: bool) -> bool {
    discrete && (z - faer::c64::new(1.0, 0.0)).norm() <= NEAR_ONE
}

/// The kind of a mode crossing, from the mode's value.
pub fn kind_of(z: faer::c64, discrete: bool, turned: bool) -> SpecialKind {
    if plus_one_like(z, discrete) {
        return if turned {
            SpecialKind::Fold
        } else {
            SpecialKind::BranchPoint
        };
    }
    if is_real(z) {
        if discrete && z.re < 0.0 {
            SpecialKind::PeriodDoubling
        } else if turned {
            SpecialKind::Fold
        } else {
            SpecialKind::BranchPoint
        }
    } else if discrete {
        SpecialKind::NeimarkSacker
    } else {
        SpecialKind::Hopf
    }
}

/// The crossings of the boundary between a and b: every value that crosses, (index at a, index
/// at b), and whether a match was unclear in a way that matters (its alternative lies on the
/// other side).
fn crossings(a: &Point, b: &Point) -> (Vec<(usize, usize)>, bool) {
    let discrete = a.spectrum.discrete;
    let (ma, mb) = (&a.spectrum.modes, &b.spectrum.modes);
    let mat = assign(ma, mb, discrete);
    let mut out = vec![];
    let mut ambiguous = false;
    for (i, &j) in mat.to.iter().enumerate() {
        if j >= mb.len() || !(ma[i].resolved && mb[j].resolved) {
            continue;
        }
        if let Some(k) = mat.alternative[i] {
            ambiguous |= mb[k].resolved && mb[k].side(discrete) != mb[j].side(discrete);
        }
        if ma[i].side(discrete) != mb[j].side(discrete) {
            out.push((i, j));
        }
    }
    (out, ambiguous)
}

/// One member of a complex pair (the one with Im >= 0 at either end) stands for both.
fn representative(a: &Point, b: &Point, (i, j): (usize, usize)) -> bool {
    let neg = |z: faer::c64| z.im < 0.0 && !is_real(z);
    !(neg(a.spectrum.modes[i].value) && neg(b.spectrum.modes[j].value))
}

/// The detector of special points of one branch.
pub struct Detector<'o> {
    pub opts: &'o ContinuationOptions,
    pub found: Vec<Located>,
    pub unresolved: Vec<Unresolved>,
    /// the branch's index (for progress reports)
    pub branch: usize,
    /// a frequency scale (rad/s) for "an eigenvalue at 0"
    pub omega_ref: f64,
    /// every step's worst spectrum ratio (diagnostics)
    pub rejected: usize,
}

impl<'o> Detector<'o> {
    pub fn new(opts: &'o ContinuationOptions, branch: usize, omega_ref: f64) -> Self {
        Detector {
            opts,
            found: vec![],
            unresolved: vec![],
            branch,
            omega_ref,
            rejected: 0,
        }
    }

    /// The events between a and b (m unknowns).
    pub fn events(&self, a: &Point, b: &Point) -> (Vec<Event>, Option<String>) {
        let discrete = a.spectrum.discrete;
        let turned = a.tp * b.tp < 0.0;
        let (cross, ambiguous) = crossings(a, b);
        let mut events = vec![];
        let mut fold_mode = None;
        let mut explained: i64 = 0;
        for &(i, j) in &cross {
            explained += if b.spectrum.modes[j].side(discrete) > 0 {
                1
            } else {
                -1
            };
            if !representative(a, b, (i, j)) {
                continue;
            }
            let (za, zb) = (a.spectrum.modes[i].value, b.spectrum.modes[j].value);
            // the kind from the value nearer the boundary of the two
            let z = if a.spectrum.modes[i].margin(discrete).abs()
                < b.spectrum.modes[j].margin(discrete).abs()
            {
                za
            } else {
                zb
            };
            let kind = kind_of(z, discrete, turned);
            if kind == SpecialKind::Fold {
                fold_mode = Some((i, j));
                continue;
            }
            events.push(Event {
                kind,
                mode: Some((i, j)),
                by_tangent: false,
            });
        }
        if turned {
            events.push(Event {
                kind: SpecialKind::Fold,
                mode: fold_mode,
                by_tangent: true,
            });
        }
        let change = b.spectrum.unstable as i64 - a.spectrum.unstable as i64;
        let note = if change != explained {
            Some(format!("the number of unstable values changes from {} to {} but the modes tracked across the step account for {:+}", a.spectrum.unstable, b.spectrum.unstable, explained))
        } else if ambiguous {
            Some("a crossing mode could not be matched clearly between the two points".to_string())
        } else {
            None
        };
        (events, note)
    }
}

impl<P: Problem> Monitor<P> for Detector<'_> {
    fn check(&mut self, a: &Point, b: &Point, last_chance: bool) -> Check {
        let discrete = a.spectrum.discrete;
        let (ma, mb) = (&a.spectrum.modes, &b.spectrum.modes);
        let mat = assign(ma, mb, discrete);
        let mut ratio = 0.0f64;
        let mut why = String::new();
        for (i, &j) in mat.to.iter().enumerate() {
            if j >= mb.len() {
                continue;
            }
            let (x, y) = (&ma[i], &mb[j]);
            if !(x.resolved || y.resolved) {
                continue;
            }
            let (ra, rb) = (x.relative_margin(discrete), y.relative_margin(discrete));
            if ra < WINDOW_MARGIN && rb < WINDOW_MARGIN {
                continue;
            }
            let same = x.side(discrete) == y.side(discrete);
            let allowed = if same {
                (0.5 * (ra.abs() + rb.abs())).max(FLOOR)
            } else {
                CROSS
            };
            let mut r = (rb - ra).abs() / allowed;
            // a crossing value off the real axis must stay off it through the step, or a pair
            // may have met on the axis and crossed as two real values (two period doublings,
            // not a Neimark-Sacker point): the step at most twice its distance to the axis
            let plus_one = plus_one_like(x.value, discrete) && plus_one_like(y.value, discrete);
            if !(same || plus_one || is_real(x.value) && is_real(y.value)) {
                let axis = |z: faer::c64| {
                    if discrete {
                        z.im.abs()
                    } else {
                        z.im.abs() / z.norm().max(f64::MIN_POSITIVE)
                    }
                };
                let room = 2.0 * axis(x.value).min(axis(y.value));
                r = r.max(distance(x.value, y.value, discrete) / room.max(f64::MIN_POSITIVE));
            }
            // near the boundary the match itself must be clear: a value moving far, or an
            // alternative match on the other side of the boundary
            if ra.abs().min(rb.abs()) < 0.1 {
                r = r.max(distance(x.value, y.value, discrete) / 0.5);
                if let Some(k) = mat.alternative[i] {
                    if mb[k].resolved && mb[k].side(discrete) != y.side(discrete) {
                        r = r.max(2.0);
                    }
                }
            }
            if r > ratio {
                ratio = r;
                why = format!(
                    "the mode at {:.4} moves to {:.4} in one step",
                    x.value, y.value
                );
            }
        }
        // the unstable count must be explained by the tracked crossings
        let (_, note) = self.events(a, b);
        if note.is_some() {
            ratio = ratio.max(2.0);
            why = note.unwrap_or_default();
        }
        // a fold moves one real multiplier (eigenvalue) across +1 (0): a branch that turns back
        // with the unstable count unchanged has a spurious direction (the sensitivity of modes
        // the step does not resolve), and would retrace itself; a smaller step, else the end
        if a.tp * b.tp < 0.0 && a.spectrum.unstable == b.spectrum.unstable {
            ratio = ratio.max(2.0);
            why = "the branch turns back with no multiplier or eigenvalue crossing the stability \
                   boundary (no fold: its direction is dominated by modes the step does not \
                   resolve)"
                .to_string();
        }
        if ratio > 1.0 && !last_chance {
            self.rejected += 1;
            return Check::Reject((0.8 / ratio).clamp(0.1, 0.7), why);
        }
        Check::Accept(if ratio > 0.0 {
            (0.8 / ratio).min(2.0)
        } else {
            f64::INFINITY
        })
    }

    fn accepted(
        &mut self,
        eng: &mut Engine<'_, P>,
        a: &Point,
        b: &Point,
        after: usize,
        progress: &mut dyn FnMut(&Progress) -> bool,
    ) -> bool {
        let m = eng.problem.dim();
        let (events, note) = self.events(a, b);
        let p_scale = eng.problem.p_scale();
        let (pa, pb) = (a.w[m] * p_scale, b.w[m] * p_scale);
        if let Some(why) = note {
            // the step is at its minimum and still not clear: say so
            let kind = events.first().map_or(SpecialKind::BranchPoint, |e| e.kind);
            self.unresolved.push(Unresolved {
                kind,
                after,
                lo: pa.min(pb),
                hi: pa.max(pb),
                reason: why,
            });
            return true;
        }
        for ev in events {
            match locate::locate(eng, a, b, &ev, self, progress) {
                Ok(mut l) => {
                    l.after = after;
                    self.found.push(l);
                }
                Err(locate::Failure::Interrupted) => return false,
                Err(locate::Failure::Unresolved(reason)) => {
                    self.unresolved.push(Unresolved {
                        kind: ev.kind,
                        after,
                        lo: pa.min(pb),
                        hi: pa.max(pb),
                        reason,
                    });
                }
            }
        }
        true
    }
}
