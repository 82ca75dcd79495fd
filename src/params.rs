//! Physical parameters of the delayed resonator and the primary system (the paper's Table 1).

use serde::{Deserialize, Serialize};

use crate::error::ModelError;

/// Absorber and primary parameters; SI units (N m/rad, N m s/rad, kg m^2).
///
/// The defaults are the paper's Table 1. Every field can be overridden in a problem file
/// (`params = { k_a = ..., ... }`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Parameters {
    /// Torsional stiffness of the absorber `k_a` [N m/rad].
    pub k_a: f64,
    /// Torsional damping of the absorber `b_a` [N m s/rad].
    pub b_a: f64,
    /// Moment of inertia of the absorber `J_a` [kg m^2].
    pub j_a: f64,
    /// Torsional stiffness of the primary (driveline) shaft `k_1` [N m/rad].
    pub k_1: f64,
    /// Torsional damping of the primary `b_1` [N m s/rad].
    pub b_1: f64,
    /// Moment of inertia of the primary `J_1` [kg m^2].
    pub j_1: f64,
}

impl Default for Parameters {
    fn default() -> Self {
        Self::TABLE_1
    }
}

impl Parameters {
    /// The paper's Table 1.
    pub const TABLE_1: Parameters = Parameters {
        k_a: 320.0,
        b_a: 0.01,
        j_a: 0.009,
        k_1: 6420.0,
        b_1: 90.0,
        j_1: 0.045,
    };

    /// Checks that every value is finite, inertias and the absorber stiffness are positive, and
    /// the others non-negative. The error names the field (`k_a`, `j_1`, ...).
    pub fn validate(&self) -> Result<(), ModelError> {
        let fields = [
            ("k_a", self.k_a, true),
            ("b_a", self.b_a, false),
            ("j_a", self.j_a, true),
            ("k_1", self.k_1, false),
            ("b_1", self.b_1, false),
            ("j_1", self.j_1, true),
        ];
        for (name, value, strictly_positive) in fields {
            if !value.is_finite() {
                return Err(ModelError::NonFinite {
                    field: name.into(),
                    value,
                });
            }
            if value < 0.0 || (strictly_positive && value == 0.0) {
                return Err(ModelError::NotPositive {
                    field: name.into(),
                    value,
                    strictly: strictly_positive,
                });
            }
        }
        Ok(())
    }

    /// Natural frequency of the absorber `w_n = sqrt(k_a / J_a)` [rad/s] (the paper's eq. 18
    /// prints `m_a` for `J_a`).
    pub fn natural_frequency(&self) -> f64 {
        (self.k_a / self.j_a).sqrt()
    }
}
