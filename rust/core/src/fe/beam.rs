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

use crate::model::{Element, LayerSection, Span};

// The section geometry is the model's (its validation and warnings use it).
pub(crate) use crate::model::section::annulus;
pub use crate::model::section::{
    hutchinson_shear_coefficient, kappa, layer_section, section, shear_coefficient, Section,
};

/// 8 x 8 element matrix.
pub type Matrix8 = SMatrix<f64, 8, 8>;
type Matrix4 = SMatrix<f64, 4, 4>;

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
    uniform_stiffness(e.length, s.phi, e.material.youngs_modulus * s.second_moment)
}

/// Planar stiffness of a uniform element of length `l`, shear parameter `ph`, bending stiffness
/// `ei` (N m^2).
fn uniform_stiffness(l: f64, ph: f64, ei: f64) -> Matrix4 {
    let c = ei / ((1.0 + ph) * l.powi(3));
    let (a, b) = ((4.0 + ph) * l * l, (2.0 - ph) * l * l);
    c * Matrix4::new(
        12.0,
        6.0 * l,
        -12.0,
        6.0 * l, //
        6.0 * l,
        a,
        -6.0 * l,
        b, //
        -12.0,
        -6.0 * l,
        12.0,
        -6.0 * l, //
        6.0 * l,
        b,
        -6.0 * l,
        a,
    )
}

fn planar_translational_mass(e: &Element) -> Matrix4 {
    let s = section(e);
    uniform_translational_mass(e.length, s.phi, e.material.density * s.area)
}

/// Planar consistent translational mass of a uniform element, mass per length `rho_a` (kg/m).
fn uniform_translational_mass(l: f64, p: f64, rho_a: f64) -> Matrix4 {
    let c = rho_a * l / (840.0 * (1.0 + p) * (1.0 + p));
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
    uniform_rotary(e.length, section(e).phi, j)
}

fn uniform_rotary(l: f64, p: f64, j: f64) -> Matrix4 {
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

/// Interdependent interpolation of the planar Timoshenko element (Przemieniecki 1968; Friswell
/// et al. 2010, sec. 5.4.3) at `xi` in [0, 1]: deflection w, its slope dw/dz, section rotation b
/// and db/dz for the DOFs [w1, b1, w2, b2] of an element of length `l` and shear parameter `p`.
pub(crate) fn shapes(xi: f64, l: f64, p: f64) -> ([f64; 4], [f64; 4], [f64; 4], [f64; 4]) {
    let c = 1.0 / (1.0 + p);
    let (x2, x3) = (xi * xi, xi * xi * xi);
    let w = [
        c * (1.0 - 3.0 * x2 + 2.0 * x3 + p * (1.0 - xi)),
        c * l * (xi - 2.0 * x2 + x3 + 0.5 * p * (xi - x2)),
        c * (3.0 * x2 - 2.0 * x3 + p * xi),
        c * l * (-x2 + x3 + 0.5 * p * (x2 - xi)),
    ];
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
    let db = [
        c * 6.0 * (2.0 * xi - 1.0) / (l * l),
        c * (-4.0 + 6.0 * xi - p) / l,
        c * 6.0 * (1.0 - 2.0 * xi) / (l * l),
        c * (-2.0 + 6.0 * xi + p) / l,
    ];
    (w, dw, b, db)
}

/// 6-point Gauss-Legendre rule on [0, 1] (exact to degree 11).
const GAUSS6: [(f64, f64); 6] = [
    (0.033_765_242_898_423_99, 0.085_662_246_189_585_17),
    (0.169_395_306_766_867_74, 0.180_380_786_524_069_3),
    (0.380_690_406_958_401_56, 0.233_956_967_286_345_53),
    (0.619_309_593_041_598_4, 0.233_956_967_286_345_53),
    (0.830_604_693_233_132_3, 0.180_380_786_524_069_3),
    (0.966_234_757_101_576, 0.085_662_246_189_585_17),
];

/// Planar matrices of one layer: translational mass, rotary mass (from rho I), stiffness.
struct Planar {
    mt: Matrix4,
    mr: Matrix4,
    k: Matrix4,
}

/// The planar matrices of a layer with shear parameter `phi`. Uniform layers use the closed
/// forms; conical layers (linearly varying diameters, the element of Genta and Gugliotta 1988)
/// integrate the energy with the exact section A(z), I(z) and the uniform element's
/// interpolation with the mid-section Phi: M_t = int rho A w w, M_r = int rho I b b,
/// K = int E I b' b' + kappa G A (w' - b)^2. The integrands are polynomials of degree <= 10,
/// so 6 Gauss points integrate them exactly.
fn planar_layer(layer: &LayerSection, l: f64, phi: f64, kappa: f64) -> Planar {
    if layer.is_uniform() {
        let m = &layer.material;
        let (a, i) = annulus(layer.outer.0, layer.inner.0);
        return Planar {
            mt: uniform_translational_mass(l, phi, m.density * a),
            mr: uniform_rotary(l, phi, m.density * i),
            k: uniform_stiffness(l, phi, m.youngs_modulus * i),
        };
    }
    planar_quadrature(layer, l, phi, kappa)
}

fn planar_quadrature(layer: &LayerSection, l: f64, phi: f64, kappa: f64) -> Planar {
    let m = &layer.material;
    let kg = kappa * m.shear_modulus();
    let (mut mt, mut mr, mut k) = (Matrix4::zeros(), Matrix4::zeros(), Matrix4::zeros());
    for (xi, wq) in GAUSS6 {
        let d_o = layer.outer.0 + (layer.outer.1 - layer.outer.0) * xi;
        let d_i = layer.inner.0 + (layer.inner.1 - layer.inner.0) * xi;
        let (a, i) = annulus(d_o, d_i);
        let jw = wq * l;
        let (w, dw, b, db) = shapes(xi, l, phi);
        for r in 0..4 {
            for c in 0..4 {
                mt[(r, c)] += jw * m.density * a * w[r] * w[c];
                mr[(r, c)] += jw * m.density * i * b[r] * b[c];
                k[(r, c)] += jw
                    * (m.youngs_modulus * i * db[r] * db[c]
                        + kg * a * (dw[r] - b[r]) * (dw[c] - b[c]));
            }
        }
    }
    // exact symmetry (the sums above are symmetric up to rounding of the products)
    let sym = |x: Matrix4| (x + x.transpose()) * 0.5;
    Planar {
        mt: sym(mt),
        mr: sym(mr),
        k: sym(k),
    }
}

/// Mass (kg), stiffness and speed-independent gyroscopic matrices of one element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpanMatrices {
    pub m: Matrix8,
    pub g: Matrix8,
    pub k: Matrix8,
}

