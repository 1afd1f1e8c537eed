//! Model-variable descriptions: the one source of truth for modelDescription.xml, the
//! documentation tables and the value references the C API accepts. A model declares its
//! variables once with [`variables!`](crate::variables!).

pub use crate::codes::{Code, Codes, IntegerEnum};
#[doc(hidden)]
pub use crate::declare::derivative_rate;
pub use crate::declare::{check_declarations, Field, InputRules, RealInput};

/// Causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set by the user before initialization.
    Parameter,
    /// Computed from parameters.
    CalculatedParameter,
    /// Set by the host at every communication point.
    Input,
    /// Computed by the FMU.
    Output,
    /// Computed by the FMU, not an output (a state derivative, an integral that is a state).
    Local,
}

/// Variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Constant after initialization.
    Fixed,
    /// Changes only at events.
    Discrete,
    /// Changes continuously.
    Continuous,
}

/// Type and start value of a variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A 64-bit float (FMI 2.0 Real, FMI 3.0 Float64) with an optional start value.
    Float64(Option<f64>),
    /// A 32-bit integer (FMI 2.0 Integer, FMI 3.0 Int32) with an optional start value.
    Int32(Option<i32>),
    /// A Boolean with an optional start value.
    Boolean(Option<bool>),
}

/// The type of a variable without its start value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseType {
    /// A 64-bit float.
    Float64,
    /// A 32-bit integer.
    Int32,
    /// A Boolean.
    Boolean,
}

impl Kind {
    /// The base type.
    pub fn base(&self) -> BaseType {
        match self {
            Kind::Float64(_) => BaseType::Float64,
            Kind::Int32(_) => BaseType::Int32,
            Kind::Boolean(_) => BaseType::Boolean,
        }
    }
}

/// One model variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    /// Name (a contract with hosts: never rename silently).
    pub name: &'static str,
    /// Value reference.
    pub value_reference: u32,
    /// Type and start value.
    pub kind: Kind,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Unit (one of the unit definitions), if any.
    pub unit: Option<&'static str>,
    /// Display unit, if any.
    pub display_unit: Option<&'static str>,
    /// Inclusive bounds (Float64 or Int32), if any.
    pub range: Option<(f64, f64)>,
    /// One-line description.
    pub description: &'static str,
    /// The value reference of the continuous state this variable is the time derivative of.
    pub derivative_of: Option<u32>,
    /// The code table of an Int32 that selects an enumeration ([`Variable::codes`]).
    pub codes: Option<Codes>,
}

/// A unit definition with its SI base-unit exponents (kg, m, s) and display units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Unit name.
    pub name: &'static str,
    /// Exponents of kg, m, s.
    pub base: (i32, i32, i32),
    /// Extra attribute text of BaseUnit (e.g. `rad="1"`).
    pub extra: &'static str,
    /// Display units: (name, factor) with value_display = factor · value.
    pub display: &'static [(&'static str, f64)],
}

/// Identity and content of one FMU.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// modelName and modelIdentifier.
    pub model_identifier: &'static str,
    /// Description.
    pub description: &'static str,
    /// Version of the model.
    pub version: &'static str,
    /// All variables, sorted by value reference.
    pub variables: &'static [Variable],
    /// Unit definitions.
    pub units: &'static [Unit],
    /// Default experiment (start, stop, step size).
    pub default_experiment: (f64, f64, f64),
    /// Largest order of the output derivatives a Co-Simulation step serves.
    pub max_output_derivative_order: u32,
    /// What the model logs under `logEvents` (the category's description).
    pub events_description: &'static str,
    /// The model's part of `generationTool`: its crate and version
    /// ([`generation_tool!`](crate::generation_tool)).
    pub generation_tool: &'static str,
    /// The model gives exact partial derivatives of its derivatives and Float64 outputs with
    /// respect to its continuous states and Float64 inputs ([`crate::Model::partial_derivative`]).
    pub provides_directional_derivative: bool,
    /// The Model Exchange interface, if the model has one (its continuous states are the
    /// variables that a variable is [`Variable::derivative_of`], in the order of those).
    pub model_exchange: Option<ModelExchangeInfo>,
}

/// What a Model Exchange interface declares besides its variables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelExchangeInfo {
    /// Number of event indicators.
    pub event_indicators: usize,
}

impl ModelInfo {
    /// The variable with value reference `vr`.
    pub fn variable(&self, vr: u32) -> Option<&'static Variable> {
        self.variables
            .binary_search_by_key(&vr, |v| v.value_reference)
            .ok()
            .map(|i| &self.variables[i])
    }

    /// The variable named `name`.
    pub fn by_name(&self, name: &str) -> Option<&'static Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The state derivatives, in the order of the continuous states.
    pub fn derivatives(&self) -> impl Iterator<Item = &'static Variable> {
        self.variables.iter().filter(|v| v.derivative_of.is_some())
    }

    /// Number of continuous states.
    pub fn continuous_states(&self) -> usize {
        self.derivatives().count()
    }
}

