//! The schema that every face reads (`Section::FIELDS`) against the structs it describes:
//! the same field names as serde writes, in the same order, docs taken from the source.

use quadgait_core::schema::{FieldType, Section};
use quadgait_core::{Body, Control, Cpg, Energy, Gait, Switching};

fn all() -> Vec<(&'static str, &'static [quadgait_core::schema::Field])> {
    vec![
        (Body::KEY, Body::FIELDS),
        (Control::KEY, Control::FIELDS),
        (Cpg::KEY, Cpg::FIELDS),
        (Energy::KEY, Energy::FIELDS),
        (Switching::KEY, Switching::FIELDS),
    ]
}

#[test]
fn every_field_has_its_doc_comment() {
    for (key, fields) in all() {
        for f in fields {
            let doc: Vec<_> = f.doc_lines().collect();
            assert!(!doc.is_empty(), "{key}.{} has no doc", f.name);
            assert!(
                f.doc.contains("Default"),
                "{key}.{}: the doc must state the default: {:?}",
                f.name,
                f.doc
            );
        }
    }
    // Spot checks against this file's own reading of params.rs.
    let mass = &Body::FIELDS[0];
    assert_eq!(mass.name, "mass");
    assert_eq!(mass.ty, FieldType::Float);
    assert_eq!(
        mass.doc_lines().next(),
        Some("Trunk mass m, kg, in [1e-3, 1e6]. Default 500.")
    );
    // A doc of several source lines keeps them all.
    let inertia = &Body::FIELDS[1];
    assert_eq!(inertia.doc_lines().count(), 2);
    assert_eq!(Body::DOC.trim(), "The trunk and the leg attachment points.");
    assert_eq!(Gait::FIELDS.len(), 2);
    assert_eq!(Gait::FIELDS[0].ty, FieldType::Text);
}

#[test]
fn field_names_are_unique_across_sections() {
    // `Params(mass=400)` in Python finds the section from the name alone.
    let mut names: Vec<&str> = all()
        .iter()
        .flat_map(|(_, f)| f.iter().map(|f| f.name))
        .collect();
    let n = names.len();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), n);
}

#[test]
fn types_are_those_of_the_structs() {
    let ty = |fields: &[quadgait_core::schema::Field], name: &str| {
        fields.iter().find(|f| f.name == name).unwrap().ty
    };
    assert_eq!(ty(Body::FIELDS, "hip_offset"), FieldType::PerLeg);
    assert_eq!(ty(Body::FIELDS, "friction"), FieldType::OptionalFloat);
    assert_eq!(ty(Control::FIELDS, "ankle_torque"), FieldType::Bool);
    assert!(matches!(
        ty(Switching::FIELDS, "speed_source"),
        FieldType::Choice(&["measured", "commanded"])
    ));
}

#[cfg(feature = "serde")]
mod with_serde {
    use super::*;

    fn keys<T: serde::Serialize>(v: &T) -> Vec<String> {
        match serde_json::to_value(v).unwrap() {
            serde_json::Value::Object(m) => m.keys().cloned().collect(),
            other => panic!("not a table: {other}"),
        }
    }

    #[test]
    fn fields_are_the_serialized_keys_in_order() {
        // serde_json's map sorts its keys, so compare as sets (the Python tests check the
        // order of `to_dict()` against the attributes).
        // The optional fields set, so that they serialize.
        let body = Body {
            friction: Some(0.8),
            foot_length: Some(0.15),
            ..Body::default()
        };
        let mut want = keys(&body);
        let mut got: Vec<String> = Body::FIELDS.iter().map(|f| f.name.to_string()).collect();
        want.sort();
        got.sort();
        assert_eq!(got, want);
        for (k, f, v) in [
            ("control", Control::FIELDS, keys(&Control::default())),
            ("cpg", Cpg::FIELDS, keys(&Cpg::default())),
            ("energy", Energy::FIELDS, keys(&Energy::default())),
            ("switching", Switching::FIELDS, keys(&Switching::default())),
            ("gaits", Gait::FIELDS, keys(&Gait::new("walk", 0.75))),
        ] {
            let mut got: Vec<String> = f.iter().map(|f| f.name.to_string()).collect();
            let mut want = v;
            got.sort();
            want.sort();
            assert_eq!(got, want, "{k}");
        }
    }

    #[test]
    fn choices_are_the_serialized_names() {
        use quadgait_core::SpeedSource;
        let FieldType::Choice(names) = <SpeedSource as quadgait_core::schema::SchemaType>::TYPE
        else {
            panic!("speed_source is a choice")
        };
        let ser: Vec<String> = [SpeedSource::Measured, SpeedSource::Commanded]
            .iter()
            .map(|s| {
                serde_json::to_value(s)
                    .unwrap()
                    .as_str()
                    .unwrap()
                    .to_string()
            })
            .collect();
        assert_eq!(ser, names.to_vec());
    }
}