/// The matrices of a span: the sum of its layers' matrices (as ROSS adds elements stacked on
/// one span). Each layer that carries stiffness uses its own shear parameter Phi (its section,
/// material and shear coefficient); a mass-only layer adds no stiffness and uses the Phi of the
/// span's first layer, whose deformation it follows. Without shear deformation Phi = 0; without
/// rotary inertia the rotary mass is left out; without gyroscopics G = 0.
pub fn span_matrices(span: &Span) -> SpanMatrices {
    let l = span.length;
    let o = span.options;
    let phi0 = layer_section(&span.layers[0], l, o.shear_deformation).phi;
    let mut out = SpanMatrices {
        m: Matrix8::zeros(),
        g: Matrix8::zeros(),
        k: Matrix8::zeros(),
    };
    for layer in &span.layers {
        let s = layer_section(layer, l, o.shear_deformation);
        let phi = if layer.mass_only { phi0 } else { s.phi };
        let p = planar_layer(layer, l, phi, s.kappa);
        out.m += both_planes(&p.mt);
        if o.rotary_inertia {
            out.m += both_planes(&p.mr);
        }
        if o.gyroscopic {
            out.g += gyroscopic_from(&(p.mr * 2.0));
        }
        if !layer.mass_only {
            out.k += both_planes(&p.k);
        }
    }
    out
}

/// Mass of a span, kg: rho times the volume of every layer (frustums for conical layers).
pub fn span_mass(span: &Span) -> f64 {
    let frustum = |a: f64, b: f64| std::f64::consts::PI * (a * a + a * b + b * b) / 12.0;
    span.layers
        .iter()
        .map(|y| {
            y.material.density
                * span.length
                * (frustum(y.outer.0, y.outer.1) - frustum(y.inner.0, y.inner.1))
        })
        .sum()
}

