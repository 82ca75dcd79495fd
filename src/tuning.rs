//! Tuning laws of the delayed resonator: the gains and delay that put a pair of characteristic
//! roots of the absorber at `+- j w`.
//!
//! # Classical DR (paper eqs. 1-5, corrected)
//! `J_a th_a'' + b_a th_a' + k_a th_a = g th_a'(t - tau)` has the characteristic function
//! `CE(s) = J_a s^2 + b_a s + k_a - g s e^{-s tau}`. Setting `CE(j w) = 0`, real and imaginary
//! parts give `g w sin(w tau) = k_a - J_a w^2` and `g w cos(w tau) = b_a w`, so
//! ```text
//! g   = sqrt((b_a w)^2 + (k_a - J_a w^2)^2) / w,
//! tau = (atan2(k_a - J_a w^2, b_a w) + 2 pi (l - 1)) / w,   l = 1, 2, ...
//! ```
//! The paper's eq. 5 prints `2 (l - 1)`; the period of `w tau` is `2 pi`, and only with `pi`
//! does it reproduce its own Table 2 (see `docs/corrections.md`).
//!
//! # Extended DR (eqs. 6-11)
//! `u = g_v th_a'(t - tau) + g_p th_a(t)` replaces `k_a` by `k_a - g_p` in the classical laws,
//! with `g_p = k_a - alpha J_a w^2`. For `alpha = 1`: `g_v = b_a`, `tau = 2 pi (l - 1) / w`.
//!
//! A branch whose delay would be negative does not exist; it is an error, never clamped.

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::ModelError;
use crate::params::Parameters;

/// Which feedback the absorber uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// Delayed velocity feedback `u = g th_a'(t - tau)` (eqs. 1-5).
    Classical,
    /// Position plus delayed velocity feedback `u = g_v th_a'(t - tau) + g_p th_a(t)` (eqs. 6-11).
    Extended,
    /// No feedback: a passive tuned absorber.
    Passive,
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Variant::Classical => "classical",
            Variant::Extended => "extended",
            Variant::Passive => "passive",
        })
    }
}

impl FromStr for Variant {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "classical" => Ok(Variant::Classical),
            "extended" => Ok(Variant::Extended),
            "passive" => Ok(Variant::Passive),
            other => Err(format!(
                "unknown variant `{other}` (expected classical, extended or passive)"
            )),
        }
    }
}

/// A tuned absorber: the gains and delay for one frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tuning {
    /// The feedback law.
    pub variant: Variant,
    /// The tuned frequency `w` [rad/s].
    pub omega: f64,
    /// Position gain `g_p` [N m/rad] (0 for classical and passive).
    pub g_p: f64,
    /// Delayed velocity gain `g_v` (`g` of the classical DR) [N m s/rad].
    pub g_v: f64,
    /// Delay `tau` (s) (0 for passive).
    pub tau: f64,
    /// Delay branch `l` (1 for passive).
    pub branch: u32,
    /// Tuning parameter `alpha` of the extended DR (1 otherwise).
    pub alpha: f64,
}

impl Tuning {
    /// Fails when a gain or the delay overflowed (extreme frequencies or `alpha`).
    fn check_finite(&self) -> Result<(), ModelError> {
        for (field, value) in [("g_p", self.g_p), ("g_v", self.g_v), ("tau", self.tau)] {
            if !value.is_finite() {
                return Err(ModelError::NonFinite {
                    field: field.into(),
                    value,
                });
            }
        }
        Ok(())
    }

    /// The tuned frequency in Hz.
    pub fn freq_hz(&self) -> f64 {
        self.omega / (2.0 * PI)
    }
}

fn check_frequency(omega: f64) -> Result<(), ModelError> {
    if !omega.is_finite() {
        return Err(ModelError::NonFinite {
            field: "omega".into(),
            value: omega,
        });
    }
    if omega <= 0.0 {
        return Err(ModelError::NotPositive {
            field: "omega".into(),
            value: omega,
            strictly: true,
        });
    }
    Ok(())
}

