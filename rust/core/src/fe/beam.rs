//! Timoshenko beam element (shear deformation and rotary inertia), 8 DOFs.
//!
//! Element DOFs `[x1, y1, rx1, ry1, x2, y2, rx2, ry2]` (crate convention: `ry = du/dz`,
//! `rx = -dv/dz`), as in Friswell et al., *Dynamics of Rotating Machines* (2010), ch. 5.
//!
//! The matrices are built from the planar Timoshenko element with DOFs `[w1, b1, w2, b2]`, where
//! `b` is the slope-like rotation of the section (`b = dw/dz` without shear). The x-z plane uses
//! it directly (`w = u`, `b = ry`); the y-z plane has `w = v`, `b = -rx`, which flips the sign of
//! every rotation row and column. Writing both planes through one planar matrix keeps the two
//! planes consistent by construction.
//!
//! The equation of one element is `M q'' + (speed G + C) q' + K q = F`, with `G` speed-independent.

use nalgebra::{SMatrix, SVector};

use crate::model::Element;

/// 8 x 8 element matrix.
pub type Matrix8 = SMatrix<f64, 8, 8>;
type Matrix4 = SMatrix<f64, 4, 4>;

/// Cross-section and derived element properties (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Area A = pi (do^2 - di^2) / 4, m^2.
    pub area: f64,
    /// Second moment of area I = pi (do^4 - di^4) / 64, m^4 (polar: 2 I).
    pub second_moment: f64,
    /// Shear coefficient kappa (-).
    pub kappa: f64,
    /// Shear parameter Phi = 12 E I / (kappa G A l^2) (-).
    pub phi: f64,
}

/// Shear coefficient of a circular (hollow) section, Hutchinson / Cowper form:
/// `kappa = 6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2)`, `m = di / do`.
/// At `m = 0` this is the solid-circle value `6 (1 + nu) / (7 + 6 nu)`.
pub fn shear_coefficient(poisson_ratio: f64, diameter_ratio: f64) -> f64 {
    let nu = poisson_ratio;
    let m2 = diameter_ratio * diameter_ratio;
    let a = (1.0 + m2) * (1.0 + m2);
    6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m2)
}

/// Section properties and shear parameter of an element.
pub fn section(e: &Element) -> Section {
    let (d_o, d_i) = (e.outer_diameter, e.inner_diameter);
    let area = std::f64::consts::PI * (d_o * d_o - d_i * d_i) / 4.0;
    let second_moment = std::f64::consts::PI * (d_o.powi(4) - d_i.powi(4)) / 64.0;
    let kappa = shear_coefficient(e.material.poisson_ratio, d_i / d_o);
    let g = e.material.shear_modulus();
    let phi = 12.0 * e.material.youngs_modulus * second_moment / (kappa * g * area * e.length * e.length);
    Section { area, second_moment, kappa, phi }
}

/// Mass of the element, kg.
pub fn element_mass(e: &Element) -> f64 {
    e.material.density * section(e).area * e.length
}

/// Local indices of the x-z plane `[u1, ry1, u2, ry2]` and the y-z plane `[v1, rx1, v2, rx2]`,
/// and the sign that maps the crate DOF onto the planar DOF (`b = -rx` in the y-z plane).
const IX: [usize; 4] = [0, 3, 4, 7];
const IY: [usize; 4] = [1, 2, 5, 6];
const SY: [f64; 4] = [1.0, -1.0, 1.0, -1.0];

/// Place one planar matrix into both bending planes (no coupling between them).
fn both_planes(p: &Matrix4) -> Matrix8 {
    let mut out = Matrix8::zeros();
    for a in 0..4 {
        for b in 0..4 {
            out[(IX[a], IX[b])] = p[(a, b)];
            out[(IY[a], IY[b])] = SY[a] * SY[b] * p[(a, b)];
        }
    }
    out
}

fn planar_stiffness(e: &Element) -> Matrix4 {
    let s = section(e);
    let l = e.length;
    let ph = s.phi;
    let c = e.material.youngs_modulus * s.second_moment / ((1.0 + ph) * l.powi(3));
    let (a, b) = ((4.0 + ph) * l * l, (2.0 - ph) * l * l);
    c * Matrix4::new(
        12.0, 6.0 * l, -12.0, 6.0 * l, //
        6.0 * l, a, -6.0 * l, b, //
        -12.0, -6.0 * l, 12.0, -6.0 * l, //
        6.0 * l, b, -6.0 * l, a,
    )
}

