//! The nonlinear driveline model: the cruise operating point, the DR's feedback over time, and
//! the right-hand side in absolute states (a [`DdeSystem`]); the equations are in the
//! [module documentation](super).

use std::f64::consts::PI;

use integrators::DdeSystem;

use super::params::{DrivelineParams, OUTPUT_RPM, RAD_S_TO_RPM, RIPPLE_AMPLITUDE, RIPPLE_HZ};
use super::{DIM, PHI_1, PHI_C, TH_R, W_1, W_E, W_L, W_R};
use crate::error::ModelError;
use crate::tuning::{self, Tuning};

/// The cruise equilibrium (ripple off, every speed locked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Output-shaft speed `w_1` (rad/s).
    pub output_speed: f64,
    /// Engine speed `i_t w_1` (rad/s).
    pub engine_speed: f64,
    /// Vehicle speed (m/s).
    pub vehicle_speed: f64,
    /// Road-load torque on the output shaft `T_r(w_1)` (N m).
    pub road_torque: f64,
    /// The mean engine torque that holds the speed, `T_r / i_t` (N m).
    pub t_mean: f64,
    /// Linearised aero drag on the output shaft `d T_r / d w_L` (N m s/rad).
    pub road_damping: f64,
    /// The equilibrium state (see the module docs).
    pub state: [f64; DIM],
}

/// The DR's feedback over time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Control {
    /// `u = 0` throughout: a passive absorber.
    Off,
    /// The tuned feedback throughout.
    On(Tuning),
    /// `u = 0` for `t < t_on`, the tuned feedback from `t_on` on.
    SwitchedOn {
        /// The tuning.
        tuning: Tuning,
        /// The switch-on time (s).
        t_on: f64,
    },
}

impl Control {
    pub(super) fn tuning(&self) -> Option<&Tuning> {
        match self {
            Control::Off => None,
            Control::On(t) | Control::SwitchedOn { tuning: t, .. } => Some(t),
        }
    }
}

/// The driveline with its DR, ripple and operating point; a [`DdeSystem`] in absolute
/// (not deviation) states.
#[derive(Debug, Clone, PartialEq)]
pub struct Driveline {
    pub(super) params: DrivelineParams,
    pub(super) op: OperatingPoint,
    pub(super) ripple_amplitude: f64,
    pub(super) ripple_omega: f64,
    pub(super) control: Control,
    pub(super) delays: Vec<f64>,
    // Cached coefficients of the right-hand side.
    pub(super) j_load: f64,
}

impl Driveline {
    /// The driveline at output-shaft speed `output_speed` (rad/s), ripple
    /// `T_ripple sin(ripple_omega t)` on the engine, and the DR's feedback `control`.
    ///
    /// # Errors
    /// Invalid parameters, a non-positive speed or ripple frequency, a non-finite ripple, a
    /// tuned delay that is not positive (the integrators need `tau > 0`: use branch `l >= 2`
    /// for the extended DR with `alpha = 1`) or a non-finite switch-on time.
    pub fn new(
        params: DrivelineParams,
        output_speed: f64,
        ripple_amplitude: f64,
        ripple_omega: f64,
        control: Control,
    ) -> Result<Self, ModelError> {
        params.validate()?;
        for (field, value) in [
            ("output_speed", output_speed),
            ("ripple_omega", ripple_omega),
        ] {
            if !value.is_finite() {
                return Err(ModelError::NonFinite {
                    field: field.into(),
                    value,
                });
            }
            if value <= 0.0 {
                return Err(ModelError::NotPositive {
                    field: field.into(),
                    value,
                    strictly: true,
                });
            }
        }
        if !ripple_amplitude.is_finite() {
            return Err(ModelError::NonFinite {
                field: "ripple_amplitude".into(),
                value: ripple_amplitude,
            });
        }
        if let Control::SwitchedOn { t_on, .. } = control {
            if !t_on.is_finite() {
                return Err(ModelError::NonFinite {
                    field: "t_on".into(),
                    value: t_on,
                });
            }
        }
        let delays = match control.tuning() {
            None => vec![],
            Some(t) if t.tau > 0.0 && t.tau.is_finite() => vec![t.tau],
            Some(t) => {
                return Err(ModelError::NotPositive {
                    field: "tau".into(),
                    value: t.tau,
                    strictly: true,
                })
            }
        };
        let op = operating_point(&params, output_speed);
        Ok(Self {
            params,
            op,
            ripple_amplitude,
            ripple_omega,
            control,
            delays,
            j_load: params.j_load(),
        })
    }

