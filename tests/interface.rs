//! The variable declarations are the single source of truth: the committed
//! modelDescription.xml, the README's variable table, docs/model.md's summary and the
//! parameter defaults must agree with them.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmi2_slave::{docs, model_description};
use fmi_core::variables::{Causality, Kind, ModelInfo, Variable};
use fmi_core::{Experiment, Interface, LogCategory, LogSink, Model};
use friction_wedge::fmu::{vr, FrictionWedge, INFO, VARIABLES};
use friction_wedge::model::Parameters;

fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn committed_model_description_is_the_generated_one() {
    let committed = std::fs::read_to_string(root().join("modelDescription/modelDescription.xml"))
        .unwrap_or_default();
    let generated = model_description::xml(&INFO);
    assert!(
        committed == generated,
        "modelDescription/modelDescription.xml differs from the variables of src/fmu/variables.rs: \
         run `cargo run --release -p fmu-build` and commit the result"
    );
}

#[test]
fn committed_fmi3_model_description_is_the_generated_one() {
    let committed = std::fs::read_to_string(root().join("modelDescription/fmi3/FrictionWedge.xml"))
        .unwrap_or_default();
    fmi3_slave::model_description::check(&INFO).unwrap();
    let generated = fmi3_slave::model_description::xml(&INFO);
    assert!(
        committed == generated,
        "modelDescription/fmi3/FrictionWedge.xml differs from the variables of \
         src/fmu/variables.rs: run `cargo run --release -p fmu-build` and commit the result"
    );
    let token = format!(r#"instantiationToken="{}""#, model_description::guid(&INFO));
    assert!(generated.contains(&token), "the token is the FMI 2.0 GUID");
    for e in [
        "ExcitationSource",
        "Method",
        "StickRule",
        "ContactLossAction",
    ] {
        assert!(
            generated.contains(&format!(r#"<EnumerationType name="{e}">"#)),
            "{e}"
        );
    }
}

#[test]
fn value_references_are_sorted_and_unique_and_names_unique() {
    for w in VARIABLES.windows(2) {
        assert!(
            w[0].value_reference < w[1].value_reference,
            "{} / {}",
            w[0].name,
            w[1].name
        );
    }
    let mut names: Vec<_> = VARIABLES.iter().map(|v| v.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), VARIABLES.len());
}

#[test]
fn parameter_start_values_are_the_model_defaults() {
    let p = Parameters::default();
    let expected = [
        ("wedge_mass", p.wedge_mass),
        ("bolster_mass", p.bolster_mass),
        ("wedge_spring_stiffness", p.wedge_spring_stiffness),
        ("bolster_spring_stiffness", p.bolster_spring_stiffness),
        ("wedge_angle", p.wedge_angle),
        ("side_frame_angle", p.side_frame_angle),
        (
            "friction_coefficient_wedge_side_frame",
            p.friction_coefficient_wedge_side_frame,
        ),
        (
            "friction_coefficient_wedge_bolster",
            p.friction_coefficient_wedge_bolster,
        ),
        ("wedge_spring_offset", p.wedge_spring_offset),
        ("bolster_spring_offset", p.bolster_spring_offset),
        ("gravity", p.gravity),
    ];
    for (name, value) in expected {
        let v = INFO
            .by_name(name)
            .unwrap_or_else(|| panic!("{name} missing"));
        assert_eq!(v.kind, Kind::Float64(Some(value)), "{name}");
        assert_eq!(v.causality, Causality::Parameter, "{name}");
    }
    // Table 1 in degrees.
    assert_eq!(p.wedge_angle, 37.5_f64.to_radians());
    assert_eq!(p.side_frame_angle, 4.0_f64.to_radians());
}

#[test]
fn declarations_agree_with_a_new_model() {
    fmi_core::variables::check_declarations::<FrictionWedge>().unwrap();
}

#[test]
fn choices_are_refused_with_their_codes() {
    let mut m = FrictionWedge::new(Interface::CoSimulation);
    m.set_int32(vr::solver_method, 5).unwrap();
    assert_eq!(m.get_int32(vr::solver_method).unwrap(), 5);
    let e = m
        .initialize(&Experiment::starting_at(0.0), &Silent)
        .unwrap_err();
    assert_eq!(
        e,
        "solver_method = 5 is invalid: valid is 0 (exact) or 1 (paper RK4)"
    );
    let mut m = FrictionWedge::new(Interface::CoSimulation);
    m.set_int32(vr::contact_loss_action, 3).unwrap();
    assert_eq!(
        m.initialize(&Experiment::starting_at(0.0), &Silent)
            .unwrap_err(),
        "contact_loss_action = 3 is invalid: valid is 0 (continue and warn), 1 (discard) or 2 \
         (continue, log, return fmi2OK)"
    );
}

/// A log sink that drops everything.
struct Silent;

impl LogSink for Silent {
    fn enabled(&self, _: LogCategory) -> bool {
        false
    }
    fn log(&self, _: LogCategory, _: &str) {}
}

#[test]
fn the_contract_names_of_the_fmu_issue_exist() {
    for name in [
        "wedge_mass",
        "bolster_mass",
        "wedge_spring_stiffness",
        "bolster_spring_stiffness",
        "wedge_angle",
        "side_frame_angle",
        "friction_coefficient_wedge_side_frame",
        "friction_coefficient_wedge_bolster",
        "wedge_spring_offset",
        "bolster_spring_offset",
        "gravity",
        "initial_bolster_displacement",
        "initial_bolster_velocity",
        "excitation_amplitude",
        "excitation_frequency",
        "excitation_source",
        "side_frame_displacement",
        "side_frame_velocity",
        "side_frame_acceleration",
        "bolster_external_force",
        "bolster_displacement",
        "bolster_velocity",
        "bolster_acceleration",
        "excitation_displacement",
        "force_on_side_frame",
        "friction_energy",
        "sticking",
        "stick_count",
        "sliding_direction",
        "contact_lost",
    ] {
        assert!(
            INFO.by_name(name).is_some(),
            "contract variable {name} is missing"
        );
    }
}

#[test]
fn readme_variable_table_is_the_generated_one() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap_or_default();
    let table = docs::variable_table(&INFO);
    assert!(
        docs::splice(&readme, "variables:FrictionWedge", &table).as_ref() == Ok(&readme),
        "README.md's FrictionWedge variable table differs from src/fmu/variables.rs: run \
         `cargo run --release -p fmu-build` and commit the result"
    );
}

/// docs/model.md §8 summarizes the variables by value-reference range: every variable falls
/// in a range, and every range holds a variable.
#[test]
fn model_doc_ranges_cover_the_variables() {
    let doc = std::fs::read_to_string(root().join("docs/model.md")).unwrap_or_default();
    let section = doc
        .split("\n## 8. ")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("docs/model.md has a §8");
    let ranges: Vec<(u32, u32)> = section
        .lines()
        .filter_map(|l| {
            let cell = l.strip_prefix("| ")?.split(" |").next()?;
            let (lo, hi) = cell.split_once('–')?;
            Some((lo.parse().ok()?, hi.parse().ok()?))
        })
        .collect();
    assert!(
        !ranges.is_empty(),
        "no value-reference ranges in docs/model.md §8"
    );
    for v in VARIABLES.iter() {
        let r = v.value_reference;
        assert!(
            ranges.iter().any(|&(lo, hi)| (lo..=hi).contains(&r)),
            "docs/model.md §8 has no range for {} (vr {r})",
            v.name
        );
    }
    for (lo, hi) in ranges {
        assert!(
            VARIABLES
                .iter()
                .any(|v| (lo..=hi).contains(&v.value_reference)),
            "docs/model.md §8: no variable in {lo}–{hi}"
        );
    }
}

/// A change of the variable table.
type Edit = dyn Fn(&mut Vec<Variable>);

/// `INFO` with its variable table changed by `edit` (a leaked copy: the table is `'static`).
fn with_variables(edit: &Edit) -> ModelInfo {
    let mut vars = VARIABLES.to_vec();
    edit(&mut vars);
    let mut other = INFO;
    other.variables = Box::leak(vars.into_boxed_slice());
    other
}

#[test]
fn guid_changes_with_the_version_and_with_the_variable_table() {
    let g = model_description::guid(&INFO);
    assert!(
        g.starts_with('{') && g.ends_with('}') && g.len() == 38,
        "{g}"
    );
    // An unchanged copy of the table gives the same GUID (the GUID is a function of it).
    assert_eq!(model_description::guid(&with_variables(&|_| {})), g);
    let mut other = INFO;
    other.version = "0.0.0-other";
    assert_ne!(model_description::guid(&other), g, "version");
    fn input(v: &&mut Variable) -> bool {
        v.name == "bolster_external_force"
    }
    let edits: [(&str, &Edit); 5] = [
        ("a renamed input", &|vars| {
            vars.iter_mut().find(input).unwrap().name = "bolster_external_load";
        }),
        ("an input turned into a parameter", &|vars| {
            vars.iter_mut().find(input).unwrap().causality = Causality::Parameter;
        }),
        ("a changed value reference", &|vars| {
            vars.last_mut().unwrap().value_reference += 1;
        }),
        ("a changed start value", &|vars| {
            let v = vars.iter_mut().find(|v| v.name == "wedge_mass").unwrap();
            v.kind = Kind::Float64(Some(0.18));
        }),
        ("a removed variable", &|vars| {
            vars.pop();
        }),
    ];
    for (what, edit) in edits {
        assert_ne!(
            model_description::guid(&with_variables(edit)),
            g,
            "GUID unchanged after {what}"
        );
    }
}

/// The `[dependencies]` section of a manifest, as `name = …` lines.
fn dependencies(manifest: &str) -> Vec<String> {
    let text = std::fs::read_to_string(root().join(manifest)).unwrap();
    let mut in_deps = false;
    let mut names = Vec::new();
    for line in text.lines().map(str::trim) {
        if line.starts_with('[') {
            in_deps = line == "[dependencies]";
        } else if in_deps && !line.starts_with('#') {
            if let Some((name, _)) = line.split_once('=') {
                names.push(name.trim().to_string());
            }
        }
    }
    names
}

#[test]
fn the_models_and_their_contract_know_no_fmi_version() {
    // The physics crates build on fmi_core; only the front ends and the cdylibs name an FMI
    // version (fmi-sys, fmi2_slave, fmi2_link).
    let version_bound = ["fmi-sys", "fmi_sys", "fmi2_slave", "fmi2_link", "fmi"];
    for manifest in [
        "Cargo.toml",
        "crates/vehicle/Cargo.toml",
        "crates/fmi-core/Cargo.toml",
    ] {
        let deps = dependencies(manifest);
        assert!(!deps.is_empty(), "{manifest}: no [dependencies] found");
        for d in &deps {
            assert!(
                !version_bound.contains(&d.as_str()),
                "{manifest} depends on {d}, which is bound to an FMI version"
            );
        }
    }
    assert!(dependencies("crates/fmi2-slave/Cargo.toml").contains(&"fmi_core".to_string()));
}