/// Polar inertia of a span about the spin axis, kg m^2 (rigid body).
pub fn span_polar_inertia(span: &Span) -> f64 {
    // int rho 2 I dz with I from linearly varying diameters: 5-point Gauss is exact (degree 4)
    span.layers
        .iter()
        .map(|y| {
            GAUSS6
                .iter()
                .map(|&(xi, w)| {
                    let d_o = y.outer.0 + (y.outer.1 - y.outer.0) * xi;
                    let d_i = y.inner.0 + (y.inner.1 - y.inner.0) * xi;
                    w * 2.0 * y.material.density * annulus(d_o, d_i).1 * span.length
                })
                .sum::<f64>()
        })
        .sum()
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
    both_planes(&planar_rotary(
        e,
        e.material.density * section(e).second_moment,
    ))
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
    gyroscopic_from(&planar_rotary(
        e,
        2.0 * e.material.density * section(e).second_moment,
    ))
}

/// The gyroscopic matrix from the planar rotary matrix `r` of the polar inertia per length.
fn gyroscopic_from(r: &Matrix4) -> Matrix8 {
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
    use crate::model::{ElementOptions, Material, ShearCoefficient};

    use crate::fe::tests::steel;

    fn elem(l: f64, d_o: f64, d_i: f64) -> Element {
        Element {
            length: l,
            outer_diameter: d_o,
            inner_diameter: d_i,
            material: steel(),
        }
    }

    fn rel_asym(a: &Matrix8, skew: bool) -> f64 {
        let b = if skew {
            a + a.transpose()
        } else {
            a - a.transpose()
        };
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
            assert!(
                m.cholesky().is_some(),
                "element mass must be positive definite"
            );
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

    /// The closed-form planar matrices equal the energy integrals of the interpolation:
    /// M_t = int rho A w w, M_r = int rho I b b, K = int E I b' b' + kappa G A (w' - b)^2.
    #[test]
    fn planar_matrices_match_shape_function_integrals() {
        // 5-point Gauss-Legendre on [0, 1]: exact for the degree-6 integrands.
        let gx = [
            0.0,
            -0.538_469_310_105_683,
            0.538_469_310_105_683,
            -0.906_179_845_938_664,
            0.906_179_845_938_664,
        ];
        let gw = [
            0.568_888_888_888_889,
            0.478_628_670_499_366,
            0.478_628_670_499_366,
            0.236_926_885_056_189,
            0.236_926_885_056_189,
        ];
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
                        k[(i, j)] +=
                            jw * (ei * db[i] * db[j] + kga * (dw[i] - b[i]) * (dw[j] - b[j]));
                    }
                }
            }
            let close = |a: &Matrix4, b: &Matrix4, what: &str| {
                assert!(
                    (a - b).abs().max() < 1e-11 * b.abs().max(),
                    "{what} (Phi = {p}):\n{a}\nvs\n{b}"
                );
            };
            close(&planar_translational_mass(&e), &mt, "translational mass");
            close(
                &planar_rotary(&e, rho * s.second_moment),
                &mr,
                "rotary mass",
            );
            close(&planar_stiffness(&e), &k, "stiffness");
        }
    }

    fn span(layers: Vec<LayerSection>, l: f64, options: ElementOptions) -> Span {
        Span {
            length: l,
            layers,
            options,
        }
    }

    fn rel_diff(a: &Matrix8, b: &Matrix8) -> f64 {
        (a - b).abs().max() / b.abs().max().max(1e-300)
    }

    #[test]
    fn hutchinson_coefficient_limits() {
        for nu in [0.0, 0.25, 0.3, 0.45] {
            let solid = 6.0 * (1.0 + nu) * (1.0 + nu) / (7.0 + 12.0 * nu + 4.0 * nu * nu);
            assert!((hutchinson_shear_coefficient(nu, 0.0) - solid).abs() < 1e-15);
            // thin-walled tube: (1 + nu) / (2 + nu)
            assert!(
                (hutchinson_shear_coefficient(nu, 1.0) - (1.0 + nu) / (2.0 + nu)).abs() < 1e-14
            );
            assert_eq!(
                kappa(ShearCoefficient::Cowper, nu, 0.4),
                shear_coefficient(nu, 0.4)
            );
            assert_eq!(kappa(ShearCoefficient::Value(0.7), nu, 0.4), 0.7);
        }
        // at nu = 0.3 the solid circle: Hutchinson 0.9252, Cowper 0.8864
        assert!((hutchinson_shear_coefficient(0.3, 0.0) - 0.925_182_481_751_824_8).abs() < 1e-12);
    }

    #[test]
    fn gauss_rule_is_exact_to_degree_11() {
        for p in 0..=11 {
            let q: f64 = GAUSS6.iter().map(|(x, w)| w * x.powi(p)).sum();
            assert!((q - 1.0 / (p as f64 + 1.0)).abs() < 1e-15, "x^{p}: {q}");
        }
    }

    /// The quadrature of the energy (used for conical layers) reproduces the closed forms on a
    /// uniform layer, with and without shear.
    #[test]
    fn quadrature_matches_closed_forms_on_uniform_layers() {
        for (d_o, d_i, l) in [(0.05, 0.0, 0.1), (0.08, 0.03, 0.02)] {
            let layer = LayerSection::uniform(d_o, d_i, steel());
            for shear in [true, false] {
                let sec = layer_section(&layer, l, shear);
                let q = planar_quadrature(&layer, l, sec.phi, sec.kappa);
                let c = planar_layer(&layer, l, sec.phi, sec.kappa);
                for (a, b, what) in [(q.mt, c.mt, "M_t"), (q.mr, c.mr, "M_r"), (q.k, c.k, "K")] {
                    assert!(
                        (a - b).abs().max() < 1e-12 * b.abs().max(),
                        "{what} shear {shear}:\n{a}\nvs\n{b}"
                    );
                }
            }
        }
    }

    /// A uniform span with the default options is the element of the closed forms.
    #[test]
    fn default_span_is_the_timoshenko_element() {
        let e = elem(0.07, 0.06, 0.02);
        let sp = span(
            vec![LayerSection::uniform(0.06, 0.02, steel())],
            0.07,
            ElementOptions::default(),
        );
        let m = span_matrices(&sp);
        // equal to rounding (the optimizer may contract the products differently)
        for (a, b, what) in [
            (m.k, stiffness(&e), "K"),
            (m.m, mass(&e), "M"),
            (m.g, gyroscopic(&e), "G"),
        ] {
            assert!(
                (a - b).abs().max() <= 1e-14 * b.abs().max(),
                "{what}:\n{a}\nvs\n{b}"
            );
        }
        assert!((span_mass(&sp) - element_mass(&e)).abs() < 1e-14 * element_mass(&e));
    }

    /// Options: no shear is Phi = 0, no rotary inertia leaves the translational mass, no
    /// gyroscopics G = 0.
    #[test]
    fn element_options() {
        let (l, d) = (0.05, 0.06);
        let layer = LayerSection::uniform(d, 0.0, steel());
        let full = span_matrices(&span(vec![layer], l, ElementOptions::default()));
        let eb = span_matrices(&span(
            vec![layer],
            l,
            ElementOptions {
                shear_deformation: false,
                rotary_inertia: false,
                gyroscopic: false,
            },
        ));
        let ei = steel().youngs_modulus * std::f64::consts::PI * d.powi(4) / 64.0;
        assert!((eb.k[(0, 0)] - 12.0 * ei / l.powi(3)).abs() < 1e-12 * eb.k[(0, 0)]);
        assert!(
            eb.k[(0, 0)] > full.k[(0, 0)] * 1.01,
            "shear softens the element"
        );
        assert_eq!(eb.g, Matrix8::zeros());
        // Euler-Bernoulli consistent mass: rho A l / 420 (156, 22 l, 54, -13 l, 4 l^2, ...)
        let rho_a = steel().density * std::f64::consts::PI * d * d / 4.0;
        let c = rho_a * l / 420.0;
        for (i, j, v) in [
            (0, 0, 156.0),
            (0, 3, 22.0 * l),
            (0, 4, 54.0),
            (0, 7, -13.0 * l),
            (3, 3, 4.0 * l * l),
            (3, 7, -3.0 * l * l),
        ] {
            assert!(
                (eb.m[(i, j)] - c * v).abs() < 1e-12 * c * 156.0,
                "M[{i},{j}] = {} vs {}",
                eb.m[(i, j)],
                c * v
            );
        }
        let no_rotary = span_matrices(&span(
            vec![layer],
            l,
            ElementOptions {
                rotary_inertia: false,
                ..Default::default()
            },
        ));
        let e = elem(l, d, 0.0);
        assert!(rel_diff(&no_rotary.m, &translational_mass(&e)) < 1e-15);
        assert_eq!(no_rotary.g, full.g);
    }

    /// With shear off, a solid section split into a core and a tube stacked on it (two layers)
    /// is the solid section: E I, rho A and rho I add up.
    #[test]
    fn split_section_without_shear_is_the_solid_section() {
        let (l, d, di) = (0.08, 0.07, 0.04);
        let o = ElementOptions {
            shear_deformation: false,
            ..Default::default()
        };
        let solid = span_matrices(&span(vec![LayerSection::uniform(d, 0.0, steel())], l, o));
        let split = span_matrices(&span(
            vec![
                LayerSection::uniform(di, 0.0, steel()),
                LayerSection::uniform(d, di, steel()),
            ],
            l,
            o,
        ));
        assert!(
            rel_diff(&split.k, &solid.k) < 1e-14
                && rel_diff(&split.m, &solid.m) < 1e-14
                && rel_diff(&split.g, &solid.g) < 1e-14
        );
        // with shear each layer has its own Phi (as ROSS's stacked elements): stiffer than the
        // solid section, whose Phi is that of the whole
        let split_t = span_matrices(&span(
            vec![
                LayerSection::uniform(di, 0.0, steel()),
                LayerSection::uniform(d, di, steel()),
            ],
            l,
            ElementOptions::default(),
        ));
        let solid_t = span_matrices(&span(
            vec![LayerSection::uniform(d, 0.0, steel())],
            l,
            ElementOptions::default(),
        ));
        assert!(rel_diff(&split_t.k, &solid_t.k) > 1e-4);
    }

    /// A mass-only layer of the element's own geometry and f times its density multiplies M by
    /// 1 + f and leaves K alone.
    #[test]
    fn mass_only_layer_scales_the_mass_only() {
        let (l, d, f) = (0.03, 0.05, 0.6);
        let base = LayerSection::uniform(d, 0.0, steel());
        let heavy = LayerSection {
            mass_only: true,
            material: Material {
                density: f * steel().density,
                ..steel()
            },
            ..base
        };
        let one = span_matrices(&span(vec![base], l, ElementOptions::default()));
        let two = span_matrices(&span(vec![base, heavy], l, ElementOptions::default()));
        assert_eq!(two.k, one.k);
        assert!(rel_diff(&two.m, &(one.m * (1.0 + f))) < 1e-14);
        assert!(rel_diff(&two.g, &(one.g * (1.0 + f))) < 1e-14);
    }

    /// A conical element: symmetric, K annihilates the rigid motions, M gives the exact mass
    /// and rotary inertia of the frustum, G the polar inertia.
    #[test]
    fn conical_element_rigid_body_properties() {
        let layer = LayerSection {
            outer: (0.08, 0.05),
            inner: (0.02, 0.03),
            ..LayerSection::uniform(0.08, 0.02, steel())
        };
        let l = 0.12;
        let sp = span(vec![layer], l, ElementOptions::default());
        let e = span_matrices(&sp);
        assert!(
            rel_asym(&e.k, false) < 1e-14
                && rel_asym(&e.m, false) < 1e-14
                && rel_asym(&e.g, true) < 1e-14
        );
        assert!(e.m.cholesky().is_some());
        let mut r = SVector::<f64, 8>::zeros();
        r[3] = 1.0;
        r[4] = l;
        r[7] = 1.0;
        let scale = e.k.abs().max();
        for v in [rigid_translation(false), rigid_translation(true), r] {
            assert!((e.k * v).abs().max() < 1e-11 * scale * v.abs().max());
        }
        // exact integrals by a fine midpoint rule of the frustum
        let (n, rho) = (20000, steel().density);
        let (mut mass, mut inertia, mut polar) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let xi = (k as f64 + 0.5) / n as f64;
            let d_o = 0.08 - 0.03 * xi;
            let d_i = 0.02 + 0.01 * xi;
            let a = std::f64::consts::PI * (d_o * d_o - d_i * d_i) / 4.0;
            let i = std::f64::consts::PI * (d_o.powi(4) - d_i.powi(4)) / 64.0;
            let (z, dz) = (xi * l, l / n as f64);
            mass += rho * a * dz;
            inertia += (rho * a * z * z + rho * i) * dz;
            polar += 2.0 * rho * i * dz;
        }
        let t = rigid_translation(false);
        assert!(((t.transpose() * e.m * t)[0] - mass).abs() < 1e-8 * mass);
        assert!((span_mass(&sp) - mass).abs() < 1e-8 * mass);
        assert!(((r.transpose() * e.m * r)[0] - inertia).abs() < 1e-8 * inertia);
        assert!((span_polar_inertia(&sp) - polar).abs() < 1e-8 * polar);
        let mut a = SVector::<f64, 8>::zeros();
        a[2] = -1.0;
        a[5] = l;
        a[6] = -1.0;
        assert!((-(a.transpose() * e.g * r)[0] - polar).abs() < 1e-8 * polar);
    }
}