fn planar_translational_mass(e: &Element) -> Matrix4 {
    let s = section(e);
    let l = e.length;
    let p = s.phi;
    let c = e.material.density * s.area * l / (840.0 * (1.0 + p) * (1.0 + p));
    let m1 = 312.0 + 588.0 * p + 280.0 * p * p;
    let m2 = (44.0 + 77.0 * p + 35.0 * p * p) * l;
    let m3 = 108.0 + 252.0 * p + 140.0 * p * p;
    let m4 = (26.0 + 63.0 * p + 35.0 * p * p) * l;
    let m5 = (8.0 + 14.0 * p + 7.0 * p * p) * l * l;
    let m6 = (6.0 + 14.0 * p + 7.0 * p * p) * l * l;
    c * Matrix4::new(
        m1, m2, m3, -m4, //
        m2, m5, m4, -m6, //
        m3, m4, m1, -m2, //
        -m4, -m6, -m2, m5,
    )
}

/// Planar rotary-inertia matrix for a distributed rotational inertia `j` per unit length
/// (kg m^2 / m): `rho I` for the diametral inertia, `2 rho I` for the polar one.
fn planar_rotary(e: &Element, j: f64) -> Matrix4 {
    let l = e.length;
    let p = section(e).phi;
    let c = j / (30.0 * l * (1.0 + p) * (1.0 + p));
    let m7 = 36.0;
    let m8 = (3.0 - 15.0 * p) * l;
    let m9 = (4.0 + 5.0 * p + 10.0 * p * p) * l * l;
    let m10 = (1.0 + 5.0 * p - 5.0 * p * p) * l * l;
    c * Matrix4::new(
        m7, m8, -m7, m8, //
        m8, m9, -m8, -m10, //
        -m7, -m8, m7, -m8, //
        m8, -m10, -m8, m9,
    )
}

/// Elastic bending stiffness matrix (N/m, N, N m per rad), including shear (Phi).
pub fn stiffness(e: &Element) -> Matrix8 {
    both_planes(&planar_stiffness(e))
}

/// Consistent translational mass matrix (kg), including shear (Phi).
pub fn translational_mass(e: &Element) -> Matrix8 {
    both_planes(&planar_translational_mass(e))
}

/// Rotary (rotatory) inertia mass matrix from the diametral inertia rho I per unit length.
pub fn rotary_mass(e: &Element) -> Matrix8 {
    both_planes(&planar_rotary(e, e.material.density * section(e).second_moment))
}

/// Total element mass matrix: translational plus rotary inertia.
pub fn mass(e: &Element) -> Matrix8 {
    translational_mass(e) + rotary_mass(e)
}

/// Gyroscopic matrix (kg m^2 units of inertia; multiplied by the speed in rad/s), skew-symmetric.
///
/// From the kinetic energy term `speed * integral(rho Ip rx' ry dz)` with the polar inertia per
/// length `rho Ip = 2 rho I`: with `R` the planar rotary matrix for `2 rho I`, the x-z rows get
/// `+R` against the planar y-z DOFs and the y-z rows `-R` against the x-z DOFs. For a lumped disk
/// this reduces to `G[rx, ry] = Ip`, `G[ry, rx] = -Ip` (see [`super::disk`]).
pub fn gyroscopic(e: &Element) -> Matrix8 {
    let r = planar_rotary(e, 2.0 * e.material.density * section(e).second_moment);
    let mut g = Matrix8::zeros();
    for a in 0..4 {
        for b in 0..4 {
            // x-z equations, driven by the y-z planar rates b_y = SY * q_y.
            g[(IX[a], IY[b])] = r[(a, b)] * SY[b];
            // y-z equations (premultiplied by SY to return to crate DOFs).
            g[(IY[a], IX[b])] = -SY[a] * r[(a, b)];
        }
    }
    g
}