/// The velocity gain and delay that put `+- j w` on the imaginary axis of
/// `J_a s^2 + b_a s + k_eff - g s e^{-s tau}` (the classical laws), given the detuning
/// `k_eff - J_a w^2`.
fn velocity_gain_and_delay(
    params: &Parameters,
    detuning: f64,
    omega: f64,
    branch: u32,
) -> Result<(f64, f64), ModelError> {
    if branch == 0 {
        return Err(ModelError::BranchZero(branch));
    }
    let damping = params.b_a * omega;
    let g = damping.hypot(detuning) / omega;
    let tau = (detuning.atan2(damping) + 2.0 * PI * f64::from(branch - 1)) / omega;
    if tau < 0.0 {
        return Err(ModelError::NegativeDelayBranch { branch, omega, tau });
    }
    Ok((g, tau))
}

/// Classical DR tuned at `omega` [rad/s] on delay branch `branch` (eqs. 4-5, corrected).
///
/// # Errors
/// A non-positive or non-finite frequency, branch 0, or a branch with a negative delay.
pub fn classical(params: &Parameters, omega: f64, branch: u32) -> Result<Tuning, ModelError> {
    params.validate()?;
    check_frequency(omega)?;
    let detuning = params.k_a - params.j_a * omega * omega;
    let (g, tau) = velocity_gain_and_delay(params, detuning, omega, branch)?;
    let t = Tuning {
        variant: Variant::Classical,
        omega,
        g_p: 0.0,
        g_v: g,
        tau,
        branch,
        alpha: 1.0,
    };
    t.check_finite()?;
    Ok(t)
}

/// Extended DR tuned at `omega` [rad/s] with parameter `alpha` on branch `branch` (eqs. 9-11).
///
/// # Errors
/// As [`classical`], and a non-finite `alpha`.
pub fn extended(
    params: &Parameters,
    omega: f64,
    alpha: f64,
    branch: u32,
) -> Result<Tuning, ModelError> {
    params.validate()?;
    check_frequency(omega)?;
    if !alpha.is_finite() {
        return Err(ModelError::NonFinite {
            field: "alpha".into(),
            value: alpha,
        });
    }
    let g_p = params.k_a - alpha * params.j_a * omega * omega;
    // k_a - g_p - J_a w^2 = (alpha - 1) J_a w^2, computed without the cancellation of the
    // subtraction, so that alpha = 1 gives exactly g_v = b_a and tau = 2 pi (l - 1) / w.
    let detuning = (alpha - 1.0) * params.j_a * omega * omega;
    let (g_v, tau) = velocity_gain_and_delay(params, detuning, omega, branch)?;
    let t = Tuning {
        variant: Variant::Extended,
        omega,
        g_p,
        g_v,
        tau,
        branch,
        alpha,
    };
    t.check_finite()?;
    Ok(t)
}

/// The passive absorber (no feedback), described at frequency `omega` for reporting.
///
/// # Errors
/// A non-positive or non-finite frequency, or invalid parameters.
pub fn passive(params: &Parameters, omega: f64) -> Result<Tuning, ModelError> {
    params.validate()?;
    check_frequency(omega)?;
    Ok(Tuning {
        variant: Variant::Passive,
        omega,
        g_p: 0.0,
        g_v: 0.0,
        tau: 0.0,
        branch: 1,
        alpha: 1.0,
    })
}

/// Tunes any variant (`alpha` is used by the extended DR only, `branch` by the delayed ones).
///
/// # Errors
/// As the variant's own function.
pub fn tune(
    params: &Parameters,
    variant: Variant,
    omega: f64,
    alpha: f64,
    branch: u32,
) -> Result<Tuning, ModelError> {
    match variant {
        Variant::Classical => classical(params, omega, branch),
        Variant::Extended => extended(params, omega, alpha, branch),
        Variant::Passive => passive(params, omega),
    }
}