impl Causality {
    /// The `causality` attribute of modelDescription.xml.
    pub const fn attribute(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

impl Variability {
    /// The `variability` attribute of modelDescription.xml.
    pub const fn attribute(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

impl Kind {
    /// The start value as modelDescription.xml writes it (shortest round-trip text for a
    /// float), empty without one.
    pub fn start_text(&self) -> String {
        match self {
            Kind::Float64(s) => s.map(|x| format!("{x:?}")).unwrap_or_default(),
            Kind::Int32(s) => s.map(|x| x.to_string()).unwrap_or_default(),
            Kind::Boolean(s) => s.map(|x| x.to_string()).unwrap_or_default(),
        }
    }
}

/// The rows of [`variables!`](crate::variables!) are built with these: `new` from the name,
/// value reference, type with start value and causality, then one method per optional
/// attribute. Each is `const`, so a misuse (a range on a Boolean) fails the build.
impl Variable {
    /// A variable without unit, range or description. Its variability follows from the
    /// causality: fixed for (calculated) parameters, continuous for Float64 inputs and outputs,
    /// discrete for the others (FMI allows nothing else for integers and Booleans).
    pub const fn new(
        name: &'static str,
        value_reference: u32,
        kind: Kind,
        causality: Causality,
    ) -> Self {
        let variability = match (causality, kind) {
            (Causality::Parameter | Causality::CalculatedParameter, _) => Variability::Fixed,
            (_, Kind::Float64(_)) => Variability::Continuous,
            _ => Variability::Discrete,
        };
        Variable {
            name,
            value_reference,
            kind,
            causality,
            variability,
            unit: None,
            display_unit: None,
            range: None,
            description: "",
            derivative_of: None,
            codes: None,
        }
    }

    /// With its description.
    pub const fn about(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }

    /// With a unit (one of the model's unit definitions).
    pub const fn unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }

    /// With a display unit (one of its unit's display units).
    pub const fn display(mut self, display_unit: &'static str) -> Self {
        self.display_unit = Some(display_unit);
        self
    }

    /// With inclusive bounds (Float64 or Int32).
    pub const fn range(mut self, lo: f64, hi: f64) -> Self {
        assert!(
            !matches!(self.kind, Kind::Boolean(_)),
            "a Boolean variable has no range"
        );
        self.range = Some((lo, hi));
        self
    }

    /// The time derivative of the continuous state with value reference `state`.
    pub const fn derivative(mut self, state: u32) -> Self {
        assert!(
            matches!(self.kind, Kind::Float64(_)),
            "only a Float64 variable is a derivative"
        );
        self.derivative_of = Some(state);
        self
    }

    /// A Float64 output that changes only at events.
    pub const fn discrete(mut self) -> Self {
        self.variability = Variability::Discrete;
        self
    }

    /// An Int32 selecting one of the codes of an enumeration: its start value (the first
    /// code), range and description come from the code table
    /// ([`integer_codes!`](crate::integer_codes!)).
    pub const fn codes(mut self, codes: Codes) -> Self {
        assert!(
            matches!(self.kind, Kind::Int32(_)),
            "only an Int32 variable selects codes"
        );
        self.kind = Kind::Int32(Some(codes.start()));
        self.range = Some(codes.range());
        self.description = codes.description;
        self.codes = Some(codes);
        self
    }
}

/// Fails the build (called in a constant) unless `value_references` increase strictly: the
/// variable table is sorted by value reference and each is unique.
pub const fn assert_sorted(value_references: &[u32]) {
    let mut i = 1;
    while i < value_references.len() {
        assert!(
            value_references[i] > value_references[i - 1],
            "value references must increase strictly down the variable table"
        );
        i += 1;
    }
}

/// A unit without display units or extra attributes, exponents of (kg, m, s).
pub const fn unit(name: &'static str, base: (i32, i32, i32)) -> Unit {
    Unit {
        name,
        base,
        extra: "",
        display: &[],
    }
}

/// The radian (`rad="1"` base unit), displayed in degrees.
pub const RADIAN: Unit = Unit {
    name: "rad",
    base: (0, 0, 0),
    extra: r#"rad="1""#,
    display: &[("deg", 57.295_779_513_082_32)],
};

/// The metre, displayed in millimetres.
pub const METRE: Unit = Unit {
    name: "m",
    base: (0, 1, 0),
    extra: "",
    display: &[("mm", 1000.0)],
};
