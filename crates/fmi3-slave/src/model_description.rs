//! The FMI 3.0 modelDescription.xml generated from a [`ModelInfo`], the same table the FMI 2.0
//! one is generated from: Float64, Int32 and Boolean variables, an Int32 that selects codes
//! ([`Variable::codes`]) as an `Enumeration` of an `EnumerationType`, the independent
//! variable `time` ([`TIME`]) that FMI 3.0 requires and the table does not hold, and for Model
//! Exchange one variable per event indicator ([`INDICATOR`]).

use std::fmt::Write;

use fmi_core::variables::{BaseType, Causality, Codes, Kind, ModelInfo, Variable};

use crate::logging::CATEGORIES;

/// The value reference of `time`: 0, which no model of the table may use
/// ([`check`] refuses one that does).
pub const TIME_REFERENCE: u32 = 0;

/// The independent variable (causality `independent` in the XML; not settable).
pub static TIME: Variable = Variable::new(
    "time",
    TIME_REFERENCE,
    Kind::Float64(None),
    Causality::Local,
)
.about("Simulation time");

/// An event-indicator variable of Model Exchange (FMI 3.0 lists each indicator in
/// `<ModelStructure>` by the value reference of a variable; the table has none, so the
/// renderer adds one per indicator, at [`indicator_reference`]).
pub static INDICATOR: Variable =
    Variable::new("event indicator", 0, Kind::Float64(None), Causality::Local)
        .about("Event indicator (Model Exchange): an event is a change of sign");

/// The value reference of event indicator `k`: from the first multiple of 100 above every
/// value reference of the table.
pub fn indicator_reference(m: &ModelInfo, k: usize) -> u32 {
    let max = m
        .variables
        .iter()
        .map(|v| v.value_reference)
        .max()
        .unwrap_or(0);
    (max / 100 + 1) * 100 + k as u32
}

/// The index of the event indicator with value reference `vr`, if it is one.
pub fn indicator_index(m: &ModelInfo, vr: u32) -> Option<usize> {
    let n = m.model_exchange.map_or(0, |me| me.event_indicators);
    let first = indicator_reference(m, 0);
    let k = vr.checked_sub(first)? as usize;
    (k < n).then_some(k)
}

/// The FMI 3.0 type of a variable, which picks its get and set functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi3Type {
    /// fmi3Get/SetFloat64.
    Float64,
    /// fmi3Get/SetInt32.
    Int32,
    /// An Int32 of the table that selects codes: fmi3Get/SetInt64, as FMI 3.0 has it.
    Enumeration,
    /// fmi3Get/SetBoolean.
    Boolean,
}

impl Fmi3Type {
    /// The FMI 3.0 type of a variable of the model's table.
    pub fn of(v: &Variable) -> Self {
        match (v.kind.base(), v.codes) {
            (BaseType::Float64, _) => Fmi3Type::Float64,
            (BaseType::Int32, Some(_)) => Fmi3Type::Enumeration,
            (BaseType::Int32, None) => Fmi3Type::Int32,
            (BaseType::Boolean, _) => Fmi3Type::Boolean,
        }
    }
}

/// The element name of a type.
pub const fn type_name(ty: Fmi3Type) -> &'static str {
    match ty {
        Fmi3Type::Float64 => "Float64",
        Fmi3Type::Int32 => "Int32",
        Fmi3Type::Enumeration => "Enumeration",
        Fmi3Type::Boolean => "Boolean",
    }
}

/// The type's name with its article, for messages: `an Int32`, `a Float64`.
pub fn with_article(ty: Fmi3Type) -> String {
    let name = type_name(ty);
    let article = if matches!(ty, Fmi3Type::Int32 | Fmi3Type::Enumeration) {
        "an"
    } else {
        "a"
    };
    format!("{article} {name}")
}

/// Refuses a table this front end cannot render: one that uses [`TIME_REFERENCE`].
pub fn check(m: &ModelInfo) -> Result<(), String> {
    match m.variable(TIME_REFERENCE) {
        Some(v) => Err(format!(
            "{} uses value reference {TIME_REFERENCE}, the one of time",
            v.name
        )),
        None => Ok(()),
    }
}

/// The instantiationToken: the FMI 2.0 GUID of the same model.
pub fn instantiation_token(m: &ModelInfo) -> String {
    fmi2_slave::model_description::guid(m)
}

pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Shortest text that parses back to the same f64.
fn real(v: f64) -> String {
    format!("{v:?}")
}

/// The complete FMI 3.0 modelDescription.xml.
pub fn xml(m: &ModelInfo) -> String {
    let mut x = String::new();
    let id = m.model_identifier;
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{id}" instantiationToken="{}" description="{}" version="{}" generationTool="{} (fmi3-slave, fmu-build)" variableNamingConvention="structured">"#,
        instantiation_token(m),
        escape(m.description),
        m.version,
        escape(m.generation_tool),
    );
    if m.model_exchange.is_some() {
        let _ = writeln!(
            x,
            r#"  <ModelExchange modelIdentifier="{id}" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="{d}" providesAdjointDerivatives="{d}" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>"#,
            d = m.provides_directional_derivative
        );
    }
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{id}" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="{d}" providesAdjointDerivatives="{d}" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="{}" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>"#,
        m.max_output_derivative_order,
        d = m.provides_directional_derivative
    );
    units(&mut x, m);
    type_definitions(&mut x, m);
    log_categories(&mut x, m);
    let (start, stop, step) = m.default_experiment;
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="{}" stopTime="{}" stepSize="{}"/>"#,
        real(start),
        real(stop),
        real(step)
    );
    let _ = writeln!(x, "  <ModelVariables>");
    let time_unit = if m.units.iter().any(|u| u.name == "s") {
        r#" unit="s""#
    } else {
        ""
    };
    let _ = writeln!(
        x,
        r#"    <Float64 name="time" valueReference="{TIME_REFERENCE}" causality="independent" variability="continuous" description="{}"{time_unit}/>"#,
        TIME.description
    );
    for v in m.variables {
        variable(&mut x, v);
    }
    for k in 0..m.model_exchange.map_or(0, |me| me.event_indicators) {
        let _ = writeln!(
            x,
            r#"    <Float64 name="event_indicator_{k}" valueReference="{}" description="{}" causality="local" variability="continuous" initial="calculated"/>"#,
            indicator_reference(m, k),
            INDICATOR.description
        );
    }
    let _ = writeln!(x, "  </ModelVariables>");
    model_structure(&mut x, m);
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

