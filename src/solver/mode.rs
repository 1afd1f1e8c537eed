//! Modes of the nonsmooth motion and the rule that picks the next one at ẏ = 0.

use serde::{Deserialize, Serialize};

use crate::model::SlidingDirection;

/// What the bolster does relative to the side frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Mode {
    /// Sliding up (S+) or down (S-): both faces slide.
    Slide(SlidingDirection),
    /// Both faces stuck: Ẏ_b = 0.
    Stick,
}

impl Mode {
    /// +1 sliding up, -1 sliding down, 0 stuck.
    pub fn sign(self) -> i32 {
        match self {
            Mode::Slide(SlidingDirection::Up) => 1,
            Mode::Slide(SlidingDirection::Down) => -1,
            Mode::Stick => 0,
        }
    }
}

/// How sticking is decided at ẏ = 0 and left again.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum StickRule {
    /// The paper's band (eqs 20–21): slide in a direction whose own law accelerates the
    /// bolster that way, else stick; leave stick when the forcing leaves the band
    /// `y0⁺ ≤ y ≤ y0⁻`.
    #[default]
    Band,
    /// Full two-face Coulomb admissibility: stay stuck while some statically admissible set
    /// of contact forces (|F_s| ≤ μ_ws N_s and |F_b| ≤ μ_wb N_b at once) holds the wedge; the
    /// stuck problem is statically indeterminate (one free force), so this admits more
    /// stuck states than the band.
    Coulomb,
}

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum Method {
    /// Piecewise closed form with certified event location (rounding-level accuracy).
    #[default]
    Exact,
    /// The paper's fixed-step classical RK4 (max step 0.001 in τ = ω0 t), mode switch at the
    /// end of the step in which ẏ changes sign: first order at events.
    PaperRk4,
}