/// Rigid-body translation of an element along x (1 on x DOFs) or y.
pub fn rigid_translation(dir_y: bool) -> SVector<f64, 8> {
    let mut v = SVector::<f64, 8>::zeros();
    let i = if dir_y { 1 } else { 0 };
    v[i] = 1.0;
    v[i + 4] = 1.0;
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Material;

    fn steel() -> Material {
        Material { density: 7800.0, youngs_modulus: 206.7e9, poisson_ratio: 0.3 }
    }

    fn elem(l: f64, d_o: f64, d_i: f64) -> Element {
        Element { length: l, outer_diameter: d_o, inner_diameter: d_i, material: steel() }
    }

    fn rel_asym(a: &Matrix8, skew: bool) -> f64 {
        let b = if skew { a + a.transpose() } else { a - a.transpose() };
        b.abs().max() / a.abs().max()
    }

    #[test]
    fn shear_coefficient_reduces_to_solid_and_matches_table() {
        let nu = 0.3;
        assert!((shear_coefficient(nu, 0.0) - 6.0 * 1.3 / 8.8).abs() < 1e-15);
        // Thin-walled tube limit (m -> 1): 2 (1 + nu) / (4 + 3 nu) (Cowper 1966).
        let thin = shear_coefficient(nu, 1.0);
        assert!((thin - 2.0 * 1.3 / 4.9).abs() < 1e-12, "{thin}");
    }

    #[test]
    fn symmetry_and_skew() {
        for e in [elem(0.1, 0.05, 0.0), elem(0.02, 0.08, 0.03)] {
            assert!(rel_asym(&stiffness(&e), false) < 1e-14);
            assert!(rel_asym(&mass(&e), false) < 1e-14);
            assert!(rel_asym(&gyroscopic(&e), true) < 1e-14);
            let m = mass(&e);
            assert!(m.cholesky().is_some(), "element mass must be positive definite");
            assert!(gyroscopic(&e).abs().max() > 0.0);
        }
    }

    #[test]
    fn stiffness_annihilates_rigid_modes() {
        let e = elem(0.07, 0.05, 0.01);
        let k = stiffness(&e);
        let l = e.length;
        let th = 1e-3;
        // x plane: u = z th, ry = th; y plane: v = z th, rx = -th.
        let mut rx = SVector::<f64, 8>::zeros();
        rx[3] = th;
        rx[4] = l * th;
        rx[7] = th;
        let mut ry = SVector::<f64, 8>::zeros();
        ry[2] = -th;
        ry[5] = l * th;
        ry[6] = -th;
        let scale = k.abs().max();
        for v in [rigid_translation(false), rigid_translation(true), rx, ry] {
            assert!((k * v).abs().max() < 1e-12 * scale * v.abs().max().max(1.0));
        }
    }

    #[test]
    fn mass_of_rigid_motions() {
        let e = elem(0.13, 0.06, 0.02);
        let s = section(&e);
        let rho = e.material.density;
        let m = mass(&e);
        for dir in [false, true] {
            let t = rigid_translation(dir);
            let mt = (t.transpose() * m * t)[0];
            assert!((mt - element_mass(&e)).abs() < 1e-12 * mt);
        }
        // Rigid rotation about the left end: inertia rho A l^3 / 3 + rho I l.
        let l = e.length;
        let mut r = SVector::<f64, 8>::zeros();
        r[3] = 1.0;
        r[4] = l;
        r[7] = 1.0;
        let j = (r.transpose() * m * r)[0];
        let exact = rho * s.area * l.powi(3) / 3.0 + rho * s.second_moment * l;
        assert!((j - exact).abs() < 1e-12 * exact, "{j} vs {exact}");
        // Rigid tilts in both planes (rx = -1 with v = z; ry = 1 with u = z): the gyroscopic
        // coupling is G[rx, ry] = Ip summed, Ip = 2 rho I l, so a^T G b = -Ip.
        let mut a = SVector::<f64, 8>::zeros();
        a[2] = -1.0;
        a[5] = l;
        a[6] = -1.0;
        let gp = -(a.transpose() * gyroscopic(&e) * r)[0];
        let ip = 2.0 * rho * s.second_moment * l;
        assert!((gp - ip).abs() < 1e-12 * ip, "{gp} vs {ip}");
    }

    #[test]
    fn euler_bernoulli_limit() {
        // Phi -> 0 for a very slender element: stiffness 12 EI / l^3 term.
        let e = elem(10.0, 0.01, 0.0);
        let s = section(&e);
        assert!(s.phi < 1e-5);
        let k = stiffness(&e);
        let ei = e.material.youngs_modulus * s.second_moment;
        assert!((k[(0, 0)] - 12.0 * ei / 1000.0).abs() < 1e-4 * k[(0, 0)]);
        assert!((k[(1, 2)] + 6.0 * ei / 100.0).abs() < 1e-4 * k[(0, 0)] * 10.0);
    }

    /// Interdependent interpolation of the planar Timoshenko element (Przemieniecki; Friswell
    /// eq. 5.xx): displacement w(xi) and section rotation b(xi) for the DOFs [w1, b1, w2, b2].
    fn shapes(xi: f64, l: f64, p: f64) -> ([f64; 4], [f64; 4], [f64; 4], [f64; 4]) {
        let c = 1.0 / (1.0 + p);
        let (x2, x3) = (xi * xi, xi * xi * xi);
        let w = [
            c * (1.0 - 3.0 * x2 + 2.0 * x3 + p * (1.0 - xi)),
            c * l * (xi - 2.0 * x2 + x3 + 0.5 * p * (xi - x2)),
            c * (3.0 * x2 - 2.0 * x3 + p * xi),
            c * l * (-x2 + x3 + 0.5 * p * (x2 - xi)),
        ];
        // dw/dz
        let dw = [
            c * (-6.0 * xi + 6.0 * x2 - p) / l,
            c * (1.0 - 4.0 * xi + 3.0 * x2 + 0.5 * p * (1.0 - 2.0 * xi)),
            c * (6.0 * xi - 6.0 * x2 + p) / l,
            c * (-2.0 * xi + 3.0 * x2 + 0.5 * p * (2.0 * xi - 1.0)),
        ];
        let b = [
            c * 6.0 * (x2 - xi) / l,
            c * (1.0 - 4.0 * xi + 3.0 * x2 + p * (1.0 - xi)),
            c * 6.0 * (xi - x2) / l,
            c * (-2.0 * xi + 3.0 * x2 + p * xi),
        ];
        // db/dz
        let db = [
            c * 6.0 * (2.0 * xi - 1.0) / (l * l),
            c * (-4.0 + 6.0 * xi - p) / l,
            c * 6.0 * (1.0 - 2.0 * xi) / (l * l),
            c * (-2.0 + 6.0 * xi + p) / l,
        ];
        (w, dw, b, db)
    }

    /// The closed-form planar matrices equal the energy integrals of the interpolation:
    /// M_t = int rho A w w, M_r = int rho I b b, K = int E I b' b' + kappa G A (w' - b)^2.
    #[test]
    fn planar_matrices_match_shape_function_integrals() {
        // 5-point Gauss-Legendre on [0, 1]: exact for the degree-6 integrands.
        let gx = [0.0, -0.538_469_310_105_683, 0.538_469_310_105_683, -0.906_179_845_938_664, 0.906_179_845_938_664];
        let gw = [0.568_888_888_888_889, 0.478_628_670_499_366, 0.478_628_670_499_366, 0.236_926_885_056_189, 0.236_926_885_056_189];
        for e in [elem(0.1, 0.05, 0.0), elem(0.01, 0.08, 0.02)] {
            let s = section(&e);
            let (l, p, rho) = (e.length, s.phi, e.material.density);
            let kga = s.kappa * e.material.shear_modulus() * s.area;
            let ei = e.material.youngs_modulus * s.second_moment;
            let (mut mt, mut mr, mut k) = (Matrix4::zeros(), Matrix4::zeros(), Matrix4::zeros());
            for (x, wq) in gx.iter().zip(gw) {
                let xi = 0.5 * (x + 1.0);
                let jw = 0.5 * wq * l;
                let (w, dw, b, db) = shapes(xi, l, p);
                for i in 0..4 {
                    for j in 0..4 {
                        mt[(i, j)] += jw * rho * s.area * w[i] * w[j];
                        mr[(i, j)] += jw * rho * s.second_moment * b[i] * b[j];
                        k[(i, j)] += jw * (ei * db[i] * db[j] + kga * (dw[i] - b[i]) * (dw[j] - b[j]));
                    }
                }
            }
            let close = |a: &Matrix4, b: &Matrix4, what: &str| {
                assert!((a - b).abs().max() < 1e-11 * b.abs().max(), "{what} (Phi = {p}):\n{a}\nvs\n{b}");
            };
            close(&planar_translational_mass(&e), &mt, "translational mass");
            close(&planar_rotary(&e, rho * s.second_moment), &mr, "rotary mass");
            close(&planar_stiffness(&e), &k, "stiffness");
        }
    }
}
