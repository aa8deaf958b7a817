use super::shaft::element_list;
use super::*;

const STEEL_JSON: &str = r#"{"density": 7800, "youngs_modulus": 2e11, "poisson_ratio": 0.3}"#;

pub(crate) fn json(shafts: &str, rest: &str) -> String {
    format!(r#"{{"shafts": [{shafts}]{rest}}}"#)
}

pub(crate) fn shaft(n: usize) -> String {
    format!(
        r#"{{"element_lengths": [{}], "outer_diameters": 0.05, "material": {STEEL_JSON}}}"#,
        vec!["0.1"; n].join(", ")
    )
}

pub(crate) fn err(s: &str) -> (String, String) {
    match RotorSpec::from_json(s) {
        Err(Error::InvalidModel { field, reason, .. }) => (field, reason),
        other => panic!("expected a model error, got {other:?}"),
    }
}

pub(crate) fn short(node: usize) -> String {
    format!(
        r#"{{"kind": "short", "node": {node}, "radius": 0.01, "length": 0.01, "clearance": 1e-4, "viscosity": 0.1}}"#
    )
}

/// The model of the one shaft `shaft` (JSON).
fn one_shaft(shaft: &str) -> RotorSpec {
    RotorSpec::from_json(&json(shaft, "")).unwrap()
}

#[test]
fn user_format_with_per_element_lists() {
    let spec = one_shaft(&format!(
        r#"{{"element_lengths": [0.1, 0.2], "outer_diameters": [0.05, 0.06], "inner_diameters": 0.01, "material": [{STEEL_JSON}, {STEEL_JSON}]}}"#
    ));
    let e = spec.shafts[0].elements();
    assert_eq!(e.len(), 2);
    assert_eq!(
        (e[1].length, e[1].outer_diameter, e[1].inner_diameter),
        (0.2, 0.06, 0.01)
    );
    assert_eq!(spec.shafts[0].length(), 0.1 + 0.2);
}

#[test]
fn older_element_list_form_still_reads() {
    let spec = one_shaft(&format!(
        r#"{{"elements": [{{"length": 0.2, "outer_diameter": 0.02, "material": {STEEL_JSON}}}]}}"#
    ));
    assert_eq!(spec.shafts[0].elements()[0].inner_diameter, 0.0);
    assert_eq!(spec.shafts[0].element_lengths, vec![0.2]);
}

#[test]
fn unknown_fields_and_types_name_their_path() {
    for (rest, path, why) in [
        (
            r#", "disks": [{"node": 1, "mass": 1.0, "masss": 2.0}]"#,
            "disks[0].masss",
            "unknown field `masss`",
        ),
        (
            r#", "bearings": [{"kind": "tilting", "node": 0}]"#,
            "bearings[0].kind",
            "unknown variant `tilting`",
        ),
    ] {
        let (field, reason) = err(&json(&shaft(2), rest));
        assert_eq!(field, path);
        assert!(reason.contains(why), "{reason}");
    }
    let s = json(
        r#"{"element_lengths": [0.1, "a"], "outer_diameters": 0.05, "material": {"density": 1}}"#,
        "",
    );
    assert_eq!(err(&s).0, "shafts[0].element_lengths[1]");
    let s = json(&shaft(2), r#", "disks": [{"node": 1.5, "mass": 1.0}]"#);
    assert_eq!(err(&s).0, "disks[0].node");
}

#[test]
fn ranges_and_cross_field_rules() {
    let cases: Vec<(String, &str)> = vec![
        (
            json(&shaft(2).replace("0.05", "-0.05"), ""),
            "shafts[0].outer_diameters",
        ),
        (
            json(
                &shaft(2).replace("\"outer_diameters\": 0.05", "\"outer_diameters\": [0.05]"),
                "",
            ),
            "shafts[0].outer_diameters",
        ),
        (
            json(
                &shaft(2).replace(
                    "\"outer_diameters\": 0.05",
                    "\"outer_diameters\": 0.05, \"inner_diameters\": [0.0, 0.05]",
                ),
                "",
            ),
            "shafts[0].inner_diameters[1]",
        ),
        (
            json(&shaft(2).replace("0.3}", "0.5}"), ""),
            "shafts[0].material.poisson_ratio",
        ),
        (
            json(&format!("{}, {}", shaft(1), shaft(1)), ""),
            "couplings",
        ),
        (
            json(&shaft(2), r#", "disks": [{"node": 3, "mass": 1.0}]"#),
            "disks[0].node",
        ),
        (
            json(
                &shaft(2),
                &format!(r#", "bearings": [{}, {}]"#, short(1), short(1)),
            ),
            "bearings[1].node",
        ),
        (
            json(
                &format!("{}, {}", shaft(1), shaft(1)),
                &format!(
                    r#", "couplings": [{{}}], "bearings": [{}, {}]"#,
                    short(1),
                    short(2)
                ),
            ),
            "bearings[1].node",
        ),
        (
            json(
                &shaft(2),
                &format!(r#", "bearings": [{}]"#, short(0).replace("1e-4", "0.02")),
            ),
            "bearings[0].clearance",
        ),
        (json(&shaft(2), r#", "damping_beta": -1"#), "damping_beta"),
        (
            json(
                &shaft(2),
                r#", "bearings": [{"kind": "mr", "node": 0, "radius": 0.03, "length": 0.02, "clearance": 1e-5, "viscosity": 0.1, "yield_law": "saturating"}]"#,
            ),
            "bearings[0].yield_saturation",
        ),
        (
            json(
                &shaft(2),
                r#", "bearings": [{"kind": "mr", "node": 0, "radius": 0.03, "length": 0.02, "clearance": 1e-5, "viscosity": 0.1, "yield_law": "power", "yield_exponent": 0}]"#,
            ),
            "bearings[0].yield_exponent",
        ),
        (
            json(
                &shaft(2),
                r#", "bearings": [{"kind": "mr", "node": 0, "radius": 0.03, "length": 0.02, "clearance": 1e-5, "viscosity": 0.1, "plastic_viscosity_ratio": 1}]"#,
            ),
            "bearings[0].plastic_viscosity_ratio",
        ),
        (
            json(&shaft(2).replace("0.05", "1e-100"), ""),
            "shafts[0].element 0",
        ),
        (
            json(&shaft(2).replace("7800", "1e-200"), ""),
            "shafts[0].element 0",
        ),
    ];
    for (s, want) in cases {
        let (field, reason) = err(&s);
        assert_eq!(field, want, "{reason}");
    }
    // linear bearings may share a node with anything
    let s = json(
        &shaft(2),
        &format!(
            r#", "bearings": [{}, {{"kind": "linear", "node": 1, "kxx": 1e6}}]"#,
            short(1)
        ),
    );
    RotorSpec::from_json(&s).unwrap();
}

fn finite(node: usize, extra: &str) -> String {
    format!(
        r#"{{"kind": "finite", "node": {node}, "radius": 0.0115, "length": 0.014, "clearance": 4.2e-4, "viscosity": 0.2{extra}}}"#
    )
}

#[test]
fn finite_bearing_reads_validates_and_round_trips() {
    let s = json(
        &shaft(2),
        &format!(
            r#", "bearings": [{}]"#,
            finite(
                0,
                r#", "cavitation": "gumbel", "n_theta": 48, "table": "off""#
            )
        ),
    );
    let spec = RotorSpec::from_json(&s).unwrap();
    let BearingSpec::Finite(b) = &spec.bearings[0] else {
        panic!("{:?}", spec.bearings[0])
    };
    assert_eq!(
        (b.n_theta, b.n_z, b.cavitation, b.table),
        (
            48,
            24,
            super::finite::Cavitation::Gumbel,
            super::finite::TableChoice::Off
        )
    );
    assert_eq!(
        (spec.bearings[0].kind(), spec.bearings[0].clearance()),
        ("finite", Some(4.2e-4))
    );
    assert!(spec.bearings[0].is_nonlinear());
    let back = RotorSpec::from_json(&serde_json::to_string(&spec).unwrap()).unwrap();
    assert_eq!(back, spec);
    // L/D = 1.5 is no reason for a warning with the finite film
    let long = json(
        &shaft(2),
        &format!(
            r#", "bearings": [{}]"#,
            finite(0, "").replace("0.014", "0.0345")
        ),
    );
    assert!(RotorSpec::from_json(&long).unwrap().warnings().is_empty());
    // the default table is "auto", and a table of sizes reads as one
    let t = json(
        &shaft(2),
        &format!(
            r#", "bearings": [{}]"#,
            finite(0, r#", "table": {"angle_points": 32}"#)
        ),
    );
    let BearingSpec::Finite(b) = &RotorSpec::from_json(&t).unwrap().bearings[0] else {
        panic!()
    };
    assert_eq!(
        b.table_spec()
            .map(|t| (t.angle_points, t.eccentricity_points)),
        Some((32, 56))
    );
    // (field, a word of the reason); serde reports the errors of a tagged variant's fields at
    // the bearing (its content is buffered), with the field named in the reason
    let cases = [
        (
            finite(0, r#", "n_theta": 8"#),
            "bearings[0].n_theta",
            "16..=2048",
        ),
        (finite(0, r#", "n_z": 7"#), "bearings[0].n_z", "even"),
        (
            finite(0, "").replace("4.2e-4", "0.02"),
            "bearings[0].clearance",
            "radius",
        ),
        (
            finite(0, r#", "cavitation": "swift""#),
            "bearings[0]",
            "`swift`",
        ),
        (finite(0, r#", "table": "on""#), "bearings[0]", "\"on\""),
        (
            finite(0, r#", "table": {"points": 3}"#),
            "bearings[0]",
            "`points`",
        ),
        (
            finite(0, r#", "table": {"angle_points": 3}"#),
            "bearings[0].table.angle_points",
            "8..=1024",
        ),
        (
            finite(
                0,
                r#", "grooves": [{"angle": 0, "width": 0.3, "depth": 1}]"#,
            ),
            "bearings[0]",
            "`depth`",
        ),
        (
            finite(
                0,
                r#", "mr": {"current": 1, "turns": 570, "plastic_viscosity_ratio": 20, "yield_coefficient": 1e-10, "permeability": 0}, "table": {}"#,
            ),
            "bearings[0].table",
            "Newtonian",
        ),
        (
            finite(
                0,
                r#", "mr": {"current": 1, "turns": 570, "plastic_viscosity_ratio": 0.5, "permeability": 0}"#,
            ),
            "bearings[0].mr.plastic_viscosity_ratio",
            "> 1",
        ),
        (
            finite(0, r#", "viscositty": 1"#),
            "bearings[0]",
            "`viscositty`",
        ),
    ];
    for (b, want, why) in cases {
        let (field, reason) = err(&json(&shaft(2), &format!(r#", "bearings": [{b}]"#)));
        assert!(
            field == want && reason.contains(why),
            "{want}: {field}: {reason}"
        );
    }
    // two nonlinear bearings on one node, whatever their kinds
    let (field, _) = err(&json(
        &shaft(2),
        &format!(r#", "bearings": [{}, {}]"#, short(1), finite(1, "")),
    ));
    assert_eq!(field, "bearings[1].node");
}

#[test]
fn nan_in_a_list_is_reported_with_its_path_and_value() {
    let mut spec = RotorSpec::from_json(&json(&shaft(3), "")).unwrap();
    spec.shafts[0].element_lengths[0] = f64::NAN;
    assert_eq!(
        spec.validate().unwrap_err().to_string(),
        "shafts[0].element_lengths[0] = nan: must be finite and > 0"
    );
}

#[test]
fn topology_numbers_nodes_and_shares_flange_dofs() {
    let s = json(
        &format!("{}, {}", shaft(3), shaft(2)),
        r#", "couplings": [{}]"#,
    );
    let t = RotorSpec::from_json(&s).unwrap().topology();
    assert_eq!(t.node_dof, vec![0, 4, 8, 12, 12, 16, 20]);
    assert_eq!(t.n_dof, 24);
    assert_eq!(t.shaft_first_nodes, vec![0, 4]);
    let want = [0.0, 0.1, 0.2, 0.3, 0.3, 0.4, 0.5];
    assert!(
        t.positions
            .iter()
            .zip(want)
            .all(|(a, b)| (a - b).abs() < 1e-15),
        "{:?}",
        t.positions
    );
    assert_eq!(t.dof(6, 3), Some(23));
    assert_eq!(t.dof(7, 0), None);
    assert_eq!(t.dof(0, 4), None);
}

fn steel_shaft_warnings(density: f64, modulus: f64, d: f64, l: f64) -> Vec<Warning> {
    let m = Material {
        density,
        youngs_modulus: modulus,
        poisson_ratio: 0.3,
    };
    Shaft::from_elements(&[Element {
        length: l,
        outer_diameter: d,
        inner_diameter: 0.0,
        material: m,
    }])
    .warnings("shafts[0].")
}

#[test]
fn plausibility_thresholds() {
    // steel, aluminium, a polymer tube and tungsten are plausible
    assert!(steel_shaft_warnings(7800.0, 206.7e9, 0.05, 0.1).is_empty());
    assert!(steel_shaft_warnings(2700.0, 70e9, 0.05, 0.1).is_empty());
    assert!(steel_shaft_warnings(19300.0, 400e9, 0.05, 0.1).is_empty());
    let tube = Material {
        density: 1200.0,
        youngs_modulus: 3e9,
        poisson_ratio: 0.35,
    };
    let e = Element {
        length: 0.1,
        outer_diameter: 0.05,
        inner_diameter: 0.04,
        material: tube,
    };
    assert!(Shaft::from_elements(&[e]).warnings("").is_empty());
    // E in GPa, density in g/cm^3, a shaft in mm
    let w = steel_shaft_warnings(7800.0, 206.7, 0.05, 0.1);
    assert_eq!(w.len(), 1);
    assert!(
        w[0].message.contains("E I") && w[0].message.contains("in Pa?"),
        "{}",
        w[0]
    );
    let w = steel_shaft_warnings(7.8, 206.7e9, 0.05, 0.1);
    assert!(
        w.len() == 1 && w[0].message.contains("mass per length"),
        "{w:?}"
    );
    let w = steel_shaft_warnings(7800.0, 206.7e9, 50.0, 100.0);
    assert!(w.len() == 1 && w[0].message.contains("mm?"), "{w:?}");
    assert_eq!(w[0].field, "shafts[0]");
    // a modulus in GPa on many elements: one warning naming them
    let gpa = Material {
        density: 7800.0,
        youngs_modulus: 206.7,
        poisson_ratio: 0.3,
    };
    let el = |d: f64| Element {
        length: 0.1,
        outer_diameter: d,
        inner_diameter: 0.0,
        material: gpa,
    };
    let steel = Element {
        material: Material {
            youngs_modulus: 206.7e9,
            ..gpa
        },
        ..el(0.05)
    };
    let w = Shaft::from_elements(&[el(0.05), el(0.05), el(0.04), steel, el(0.05)]).warnings("");
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].message
            .starts_with("elements 0-2, 4 (figures of the first): E I = "),
        "{}",
        w[0].message
    );
    assert_eq!(element_list(&[3]), "element 3");
}

#[test]
fn rotor_warnings_length_ratio_and_coupling_offset() {
    let s = json(
        &format!("{}, {}", shaft(2), shaft(2)),
        &format!(
            r#", "couplings": [{{"radial_offset": 2e-4}}], "bearings": [{}, {}]"#,
            short(0),
            short(5).replace("\"length\": 0.01", "\"length\": 0.03")
        ),
    );
    let spec = RotorSpec::from_json(&s).unwrap();
    let w = spec.warnings();
    assert_eq!(w.len(), 2, "{w:?}");
    assert_eq!(w[0].field, "bearings[1]");
    assert!(w[0].message.contains("L/D = 1.5"), "{}", w[0]);
    assert_eq!(w[1].field, "couplings[0].radial_offset");
    assert_eq!(spec.component_warnings().len(), 1);
    // equal bearings share one warning, listing them
    let long = |n: usize| short(n).replace("\"length\": 0.01", "\"length\": 0.03");
    let rotor = |b: [String; 3]| {
        RotorSpec::from_json(&json(
            &shaft(4),
            &format!(r#", "bearings": [{}]"#, b.join(", ")),
        ))
        .unwrap()
        .warnings()
    };
    let w = rotor([long(0), long(2), long(4)]);
    assert!(
        w.len() == 1 && w[0].field == "bearings[0-2]" && w[0].message.contains("L/D = 1.5"),
        "{w:?}"
    );
    let w = rotor([long(0), short(2), long(4)]);
    assert!(w.len() == 1 && w[0].field == "bearings[0, 2]", "{w:?}");
    assert_eq!(index_ranges(&[0, 1, 2, 4, 6, 7]), "0-2, 4, 6, 7");
}
