//! Assembly of element options, layers, conical elements, point masses, supports and
//! speed-dependent bearings, against closed forms.

use crate::linalg::SparseMatrix;
use faer::Mat;
use nalgebra::{DMatrix, SymmetricEigen};

use super::assemble::{assemble, Assembled};
use crate::analysis::equilibrium::{static_equilibrium, EquilibriumOptions};
use crate::model::{
    BearingSpec, Disk, Element, Layer, LinearBearing, Material, PerElement, PointMass, RotorSpec,
    Shaft, Support, TabulatedBearingSpec,
};
use crate::reference::STEEL;

/// The steel of the paper's rotors (also for the element and assembly tests of `fe`).
pub(super) fn steel() -> Material {
    STEEL
}

fn uniform(n: usize, length: f64, d: f64) -> Shaft {
    let e = Element {
        length: length / n as f64,
        outer_diameter: d,
        inner_diameter: 0.0,
        material: steel(),
    };
    Shaft::from_elements(&vec![e; n])
}

fn one_shaft(s: Shaft) -> RotorSpec {
    RotorSpec {
        shafts: vec![s],
        ..Default::default()
    }
}

/// A linear isotropic bearing of stiffness `k` at `node`.
pub(super) fn lin(node: usize, k: f64) -> BearingSpec {
    BearingSpec::Linear(LinearBearing {
        node,
        kxx: k,
        kyy: k,
        ..Default::default()
    })
}

fn dense(a: &SparseMatrix) -> DMatrix<f64> {
    DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a.get(i, j))
}

