//! modelDescription.xml generated from a [`ModelInfo`].

use std::fmt::Write;

use fmi_core::variables::{BaseType, Causality, ModelInfo, Variable};

/// Log categories every FMU of this layer offers; `logEvents` is described by the model
/// ([`ModelInfo::events_description`]).
pub const LOG_CATEGORIES: [&str; 4] = ["logEvents", "logStatusWarning", "logStatusError", "logAll"];

fn category_description<'a>(m: &'a ModelInfo, name: &str) -> &'a str {
    match name {
        "logEvents" => m.events_description,
        "logStatusWarning" => "Warnings",
        "logStatusError" => "Errors",
        _ => "Everything",
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The FMI 2.0 element (and type) name of a base type: `Real`, `Integer` or `Boolean`.
pub const fn type_element(base: BaseType) -> &'static str {
    match base {
        BaseType::Float64 => "Real",
        BaseType::Int32 => "Integer",
        BaseType::Boolean => "Boolean",
    }
}

/// Shortest text that parses back to the same f64.
fn real(v: f64) -> String {
    format!("{v:?}")
}

/// The XML with the GUID left as a placeholder (its hash input).
pub fn xml_without_guid(m: &ModelInfo) -> String {
    render(m, "GUID")
}

/// The complete modelDescription.xml.
pub fn xml(m: &ModelInfo) -> String {
    render(m, &guid(m))
}

/// A GUID derived from every part of the interface (FNV-1a of the model description), so
/// that it changes whenever the interface does.
pub fn guid(m: &ModelInfo) -> String {
    let xml = xml_without_guid(m);
    let mut h1: u64 = 0xcbf2_9ce4_8422_2325;
    let mut h2: u64 = 0x8422_2325_cbf2_9ce4;
    for b in xml.bytes() {
        h1 = (h1 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        h2 = (h2 ^ u64::from(b))
            .wrapping_mul(0x0000_0100_0000_01b3)
            .rotate_left(7);
    }
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        h1 >> 32,
        (h1 >> 16) & 0xffff,
        h1 & 0xffff,
        h2 >> 48,
        h2 & 0xffff_ffff_ffff
    )
}

fn render(m: &ModelInfo, guid: &str) -> String {
    let mut x = String::new();
    let id = m.model_identifier;
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{id}" guid="{guid}" description="{}" version="{}" generationTool="{} (fmi2-slave, fmu-build)" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
        escape(m.description),
        m.version,
        escape(m.generation_tool)
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{id}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="{}" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        m.max_output_derivative_order
    );
    let _ = writeln!(x, "  <UnitDefinitions>");
    for u in m.units {
        let (kg, me, s) = u.base;
        let mut attrs = String::new();
        for (name, e) in [("kg", kg), ("m", me), ("s", s)] {
            if e != 0 {
                let _ = write!(attrs, r#" {name}="{e}""#);
            }
        }
        if !u.extra.is_empty() {
            let _ = write!(attrs, " {}", u.extra);
        }
        if u.display.is_empty() {
            let _ = writeln!(
                x,
                r#"    <Unit name="{}"><BaseUnit{attrs}/></Unit>"#,
                u.name
            );
        } else {
            let _ = writeln!(x, r#"    <Unit name="{}">"#, u.name);
            let _ = writeln!(x, "      <BaseUnit{attrs}/>");
            for (d, factor) in u.display {
                let _ = writeln!(
                    x,
                    r#"      <DisplayUnit name="{d}" factor="{}"/>"#,
                    real(*factor)
                );
            }
            let _ = writeln!(x, "    </Unit>");
        }
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
    let _ = writeln!(x, "  <LogCategories>");
    for name in LOG_CATEGORIES {
        let d = escape(category_description(m, name));
        let _ = writeln!(x, r#"    <Category name="{name}" description="{d}"/>"#);
    }
    let _ = writeln!(x, "  </LogCategories>");
    let (start, stop, step) = m.default_experiment;
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="{}" stopTime="{}" stepSize="{}"/>"#,
        real(start),
        real(stop),
        real(step)
    );
    let _ = writeln!(x, "  <ModelVariables>");
    for (i, v) in m.variables.iter().enumerate() {
        let causality = v.causality.attribute();
        let variability = v.variability.attribute();
        let initial = match (v.causality, v.kind) {
            (Causality::Parameter | Causality::Input, _) => "",
            _ => r#" initial="calculated""#,
        };
        let _ = writeln!(x, r#"    <!-- {} -->"#, i + 1);
        let _ = writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="{causality}" variability="{variability}"{initial}>"#,
            v.name,
            v.value_reference,
            escape(v.description)
        );
        let mut attrs = String::new();
        if let Some(u) = v.unit {
            let _ = write!(attrs, r#" unit="{u}""#);
        }
        if let Some(d) = v.display_unit {
            let _ = write!(attrs, r#" displayUnit="{d}""#);
        }
        if let Some((lo, hi)) = v.range {
            match v.kind.base() {
                BaseType::Int32 => {
                    let _ = write!(attrs, r#" min="{}" max="{}""#, lo as i64, hi as i64);
                }
                _ => {
                    if lo.is_finite() {
                        let _ = write!(attrs, r#" min="{}""#, real(lo));
                    }
                    if hi.is_finite() {
                        let _ = write!(attrs, r#" max="{}""#, real(hi));
                    }
                }
            }
        }
        let start = v.kind.start_text();
        if !start.is_empty() {
            let _ = write!(attrs, r#" start="{start}""#);
        }
        let _ = writeln!(x, "      <{}{attrs}/>", type_element(v.kind.base()));
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let index = |pred: &dyn Fn(&Variable) -> bool| -> Vec<usize> {
        m.variables
            .iter()
            .enumerate()
            .filter(|(_, v)| pred(v))
            .map(|(i, _)| i + 1)
            .collect()
    };
    let outputs = index(&|v| v.causality == Causality::Output);
    let _ = writeln!(x, "    <Outputs>");
    for i in &outputs {
        let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
    }
    let _ = writeln!(x, "    </Outputs>");
    let initial = index(&|v| {
        matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter
        )
    });
    let _ = writeln!(x, "    <InitialUnknowns>");
    for i in &initial {
        let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
    }
    let _ = writeln!(x, "    </InitialUnknowns>");
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}
