//! The committed modelDescription files and README tables of the vehicle FMUs are generated
//! from their variable declarations; they must not drift. Run `scripts/build-fmu` to
//! regenerate them.

use std::path::PathBuf;

use fmi2_slave::{docs, model_description};
use fmi_core::variables::ModelInfo;
use vehicle::car_body_fmu::CarBodyFmu;
use vehicle::track_fmu::TrackFmu;

fn committed(name: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../modelDescription")
        .join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| format!("cannot read {}: {e}", p.display()))
}

fn check(info: &ModelInfo, file: &str) {
    assert!(
        committed(file) == model_description::xml(info),
        "modelDescription/{file} differs from the {} variable table: run scripts/build-fmu",
        info.model_identifier
    );
    let mut vrs: Vec<u32> = info.variables.iter().map(|v| v.value_reference).collect();
    let n = vrs.len();
    vrs.dedup();
    assert_eq!(vrs.len(), n, "duplicate value references");
    assert!(info
        .variables
        .windows(2)
        .all(|w| w[0].value_reference < w[1].value_reference));
    for v in info.variables {
        if let Some(u) = v.unit {
            assert!(
                info.units.iter().any(|x| x.name == u),
                "{}: unit {u} undefined",
                v.name
            );
        }
    }
}

/// README.md's table of the variables of `info`, generated from the declarations.
fn check_readme(info: &ModelInfo) {
    let readme =
        std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../README.md"))
            .unwrap_or_default();
    let id = format!("variables:{}", info.model_identifier);
    let table = docs::variable_table(info);
    assert!(
        docs::splice(&readme, &id, &table).as_ref() == Ok(&readme),
        "README.md's {} variable table differs from its declarations: run scripts/build-fmu",
        info.model_identifier
    );
}

#[test]
fn readme_variable_tables_are_the_generated_ones() {
    check_readme(&vehicle::car_body_fmu::INFO);
    check_readme(&vehicle::track_fmu::INFO);
}

#[test]
fn car_body_model_description_is_generated() {
    check(&vehicle::car_body_fmu::INFO, "CarBody.xml");
}

#[test]
fn track_model_description_is_generated() {
    check(&vehicle::track_fmu::INFO, "TrackIrregularity.xml");
}

#[test]
fn declarations_agree_with_a_new_model() {
    use fmi_core::variables::check_declarations;
    assert_eq!(check_declarations::<CarBodyFmu>(), Ok(()));
    assert_eq!(check_declarations::<TrackFmu>(), Ok(()));
}
