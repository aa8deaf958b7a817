//! Labels of a critical mode a user of the field reads: forward or backward whirl, cylindrical
//! or conical motion of the journals, and its frequency.

use faer::c64;

use crate::analysis::spectrum::Mode;
use crate::fe::Assembled;

/// What a critical mode looks like.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeLabel {
    /// "forward", "backward" (against the shaft's rotation), "mixed" (nodes disagree) or
    /// "none" (a real value: no oscillation).
    pub whirl: &'static str,
    /// "cylindrical" (the outermost journals in phase), "conical" (in opposition), "mixed", or
    /// "" with fewer than two bearings.
    pub shape: &'static str,
    /// Frequency of the mode, rad/s (|Im lambda|, or the eigenvector's |v| / |q| for a
    /// multiplier).
    pub frequency: f64,
}

/// The label of `mode` (its vector in length-scaled (q, v) components, `omega_scale` the
/// frequency that scales v: 1 for an eigenvalue's vector (v = lambda q), the map's for a
/// multiplier's) on `asm` running at `speed` (rad/s).
pub fn label(
    asm: &Assembled,
    mode: &Mode,
    omega_scale: f64,
    speed: f64,
    discrete: bool,
) -> ModeLabel {
    let n = asm.n_dof;
    let v = &mode.vector;
    if v.len() < 2 * n {
        return ModeLabel {
            whirl: "mixed",
            shape: "",
            frequency: mode.omega,
        };
    }
    // the continuous eigenvalue the vector stands for: v = lambda q
    let (q, dq) = (&v[..n], &v[n..2 * n]);
    let qq: f64 = q.iter().map(|z| z.norm_sqr()).sum();
    let lam = if discrete {
        q.iter().zip(dq).map(|(a, b)| a.conj() * b).sum::<c64>() / qq.max(f64::MIN_POSITIVE)
            * omega_scale
    } else {
        mode.value
    };
    let frequency = if discrete {
        mode.omega
    } else {
        mode.value.im.abs()
    };
    let real = if discrete {
        mode.value.im.abs() <= 1e-9 * mode.value.norm().max(1.0)
            && lam.im.abs() <= 1e-6 * lam.norm()
    } else {
        mode.value.im == 0.0
    };
    // e^{+i w t} convention: take the member with Im lambda > 0
    let flip = lam.im < 0.0;
    let at = |d: usize| if flip { q[d].conj() } else { q[d] };
    let whirl = if real {
        "none"
    } else {
        let mut votes = vec![];
        let amps: Vec<(f64, f64)> = asm
            .node_dof
            .iter()
            .filter(|&&b| b + 1 < n)
            .map(|&b| {
                let (ux, uy) = (at(b), at(b + 1));
                let i = c64::new(0.0, 1.0);
                ((ux + i * uy).norm(), (ux - i * uy).norm())
            })
            .collect();
        let big = amps.iter().map(|(f, b)| f + b).fold(0.0, f64::max);
        for (f, b) in amps {
            if f + b > 1e-2 * big {
                votes.push((f - b) / (f + b));
            }
        }
        let forward = votes.iter().all(|d| *d > 1e-6);
        let backward = votes.iter().all(|d| *d < -1e-6);
        match (forward, backward, speed >= 0.0) {
            (true, _, true) | (_, true, false) => "forward",
            (_, true, true) | (true, _, false) => "backward",
            _ => "mixed",
        }
    };
    // the outermost bearings by position
    let z = asm.node_positions();
    let mut journals: Vec<(f64, usize, usize)> = asm
        .bearings
        .iter()
        .map(|b| (z.get(b.node).copied().unwrap_or(0.0), b.dof_x, b.dof_y))
        .collect();
    journals.sort_by(|a, b| a.0.total_cmp(&b.0));
    let shape = if journals.len() < 2 {
        ""
    } else {
        let (_, ax, ay) = journals[0];
        let (_, bx, by) = journals[journals.len() - 1];
        let (a, b) = ([at(ax), at(ay)], [at(bx), at(by)]);
        let ab: c64 = a.iter().zip(&b).map(|(x, y)| x.conj() * y).sum();
        let na = a.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        let nb = b.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        let r = ab.re / (na * nb).max(f64::MIN_POSITIVE);
        if r > 0.5 {
            "cylindrical"
        } else if r < -0.5 {
            "conical"
        } else {
            "mixed"
        }
    };
    ModeLabel {
        whirl,
        shape,
        frequency,
    }
}