    /// The paper's case (`docs/driveline.md`): default parameters, 1170 rpm output-shaft speed,
    /// [`RIPPLE_AMPLITUDE`] at [`RIPPLE_HZ`], and the extended DR (`alpha = 1`, branch 2) tuned
    /// at the ripple frequency, switched on at `t_on` (`None`: never).
    ///
    /// # Errors
    /// As [`Driveline::new`] (not with the defaults).
    pub fn paper_case(t_on: Option<f64>) -> Result<Self, ModelError> {
        let params = DrivelineParams::default();
        let omega = 2.0 * PI * RIPPLE_HZ;
        let control = match t_on {
            None => Control::Off,
            Some(t_on) => Control::SwitchedOn {
                tuning: tuning::extended(&params.table_1, omega, 1.0, 2)?,
                t_on,
            },
        };
        Self::new(
            params,
            OUTPUT_RPM / RAD_S_TO_RPM,
            RIPPLE_AMPLITUDE,
            omega,
            control,
        )
    }

    /// The same driveline with another control (and the ripple amplitude unchanged).
    ///
    /// # Errors
    /// As [`Driveline::new`].
    pub fn with_control(&self, control: Control) -> Result<Self, ModelError> {
        Self::new(
            self.params,
            self.op.output_speed,
            self.ripple_amplitude,
            self.ripple_omega,
            control,
        )
    }

    /// The same driveline with another ripple amplitude (N m).
    ///
    /// # Errors
    /// As [`Driveline::new`].
    pub fn with_ripple(&self, amplitude: f64) -> Result<Self, ModelError> {
        Self::new(
            self.params,
            self.op.output_speed,
            amplitude,
            self.ripple_omega,
            self.control,
        )
    }

    /// The parameters.
    pub fn params(&self) -> &DrivelineParams {
        &self.params
    }

    /// The cruise equilibrium.
    pub fn operating_point(&self) -> &OperatingPoint {
        &self.op
    }

    /// The control.
    pub fn control(&self) -> &Control {
        &self.control
    }

    /// The ripple `(amplitude (N m), angular frequency (rad/s))`.
    pub fn ripple(&self) -> (f64, f64) {
        (self.ripple_amplitude, self.ripple_omega)
    }

    /// The DR's tuning, if any.
    pub fn tuning(&self) -> Option<&Tuning> {
        self.control.tuning()
    }

    /// The engine torque `T_mean + T_ripple sin(w_f t)` (N m).
    #[inline]
    pub fn engine_torque(&self, t: f64) -> f64 {
        self.op.t_mean + self.ripple_amplitude * (self.ripple_omega * t).sin()
    }

    #[inline]
    pub(super) fn rhs_with(
        &self,
        t: f64,
        x: &[f64],
        w_r_delayed: f64,
        dr_on: bool,
        dx: &mut [f64],
    ) {
        let p = &self.params;
        let d = &p.table_1;
        let (phi_c, w_e, w_1, phi_1, w_l, th_r, w_r) =
            (x[PHI_C], x[W_E], x[W_1], x[PHI_1], x[W_L], x[TH_R], x[W_R]);
        let slip = w_e - p.i_t * w_1;
        let t_c = p.k_c * phi_c + p.b_c * slip;
        let t_s = d.k_1 * phi_1 + d.b_1 * (w_1 - w_l);
        let u = match (dr_on, self.control.tuning()) {
            (true, Some(tu)) => tu.g_v * w_r_delayed + tu.g_p * th_r,
            _ => 0.0,
        };
        let t_a = d.k_a * th_r + d.b_a * w_r - u;
        let dw_1 = (p.i_t * t_c - t_s + t_a) / d.j_1;
        dx[PHI_C] = slip;
        dx[W_E] = (self.engine_torque(t) - t_c) / p.j_e;
        dx[W_1] = dw_1;
        dx[PHI_1] = w_1 - w_l;
        dx[W_L] = (t_s - p.road_torque(w_l)) / self.j_load;
        dx[TH_R] = w_r;
        dx[W_R] = (-d.k_a * th_r - d.b_a * w_r + u) / d.j_a - dw_1;
    }
}

/// The cruise equilibrium at output-shaft speed `output_speed` (see the module docs).
pub fn operating_point(params: &DrivelineParams, output_speed: f64) -> OperatingPoint {
    let road_torque = params.road_torque(output_speed);
    let t_mean = road_torque / params.i_t;
    let mut state = [0.0; DIM];
    state[PHI_C] = t_mean / params.k_c;
    state[W_E] = params.i_t * output_speed;
    state[W_1] = output_speed;
    state[PHI_1] = road_torque / params.table_1.k_1;
    state[W_L] = output_speed;
    OperatingPoint {
        output_speed,
        engine_speed: params.i_t * output_speed,
        vehicle_speed: params.vehicle_speed(output_speed),
        road_torque,
        t_mean,
        road_damping: params.road_damping(output_speed),
        state,
    }
}

impl DdeSystem for Driveline {
    fn dim(&self) -> usize {
        DIM
    }

    fn delays(&self) -> &[f64] {
        &self.delays
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        let dr_on = match self.control {
            Control::Off => false,
            Control::On(_) => true,
            Control::SwitchedOn { t_on, .. } => t >= t_on,
        };
        let w_r_delayed = delayed.first().map_or(0.0, |d| d[W_R]);
        self.rhs_with(t, x, w_r_delayed, dr_on, dx);
    }
}