fn units(x: &mut String, m: &ModelInfo) {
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
            continue;
        }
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
    let _ = writeln!(x, "  </UnitDefinitions>");
}

/// The code tables of the variables, each once, in the order of the variables.
fn enumerations(m: &ModelInfo) -> Vec<Codes> {
    let mut seen: Vec<Codes> = Vec::new();
    for c in m.variables.iter().filter_map(|v| v.codes) {
        if !seen.iter().any(|s| s.name == c.name) {
            seen.push(c);
        }
    }
    seen
}

fn type_definitions(x: &mut String, m: &ModelInfo) {
    let types = enumerations(m);
    if types.is_empty() {
        return;
    }
    let _ = writeln!(x, "  <TypeDefinitions>");
    for t in types {
        let _ = writeln!(x, r#"    <EnumerationType name="{}">"#, t.name);
        for (code, name, meaning) in t.items {
            let _ = writeln!(
                x,
                r#"      <Item name="{name}" value="{code}" description="{}"/>"#,
                escape(meaning)
            );
        }
        let _ = writeln!(x, "    </EnumerationType>");
    }
    let _ = writeln!(x, "  </TypeDefinitions>");
}

fn log_categories(x: &mut String, m: &ModelInfo) {
    let _ = writeln!(x, "  <LogCategories>");
    for name in CATEGORIES {
        let d = match name {
            "logEvents" => m.events_description,
            "logStatusWarning" => "Warnings",
            "logStatusError" => "Errors",
            _ => "Everything",
        };
        let _ = writeln!(
            x,
            r#"    <Category name="{name}" description="{}"/>"#,
            escape(d)
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
}

/// The type-specific attributes of a variable: unit, display unit, bounds, start,
/// derivative.
fn attributes(v: &Variable) -> String {
    let mut a = String::new();
    if let Some(c) = v.codes {
        let _ = write!(a, r#" declaredType="{}""#, c.name);
    }
    if let Some(u) = v.unit {
        let _ = write!(a, r#" unit="{u}""#);
    }
    if let Some(d) = v.display_unit {
        let _ = write!(a, r#" displayUnit="{d}""#);
    }
    match (v.range, v.kind.base()) {
        (Some(_), _) if v.codes.is_some() => {}
        (Some((lo, hi)), BaseType::Int32) => {
            let _ = write!(a, r#" min="{}" max="{}""#, lo as i64, hi as i64);
        }
        (Some((lo, hi)), _) => {
            if lo.is_finite() {
                let _ = write!(a, r#" min="{}""#, real(lo));
            }
            if hi.is_finite() {
                let _ = write!(a, r#" max="{}""#, real(hi));
            }
        }
        (None, _) => {}
    }
    let start = v.kind.start_text();
    if !start.is_empty() {
        let _ = write!(a, r#" start="{start}""#);
    }
    if let Some(state) = v.derivative_of {
        let _ = write!(a, r#" derivative="{state}""#);
    }
    a
}

fn variable(x: &mut String, v: &Variable) {
    let initial = match v.causality {
        Causality::Parameter | Causality::Input => "",
        _ => r#" initial="calculated""#,
    };
    let element = type_name(Fmi3Type::of(v));
    let _ = writeln!(
        x,
        r#"    <{element} name="{}" valueReference="{}" description="{}" causality="{}" variability="{}"{initial}{}/>"#,
        v.name,
        v.value_reference,
        escape(v.description),
        v.causality.attribute(),
        v.variability.attribute(),
        attributes(v)
    );
}

fn model_structure(x: &mut String, m: &ModelInfo) {
    let is_state = |v: &Variable| {
        m.derivatives()
            .any(|d| d.derivative_of == Some(v.value_reference))
    };
    let _ = writeln!(x, "  <ModelStructure>");
    let mut list = |element: &str, pred: &dyn Fn(&Variable) -> bool| {
        for v in m.variables.iter().filter(|v| pred(v)) {
            let _ = writeln!(
                x,
                r#"    <{element} valueReference="{}"/>"#,
                v.value_reference
            );
        }
    };
    list("Output", &|v| v.causality == Causality::Output);
    list("ContinuousStateDerivative", &|v| v.derivative_of.is_some());
    // As the FMI 2.0 XML: outputs, calculated parameters, the continuous states and their
    // derivatives (all calculated at initialization).
    list("InitialUnknown", &|v| {
        matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter
        ) || v.derivative_of.is_some()
            || is_state(v)
    });
    for k in 0..m.model_exchange.map_or(0, |me| me.event_indicators) {
        let vr = indicator_reference(m, k);
        let _ = writeln!(x, r#"    <EventIndicator valueReference="{vr}"/>"#);
    }
    let _ = writeln!(x, "  </ModelStructure>");
}