/// Sorted natural frequencies (rad/s) of K v = w^2 M v on the DOFs `keep` (M, K symmetric).
pub(super) fn frequencies(m: &DMatrix<f64>, k: &DMatrix<f64>, keep: &[usize]) -> Vec<f64> {
    let n = keep.len();
    let m = DMatrix::from_fn(n, n, |i, j| m[(keep[i], keep[j])]);
    let k = DMatrix::from_fn(n, n, |i, j| k[(keep[i], keep[j])]);
    let l = m.cholesky().expect("M positive definite").l();
    let li = l.solve_lower_triangular(&DMatrix::identity(n, n)).unwrap();
    let s = &li * k * li.transpose();
    let s = (&s + s.transpose()) * 0.5;
    let mut w: Vec<f64> = SymmetricEigen::new(s)
        .eigenvalues
        .iter()
        .map(|x| x.max(0.0).sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

/// Frequencies of a pinned-pinned shaft (x and y fixed at both ends), each distinct once.
fn pinned_pinned(spec: &RotorSpec) -> Vec<f64> {
    let a = assemble(spec).unwrap();
    let last = a.n_nodes() - 1;
    let fixed = [a.dof(0, 0), a.dof(0, 1), a.dof(last, 0), a.dof(last, 1)];
    let keep: Vec<usize> = (0..a.n_dof).filter(|i| !fixed.contains(i)).collect();
    let w = frequencies(&dense(&a.m), &dense(&a.k), &keep);
    w.chunks(2).map(|p| p[0]).collect()
}

/// Shear off and rotary inertia off: the Euler-Bernoulli frequencies (n pi / L)^2 sqrt(EI / rho A),
/// to the accuracy of the mesh (converging at order h^4); with rotary inertia the Rayleigh beam,
/// w^2 = EI a^4 / (rho A + rho I a^2).
#[test]
fn euler_bernoulli_and_rayleigh_pinned_pinned_closed_forms() {
    let (length, d) = (1.0, 0.08);
    let (area, inertia) = (
        std::f64::consts::PI * d * d / 4.0,
        std::f64::consts::PI * d.powi(4) / 64.0,
    );
    let (rho, e) = (steel().density, steel().youngs_modulus);
    let mut errors = vec![];
    for n_el in [10, 20, 40] {
        let mut s = uniform(n_el, length, d);
        s.shear_deformation = PerElement::One(false);
        s.rotary_inertia = PerElement::One(false);
        let w = pinned_pinned(&one_shaft(s.clone()));
        let err: Vec<f64> = (1..=4)
            .map(|n| {
                let a = n as f64 * std::f64::consts::PI / length;
                let exact = a * a * (e * inertia / (rho * area)).sqrt();
                (w[n - 1] - exact) / exact
            })
            .collect();
        errors.push(err[3].abs());
        // cubic Hermite elements with the consistent mass: w_h / w - 1 ~ (a h)^4 / 1440 (an upper
        // bound, Rayleigh-Ritz)
        let h = length / n_el as f64;
        let asymptotic = |n: usize| (n as f64 * std::f64::consts::PI / length * h).powi(4) / 1440.0;
        for (n, x) in (1..=4).zip(&err) {
            assert!(
                *x > 0.0 && (x / asymptotic(n) - 1.0).abs() < 0.1,
                "{n_el} elements, mode {n}: {err:?}"
            );
        }
        s.rotary_inertia = PerElement::One(true);
        let w = pinned_pinned(&one_shaft(s));
        for n in 1..=4 {
            let a = n as f64 * std::f64::consts::PI / length;
            let exact = (e * inertia * a.powi(4) / (rho * area + rho * inertia * a * a)).sqrt();
            let rel = w[n - 1] / exact - 1.0;
            assert!(
                rel > 0.0 && rel < 1.2 * asymptotic(n),
                "Rayleigh mode {n}: {} vs {exact}",
                w[n - 1]
            );
        }
    }
    // h^4 convergence of the cubic element: the error drops about 16 times per halving
    assert!(
        errors[0] / errors[1] > 12.0 && errors[1] / errors[2] > 12.0,
        "{errors:?}"
    );
}

/// A conical element agrees with a fine stepped discretization of the same cone. Without shear
/// (Euler-Bernoulli) it converges at the cubic element's fourth order and beats the stepped
/// model of as many elements (up to 40 times; numpy reference of the same cone: 1.3e-4,
/// 5.7e-4, 2.0e-3 on 8 elements); with shear on this stubby cone (Phi ~ 2 on 8 elements) its
/// constant-Phi interpolation (Genta and Gugliotta's, as ROSS's) converges at about second
/// order.
#[test]
fn conical_elements_converge_to_the_fine_stepped_cone() {
    let (length, d0, d1) = (0.8, 0.09, 0.04);
    let shaft = |n: usize, shear: bool| {
        let mut s = uniform(n, length, d0);
        s.shear_deformation = PerElement::One(shear);
        s.rotary_inertia = PerElement::One(shear);
        s
    };
    let stepped = |n: usize, shear: bool| {
        let mut s = shaft(n, shear);
        s.outer_diameters = PerElement::Each(
            (0..n)
                .map(|k| d0 + (d1 - d0) * (k as f64 + 0.5) / n as f64)
                .collect(),
        );
        pinned_pinned(&one_shaft(s))
    };
    let conical = |n: usize, shear: bool| {
        let mut s = shaft(n, shear);
        s.outer_diameters = PerElement::Each(
            (0..n)
                .map(|k| d0 + (d1 - d0) * k as f64 / n as f64)
                .collect(),
        );
        s.outer_diameters_right = Some(PerElement::Each(
            (0..n)
                .map(|k| d0 + (d1 - d0) * (k + 1) as f64 / n as f64)
                .collect(),
        ));
        pinned_pinned(&one_shaft(s))
    };
    for shear in [false, true] {
        // the stepped model converges at order h^2: Richardson extrapolation of 60 and 120 steps
        let (s60, s120) = (stepped(60, shear), stepped(120, shear));
        let reference: Vec<f64> = s60
            .iter()
            .zip(&s120)
            .map(|(a, b)| (4.0 * b - a) / 3.0)
            .collect();
        let (c8, s8, c32) = (conical(8, shear), stepped(8, shear), conical(32, shear));
        for mode in 0..3 {
            let r = reference[mode];
            let (ec8, es8, ec32) = (
                (c8[mode] - r).abs() / r,
                (s8[mode] - r).abs() / r,
                (c32[mode] - r).abs() / r,
            );
            eprintln!("cone (shear {shear}) mode {}: conical 8 {ec8:.2e}, stepped 8 {es8:.2e}, conical 32 {ec32:.2e}", mode + 1);
            if shear {
                assert!(
                    ec32 < ec8 / 5.0 && ec32 < 1e-3,
                    "mode {}: {ec32:e} (8 elements {ec8:e})",
                    mode + 1
                );
            } else {
                assert!(
                    ec8 < es8 && ec8 < 3e-3,
                    "mode {}: conical {ec8:e} vs stepped {es8:e}",
                    mode + 1
                );
                assert!(ec32 < 1e-5, "mode {}: {ec32:e}", mode + 1);
            }
        }
    }
}

/// A mass-only layer (same section, density f rho): K unchanged, static deflection unchanged,
/// every frequency divided by sqrt(1 + f).
#[test]
fn mass_only_sleeve_scales_the_frequencies() {
    let f = 0.5;
    let base = uniform(12, 1.2, 0.06);
    let mut sleeved = base.clone();
    sleeved.layers.push(Layer {
        elements: crate::model::Indices((0..12).collect()),
        outer_diameter: 0.06,
        inner_diameter: 0.0,
        outer_diameter_right: None,
        inner_diameter_right: None,
        material: Material {
            density: f * 7800.0,
            ..steel()
        },
        mass_only: true,
        shear_coefficient: None,
    });
    let (a, b) = (one_shaft(base), one_shaft(sleeved));
    let (wa, wb) = (pinned_pinned(&a), pinned_pinned(&b));
    for (x, y) in wa.iter().zip(&wb).take(6) {
        assert!((y * (1.0 + f).sqrt() - x).abs() < 1e-9 * x, "{y} vs {x}");
    }
    let (ka, kb) = (assemble(&a).unwrap().k, assemble(&b).unwrap().k);
    assert_eq!(dense(&ka), dense(&kb));
    assert!(
        (assemble(&b).unwrap().total_mass() - (1.0 + f) * assemble(&a).unwrap().total_mass()).abs()
            < 1e-12 * 10.0
    );
}

/// A rigid rotor (mass m1, diametral inertia J about its centre) on two bearings k1 at +-L/2,
/// each on a pedestal (mass m2, stiffness k2 to ground): the bounce and the rocking motions are
/// two-mass systems with closed-form frequencies.
#[test]
fn rigid_rotor_on_pedestals_two_mass_closed_form() {
    let (length, d) = (0.4, 0.1);
    // stiff enough that the shaft's flexibility (k1 / (48 E I / L^3) ~ 3e-7) is below the
    // tolerance, soft enough that the rounding of K (eps E I / (l^3 m_rot)) stays below it too
    let rigid = Material {
        youngs_modulus: 206.7e13,
        ..steel()
    };
    let n = 4;
    let mut s = uniform(n, length, d);
    s.material = PerElement::One(rigid);
    let (k1, k2, m2, md, jd) = (2e6, 5e6, 15.0, 30.0, 0.4);
    let spec = RotorSpec {
        shafts: vec![s],
        disks: vec![Disk {
            node: n / 2,
            mass: md,
            diametral_inertia: jd,
            polar_inertia: 0.0,
            unbalance: 0.0,
            unbalance_phase: 0.0,
        }],
        supports: vec![
            Support {
                mass: m2,
                kxx: k2,
                kyy: k2,
                ..Default::default()
            };
            2
        ],
        bearings: vec![
            BearingSpec::Linear(LinearBearing {
                node: 0,
                support: Some(0),
                kxx: k1,
                kyy: k1,
                ..Default::default()
            }),
            BearingSpec::Linear(LinearBearing {
                node: n,
                support: Some(1),
                kxx: k1,
                kyy: k1,
                ..Default::default()
            }),
        ],
        ..Default::default()
    };
    let a = assemble(&spec).unwrap();
    assert_eq!(a.n_dof, 4 * (n + 1) + 4);
    let t = spec.topology();
    assert_eq!(t.support_dof, vec![4 * (n + 1), 4 * (n + 1) + 2]);
    let w = frequencies(
        &dense(&a.m),
        &dense(&a.k),
        &(0..a.n_dof).collect::<Vec<_>>(),
    );
    // rigid rotor: mass and inertia about the centre
    let area = std::f64::consts::PI * d * d / 4.0;
    let i_s = std::f64::consts::PI * d.powi(4) / 64.0;
    let m1 = 7800.0 * area * length + md;
    let j = 7800.0 * area * length.powi(3) / 12.0 + 7800.0 * i_s * length + jd;
    // 2-DOF roots of det(K - w^2 M) for [[a, -b], [-b, c]] stiffness, masses (p, q)
    let roots = |p: f64, q: f64, ka: f64, kb: f64, kc: f64| {
        let (b2, b1, b0) = (p * q, -(ka * q + kc * p), ka * kc - kb * kb);
        let disc = (b1 * b1 - 4.0 * b2 * b0).sqrt();
        [
            ((-b1 - disc) / (2.0 * b2)).sqrt(),
            ((-b1 + disc) / (2.0 * b2)).sqrt(),
        ]
    };
    // bounce: rotor x with 2 k1 to the pedestals, pedestals (2 m2 together) with 2 k2 to ground
    let bounce = roots(m1, 2.0 * m2, 2.0 * k1, 2.0 * k1, 2.0 * (k1 + k2));
    // rocking: rotor angle th (bearing motion +-L/2 th), pedestals +-p
    let h = length / 2.0;
    let rock = roots(j, 2.0 * m2, 2.0 * k1 * h * h, 2.0 * k1 * h, 2.0 * (k1 + k2));
    let mut want: Vec<f64> = bounce.iter().chain(rock.iter()).copied().collect();
    want.sort_by(f64::total_cmp);
    // the four lowest (each twice: x and y) are the rigid-rotor motions
    let got: Vec<f64> = w.chunks(2).take(4).map(|p| p[0]).collect();
    for (g, e) in got.iter().zip(&want) {
        assert!((g - e).abs() < 2e-6 * e, "{got:?} vs {want:?}");
    }
}

/// Gravity acts on the supports and point masses; bearing mass coefficients add inertia but no
/// weight; support and linked-bearing coefficients follow [a -a; -a a].
#[test]
fn supports_point_masses_and_mass_coefficients_in_the_matrices() {
    let mut spec = one_shaft(uniform(4, 0.4, 0.05));
    spec.gravity = 9.81;
    spec.point_masses = vec![PointMass {
        node: 2,
        mass: 3.0,
        mass_y: Some(4.0),
        diametral_inertia: 0.01,
    }];
    spec.supports = vec![Support {
        mass: 10.0,
        mass_y: Some(12.0),
        kxx: 1e7,
        kxy: 1e5,
        kyx: -2e5,
        kyy: 2e7,
        cxx: 50.0,
        cyy: 60.0,
        ..Default::default()
    }];
    spec.bearings = vec![
        BearingSpec::Linear(LinearBearing {
            node: 0,
            support: Some(0),
            kxx: 1e6,
            kxy: 3e5,
            kyy: 2e6,
            cxx: 100.0,
            mxx: 0.5,
            myy: 0.7,
            mxy: 0.1,
            ..Default::default()
        }),
        lin(4, 1e6),
    ];
    let a = assemble(&spec).unwrap();
    let free = {
        let mut f = spec.clone();
        f.bearings.clear();
        f.supports[0] = Support {
            mass: 10.0,
            mass_y: Some(12.0),
            ..Default::default()
        };
        assemble(&f).unwrap()
    };
    let (j, s) = (a.dof(0, 0), a.support_dofs()[0].0);
    let dk = |r: usize, c: usize| a.k[(r, c)] - free.k[(r, c)];
    assert_eq!(
        [
            dk(j, j),
            dk(j, j + 1),
            dk(j, s),
            dk(j + 1, s),
            dk(s, j),
            dk(s, s)
        ],
        [1e6, 3e5, -1e6, 0.0, -1e6, 1e6 + 1e7]
    );
    assert_eq!(
        [dk(s, s + 1), dk(s + 1, s), dk(s + 1, j + 1)],
        [1e5 + 3e5, -2e5, -2e6]
    );
    let dm = |r: usize, c: usize| a.m[(r, c)] - free.m[(r, c)];
    assert!(
        (dm(j, j) - 0.5).abs() < 1e-15
            && (dm(j, s) + 0.5).abs() < 1e-15
            && (dm(s, s) - 0.5).abs() < 1e-15
    );
    assert!(
        (dm(j + 1, j + 1) - 0.7).abs() < 1e-15
            && (dm(j, j + 1) - 0.1).abs() < 1e-15
            && (dm(s, s + 1) - 0.1).abs() < 1e-15
    );
    // weight: shaft + point mass (y mass) + support (y mass), no bearing mass
    let weight: f64 = -a.gravity.iter().sum::<f64>();
    let shaft = 7800.0 * std::f64::consts::PI * 0.05 * 0.05 / 4.0 * 0.4;
    let want = 9.81 * (shaft + 4.0 + 12.0);
    // the rotational DOFs of the gravity vector sum moments: count only y DOFs
    let wy: f64 = -spec
        .topology()
        .y_dofs()
        .iter()
        .map(|&i| a.gravity[i])
        .sum::<f64>();
    assert!(
        (wy - want).abs() < 1e-10 * want,
        "{wy} vs {want} ({weight})"
    );
    assert_eq!(a.gravity[s], 0.0);
    assert!((a.gravity[s + 1] + 9.81 * 12.0).abs() < 1e-12);
    // the equilibrium carries the weight to ground through the support and the bearing at node 4
    let q = dense(&a.k)
        .lu()
        .solve(&nalgebra::DVector::from_vec(a.gravity.clone()))
        .unwrap();
    let support_reaction = -(spec.supports[0].kyx * q[s] + spec.supports[0].kyy * q[s + 1]);
    let bearing_reaction = -1e6 * q[a.dof(4, 1)];
    assert!((support_reaction + bearing_reaction - want).abs() < 1e-8 * want);
    assert!((a.total_mass() - (shaft + 3.0 + 10.0)).abs() < 1e-12);
}

fn tabulated(node: usize, support: Option<usize>) -> TabulatedBearingSpec {
    TabulatedBearingSpec {
        node,
        support,
        speeds: vec![0.0, 200.0, 500.0, 1000.0],
        kxx: PerElement::Each(vec![1e6, 1.5e6, 2.5e6, 4e6]),
        kxy: PerElement::Each(vec![0.0, 2e5, 6e5, 1.5e6]),
        kyx: PerElement::Each(vec![0.0, -2e5, -6e5, -1.5e6]),
        kyy: PerElement::Each(vec![1.2e6, 1.7e6, 2.8e6, 4.5e6]),
        cxx: PerElement::One(800.0),
        cxy: PerElement::One(0.0),
        cyx: PerElement::One(0.0),
        cyy: PerElement::One(900.0),
        mxx: 0.3,
        mxy: 0.0,
        myx: 0.0,
        myy: 0.3,
        interpolation: Default::default(),
        extrapolation: Default::default(),
    }
}

/// A tabulated bearing is a law of its own (mass coefficients in M); at each speed its K(W),
/// C(W) enter the linear matrices, on a support as [a -a; -a a].
#[test]
fn tabulated_bearings_enter_the_matrices_at_each_speed() {
    let mut spec = one_shaft(uniform(4, 0.4, 0.05));
    spec.supports = vec![Support {
        mass: 8.0,
        kxx: 3e7,
        kyy: 3e7,
        ..Default::default()
    }];
    spec.bearings = vec![
        BearingSpec::Tabulated(tabulated(0, None)),
        BearingSpec::Tabulated(tabulated(4, Some(0))),
    ];
    let a = assemble(&spec).unwrap();
    assert_eq!(a.bearings.len(), 2);
    let s = a.support_dofs()[0];
    assert_eq!(
        (a.bearings[1].support, a.bearings[0].support),
        (Some(s), None)
    );
    let law = crate::bearing::tabulated::TabulatedBearing::new(&tabulated(0, None)).unwrap();
    for w in [0.0, 350.0, 1000.0, 1300.0] {
        let (k, c) = a.matrices_at(w);
        let kw = law.coefficients(w);
        let (j0, j4) = (a.dof(0, 0), a.dof(4, 0));
        let close = |x: f64, y: f64| {
            assert!(
                (x - y).abs() <= 1e-12 * a.k[(j0, j0)].abs().max(y.abs()),
                "{x} vs {y}"
            )
        };
        close(k[(j0, j0)] - a.k[(j0, j0)], kw[0]);
        close(k[(j0 + 1, j0)] - a.k[(j0 + 1, j0)], kw[2]);
        close(c[(j0 + 1, j0 + 1)] - a.c[(j0 + 1, j0 + 1)], kw[7]);
        assert_eq!(
            [k[(j4, s.0)], k[(s.0, j4)], k[(j4, s.1)]],
            [-kw[0], -kw[0], -kw[1]]
        );
        close(k[(s.0, s.0)] - a.k[(s.0, s.0)], kw[0]);
    }
    assert!((a.m[(s.0, s.0)] - 8.3).abs() < 1e-12 && (a.m[(a.dof(4, 0), s.0)] + 0.3).abs() < 1e-15);
    // the static equilibrium linearizes them to exactly K(W), C(W)
    spec.gravity = 9.81;
    let a = assemble(&spec).unwrap();
    let eq = static_equilibrium(&a, 350.0, 0.0, None, &EquilibriumOptions::default()).unwrap();
    let kw = law.coefficients(350.0);
    for b in &eq.bearings {
        assert_eq!(b.k, [[kw[0], kw[1]], [kw[2], kw[3]]]);
        assert_eq!(b.c, [[kw[4], kw[5]], [kw[6], kw[7]]]);
    }
    assert_eq!(eq.bearings[1].support, Some(s));
    let (km, _) = a.matrices_at(350.0);
    let q = dense(&km)
        .lu()
        .solve(&nalgebra::DVector::from_vec(a.gravity.clone()))
        .unwrap();
    let err =
        eq.q.iter()
            .zip(q.iter())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
    assert!(err < 1e-9 * q.amax(), "{err:e}");
    assert!((eq.bearings[1].y - (q[a.dof(4, 1)] - q[s.1])).abs() < 1e-9 * q.amax());
}

/// A nonlinear law between a journal and a support: the relative displacement carries the
/// journal's weight, the support carries both weights on its ground spring.
#[test]
fn nonlinear_bearing_on_a_support_static_equilibrium() {
    use crate::fe::assemble::NonlinearBearing;
    use crate::integrate::testutil::{assembled, CubicBearing};
    let (k1, k3, k2, w, ws) = (2e6, 2e14, 5e6, 150.0, 80.0);
    let diag = |v: &[f64]| Mat::from_fn(v.len(), v.len(), |i, j| if i == j { v[i] } else { 0.0 });
    // node DOFs 0..4, support DOFs 4, 5
    let mut asm: Assembled = assembled(
        diag(&[1.0, 1.0, 1e-3, 1e-3, 5.0, 5.0]),
        Mat::zeros(6, 6),
        diag(&[0.0, 0.0, 10.0, 10.0, k2, k2]),
        Mat::zeros(6, 6),
    );
    asm.gravity[1] = -w;
    asm.gravity[5] = -ws;
    asm.bearings.push(NonlinearBearing {
        node: 0,
        dof_x: 0,
        dof_y: 1,
        support: Some((4, 5)),
        law: Box::new(CubicBearing::new(k1, k3, 0.0, 0.0, 1e-4)),
    });
    let eq = static_equilibrium(&asm, 100.0, 0.0, None, &EquilibriumOptions::default()).unwrap();
    let (p, qq) = (k1 / k3, -w / k3);
    let disc = (qq / 2.0).powi(2) + (p / 3.0).powi(3);
    let r = (-qq / 2.0 + disc.sqrt()).cbrt() + (-qq / 2.0 - disc.sqrt()).cbrt();
    let ys = -(w + ws) / k2;
    assert!(
        (eq.q[5] - ys).abs() < 1e-12 * ys.abs(),
        "{} vs {ys}",
        eq.q[5]
    );
    assert!(
        (eq.q[1] - (ys - r)).abs() < 1e-12 * r,
        "{} vs {}",
        eq.q[1],
        ys - r
    );
    let b = &eq.bearings[0];
    assert!((b.y + r).abs() < 1e-12 * r && (b.force[1] - w).abs() < 1e-9 * w);
    assert!((b.k[1][1] - (k1 + 3.0 * k3 * r * r)).abs() < 1e-9 * k1);
}

/// Validation of the new parts names the field.
#[test]
fn validation_of_supports_layers_and_tables() {
    let base = || {
        let mut s = one_shaft(uniform(3, 0.3, 0.05));
        s.supports = vec![Support {
            mass: 5.0,
            kxx: 1e6,
            kyy: 1e6,
            ..Default::default()
        }];
        s
    };
    let err = |s: &RotorSpec| match s.validate() {
        Err(crate::Error::InvalidModel { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    let mut s = base();
    s.bearings = vec![BearingSpec::Linear(LinearBearing {
        node: 0,
        support: Some(1),
        ..Default::default()
    })];
    assert_eq!(err(&s), "bearings[0].support");
    let mut s = base();
    s.supports[0].mass = 0.0;
    assert_eq!(err(&s), "supports[0].mass");
    let mut s = base();
    s.point_masses = vec![PointMass {
        node: 9,
        mass: 1.0,
        mass_y: None,
        diametral_inertia: 0.0,
    }];
    assert_eq!(err(&s), "point_masses[0].node");
    let mut s = base();
    let mut t = tabulated(1, None);
    t.speeds = vec![0.0, 100.0, 100.0, 200.0];
    s.bearings = vec![BearingSpec::Tabulated(t)];
    assert_eq!(err(&s), "bearings[0].speeds[2]");
    let mut t = tabulated(1, None);
    t.kyy = PerElement::Each(vec![1.0, 2.0]);
    s.bearings = vec![BearingSpec::Tabulated(t)];
    assert_eq!(err(&s), "bearings[0].kyy");
    s.bearings = vec![
        BearingSpec::Tabulated(tabulated(1, None)),
        BearingSpec::Tabulated(tabulated(1, None)),
    ];
    assert_eq!(err(&s), "bearings[1].node");
    let mut s = base();
    s.shafts[0].outer_diameters_right = Some(PerElement::Each(vec![0.05, 0.05]));
    assert_eq!(err(&s), "shafts[0].outer_diameters_right");
    let mut s = base();
    s.shafts[0].inner_diameters = PerElement::One(0.03);
    s.shafts[0].outer_diameters_right = Some(PerElement::Each(vec![0.05, 0.05, 0.02]));
    assert_eq!(err(&s), "shafts[0].inner_diameters");
    let mut s = base();
    s.shafts[0].shear_coefficient = PerElement::Each(vec![
        crate::model::ShearCoefficient::Value(0.8),
        crate::model::ShearCoefficient::Value(-1.0),
        Default::default(),
    ]);
    assert_eq!(err(&s), "shafts[0].shear_coefficient[1]");
    // a tabulated bearing on a support is a valid model
    let mut s = base();
    s.bearings = vec![BearingSpec::Tabulated(tabulated(1, Some(0)))];
    s.validate().unwrap();
}
