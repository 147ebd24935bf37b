//! The generalised coordinates q = [x y z φ θ ψ]ᵀ of eq. (2).

use serde::{Deserialize, Serialize};

/// Number of controlled coordinates.
pub const NUM_AXES: usize = 6;

/// One generalised coordinate μ ∈ {x, y, z, φ, θ, ψ}; the index into per-axis arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X = 0,
    Y = 1,
    Z = 2,
    Phi = 3,
    Theta = 4,
    Psi = 5,
}

/// All axes in the order of eq. (2).
pub const AXES: [Axis; NUM_AXES] = [Axis::X, Axis::Y, Axis::Z, Axis::Phi, Axis::Theta, Axis::Psi];

impl Axis {
    /// The index of this axis in a `[_; NUM_AXES]` array.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The name used in scenario files, CSV headers and `report.json` keys.
    pub const fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
            Axis::Phi => "phi",
            Axis::Theta => "theta",
            Axis::Psi => "psi",
        }
    }

    /// True for the attitude angles φ, θ, ψ.
    pub const fn is_angle(self) -> bool {
        matches!(self, Axis::Phi | Axis::Theta | Axis::Psi)
    }
}
