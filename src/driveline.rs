//! A vehicle driveline in 4th gear with a torsional delayed resonator (DR) on the output shaft:
//! the model behind the paper's Figs. 7-8 (section 4.2), which the paper does not print
//! (it cites Kiencke & Nielsen, *Automotive Control Systems*, its ref. \[18\]). Parameters and their
//! sources are in `docs/driveline.md`.
//!
//! # The model
//! ```text
//!  T_e(t)    clutch k_c, b_c     gearbox i_t       shaft k_1, b_1     road load T_r(w_L)
//!  J_e  ----/\/\/\----  ( i_t )  ----  J_1  ----/\/\/\----  J_load  ----||
//!                                       |
//!                                  DR: k_a, b_a, J_a, u(t)
//! ```
//! - engine inertia `J_e` driven by `T_e(t) = T_mean + T_ripple sin(w_f t)`;
//! - clutch spring-damper `k_c, b_c` between the engine and the gearbox input, which turns at
//!   `i_t` times the output shaft;
//! - output shaft `J_1` carrying the absorber (`k_a, b_a, J_a`, Table 1);
//! - the shaft `k_1, b_1` (Table 1) to the load inertia `J_load = (4 J_w + m r_w^2) / i_f^2`
//!   (four wheels and the vehicle, referred to the output shaft through the final drive `i_f`);
//! - road load at the wheels `F = C_rr m g + rho C_d A v |v| / 2`, `v = r_w w_L / i_f`, acting on
//!   the load as the torque `T_r = r_w F / i_f`.
//!
//! The state is in twist coordinates, so that no rigid-body rotation (and no zero eigenvalue)
//! appears: `x = (phi_c, w_e, w_1, phi_1, w_L, th_r, w_r)` (indices [`PHI_C`] ... [`W_R`]) with
//! the clutch twist `phi_c = th_e - i_t th_1`, the speeds `w_e`, `w_1`, `w_L` (the load's on the
//! output-shaft scale), the shaft twist `phi_1 = th_1 - th_L` and the absorber's angle and
//! speed relative to the output shaft `th_r = th_a - th_1`, `w_r = th_r'`:
//! ```text
//! T_c = k_c phi_c + b_c (w_e - i_t w_1),        T_s = k_1 phi_1 + b_1 (w_1 - w_L),
//! T_a = k_a th_r + b_a w_r - u,                  u = g_v w_r(t - tau) + g_p th_r(t),
//! phi_c' = w_e - i_t w_1,        J_e w_e' = T_e(t) - T_c,
//! J_1 w_1' = i_t T_c - T_s + T_a,
//! phi_1' = w_1 - w_L,            J_load w_L' = T_s - T_r(w_L),
//! th_r' = w_r,                   J_a w_r' = -k_a th_r - b_a w_r + u - J_a w_1'.
//! ```
//! # Why relative coordinates for the DR
//! The paper's coupled system (eqs. 12-13, [`crate::coupled`]) feeds back the absorber's
//! absolute angle `th_a`. On a driveline turning at 1170 rpm the absolute angle grows without
//! bound, and what a sensor measures (and what the spring `k_a` deflects by) is the angle of the
//! absorber relative to the shaft, `th_r = th_a - th_1`. With the shaft held still
//! (`th_1 = 0`) the absorber equation above is `J_a th_r'' + b_a th_r' + k_a th_r = u`, the
//! paper's eq. 7 in `th_r`, so the tuning laws of [`crate::tuning`] apply unchanged: with the
//! extended DR's `g_p`, `g_v`, `tau` the absorber's characteristic function
//! `J_a s^2 + (b_a - g_v e^{-s tau}) s + k_a - g_p` vanishes at `s = +- j w`. On the moving shaft
//! the absorber equation is the same with the inertial forcing `-J_a w_1'`, so in the forced
//! steady state at `w` the output shaft's component at `w` is exactly zero (the DR is a pure
//! resonator at `w`: a transmission zero of the ripple to `w_1`), and the absorber's torque
//! `T_a` cancels the gearbox torque's ripple.
//!
//! # Operating point and linearisation
//! [`Driveline::operating_point`] is the cruise equilibrium at a given output-shaft speed, the
//! ripple off: all speeds locked (`w_e = i_t w_1`, `w_L = w_1`), `T_mean = T_r(w_1) / i_t`
//! (the road-load torque on the output shaft referred to the engine), `phi_c = T_mean / k_c`,
//! `phi_1 = T_r(w_1) / k_1`, `th_r = w_r = 0` (for the extended DR with `alpha > 0`,
//! `k_a - g_p = alpha J_a w^2 > 0`). [`Driveline::linear_system`] is the linearisation about it
//! (the aero drag becomes the viscous term `c_aero = rho C_d A v r_w^2 / i_f^2` on `w_L`, the
//! rolling resistance drops out), a 7-state `x' = A0 x + A1 x(t - tau)` for the `spectral` crate,
//! forced by the ripple through `B = e_{w_e} / J_e` ([`Driveline::forcing_vector`]).

use std::f64::consts::PI;

use integrators::{
    integrator_by_name, Counts, DdeSystem, History, IntegratorError, IntegratorOptions, Output,
    Trajectory,
};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use spectral::{DelayedTerm, LinearDelaySystem};

use crate::error::ModelError;
use crate::params::Parameters;
use crate::tuning::{self, Tuning};

/// Index of the clutch twist `phi_c = th_e - i_t th_1` (rad).
pub const PHI_C: usize = 0;
/// Index of the engine speed `w_e` (rad/s).
pub const W_E: usize = 1;
/// Index of the output-shaft speed `w_1` (rad/s).
pub const W_1: usize = 2;
/// Index of the shaft twist `phi_1 = th_1 - th_L` (rad).
pub const PHI_1: usize = 3;
/// Index of the load speed `w_L` (output-shaft scale, `i_f` times the wheel speed) (rad/s).
pub const W_L: usize = 4;
/// Index of the absorber's angle relative to the output shaft `th_r = th_a - th_1` (rad).
pub const TH_R: usize = 5;
/// Index of the absorber's relative speed `w_r = th_r'` (rad/s).
pub const W_R: usize = 6;
/// The state dimension.
pub const DIM: usize = 7;

/// rad/s to rpm.
pub const RAD_S_TO_RPM: f64 = 60.0 / (2.0 * PI);

/// Physical parameters of the driveline; SI units. Sources in `docs/driveline.md`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrivelineParams {
    /// The absorber (`k_a, b_a, J_a`) and the output shaft (`k_1, b_1, J_1`): Table 1.
    pub table_1: Parameters,
    /// Engine (crankshaft and flywheel) inertia `J_e` (kg m^2).
    pub j_e: f64,
    /// Clutch damper stiffness `k_c` (N m/rad).
    pub k_c: f64,
    /// Clutch damper damping `b_c` (N m s/rad).
    pub b_c: f64,
    /// Gearbox ratio `i_t` (4th gear) (-).
    pub i_t: f64,
    /// Final-drive ratio `i_f` (-).
    pub i_f: f64,
    /// Inertia of one wheel `J_w` (kg m^2).
    pub j_w: f64,
    /// Vehicle mass `m` (kg).
    pub mass: f64,
    /// Wheel rolling radius `r_w` (m).
    pub r_w: f64,
    /// Rolling-resistance coefficient `C_rr` (-).
    pub c_rr: f64,
    /// Air density `rho` (kg/m^3).
    pub rho: f64,
    /// Drag coefficient `C_d` (-).
    pub c_d: f64,
    /// Frontal area `A` (m^2).
    pub area: f64,
    /// Gravitational acceleration `g` (m/s^2).
    pub gravity: f64,
}

impl Default for DrivelineParams {
    fn default() -> Self {
        Self {
            table_1: Parameters::TABLE_1,
            j_e: 0.17,
            k_c: 300.0,
            b_c: 2.0,
            i_t: 1.028,
            i_f: 4.067,
            j_w: 0.085,
            mass: 1428.0,
            r_w: 0.307,
            c_rr: 0.013,
            rho: 1.225,
            c_d: 0.30,
            area: 2.26,
            gravity: 9.81,
        }
    }
}

impl DrivelineParams {
    /// Checks that every value is finite and positive (non-negative for the dampings and the
    /// road-load coefficients).
    ///
    /// # Errors
    /// The first offending field.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.table_1.validate()?;
        let fields = [
            ("j_e", self.j_e, true),
            ("k_c", self.k_c, true),
            ("b_c", self.b_c, false),
            ("i_t", self.i_t, true),
            ("i_f", self.i_f, true),
            ("j_w", self.j_w, false),
            ("mass", self.mass, true),
            ("r_w", self.r_w, true),
            ("c_rr", self.c_rr, false),
            ("rho", self.rho, false),
            ("c_d", self.c_d, false),
            ("area", self.area, false),
            ("gravity", self.gravity, false),
        ];
        for (name, value, strictly) in fields {
            if !value.is_finite() {
                return Err(ModelError::NonFinite {
                    field: name.into(),
                    value,
                });
            }
            if value < 0.0 || (strictly && value == 0.0) {
                return Err(ModelError::NotPositive {
                    field: name.into(),
                    value,
                    strictly,
                });
            }
        }
        Ok(())
    }

    /// The load inertia referred to the output shaft, `(4 J_w + m r_w^2) / i_f^2` (kg m^2).
    pub fn j_load(&self) -> f64 {
        (4.0 * self.j_w + self.mass * self.r_w * self.r_w) / (self.i_f * self.i_f)
    }

    /// Vehicle speed (m/s) at the load speed `w_l` (output-shaft scale) (rad/s).
    pub fn vehicle_speed(&self, w_l: f64) -> f64 {
        self.r_w * w_l / self.i_f
    }

    /// The road-load torque on the output shaft at load speed `w_l`:
    /// `r_w (C_rr m g + rho C_d A v |v| / 2) / i_f` (N m).
    #[inline]
    pub fn road_torque(&self, w_l: f64) -> f64 {
        let v = self.vehicle_speed(w_l);
        self.r_w
            * (self.c_rr * self.mass * self.gravity
                + 0.5 * self.rho * self.c_d * self.area * v * v.abs())
            / self.i_f
    }

    /// `d T_r / d w_l` at `w_l`: the linearised aero drag `rho C_d A |v| r_w^2 / i_f^2`
    /// (N m s/rad).
    pub fn road_damping(&self, w_l: f64) -> f64 {
        let v = self.vehicle_speed(w_l);
        self.rho * self.c_d * self.area * v.abs() * self.r_w * self.r_w / (self.i_f * self.i_f)
    }
}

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
    fn tuning(&self) -> Option<&Tuning> {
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
    params: DrivelineParams,
    op: OperatingPoint,
    ripple_amplitude: f64,
    ripple_omega: f64,
    control: Control,
    delays: Vec<f64>,
    // Cached coefficients of the right-hand side.
    j_load: f64,
}

/// The paper's case: the 40 Hz firing-order ripple of a 4-cylinder at 1200 rpm.
pub const RIPPLE_HZ: f64 = 40.0;
/// The output-shaft speed of the operating point (rpm).
pub const OUTPUT_RPM: f64 = 1170.0;
/// The assumed ripple amplitude (N m) (see `docs/driveline.md`).
pub const RIPPLE_AMPLITUDE: f64 = 30.0;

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

    /// The linearisation about the operating point, with the DR's feedback on (`dr_on`, using
    /// the tuning of the control) or off (`u = 0`). States are deviations from
    /// [`OperatingPoint::state`]; with the DR off (or no tuning) there is no delayed term.
    pub fn linear_system(&self, dr_on: bool) -> LinearDelaySystem {
        let (a0, a1) = self.matrices(dr_on);
        let delayed = match (dr_on, self.control.tuning()) {
            (true, Some(t)) => vec![DelayedTerm {
                tau: t.tau,
                matrix: a1,
            }],
            _ => vec![],
        };
        LinearDelaySystem::new(a0, delayed)
            .expect("validated parameters give finite square matrices")
    }

    /// `A0` and `A1` of the linearisation (see [`Driveline::linear_system`]).
    pub fn matrices(&self, dr_on: bool) -> (DMatrix<f64>, DMatrix<f64>) {
        let p = &self.params;
        let Parameters {
            k_a,
            b_a,
            j_a,
            k_1,
            b_1,
            j_1,
        } = p.table_1;
        let (g_p, g_v) = match (dr_on, self.control.tuning()) {
            (true, Some(t)) => (t.g_p, t.g_v),
            _ => (0.0, 0.0),
        };
        let (i_t, k_c, b_c, j_e) = (p.i_t, p.k_c, p.b_c, p.j_e);
        let c_aero = self.op.road_damping;
        let mut a0 = DMatrix::zeros(DIM, DIM);
        let mut a1 = DMatrix::zeros(DIM, DIM);
        // phi_c' = w_e - i_t w_1
        a0[(PHI_C, W_E)] = 1.0;
        a0[(PHI_C, W_1)] = -i_t;
        // J_e w_e' = -T_c
        a0[(W_E, PHI_C)] = -k_c / j_e;
        a0[(W_E, W_E)] = -b_c / j_e;
        a0[(W_E, W_1)] = b_c * i_t / j_e;
        // J_1 w_1' = i_t T_c - T_s + (k_a - g_p) th_r + b_a w_r - g_v w_r(t - tau)
        let row_1 = [
            (PHI_C, i_t * k_c),
            (W_E, i_t * b_c),
            (W_1, -(i_t * i_t * b_c + b_1)),
            (PHI_1, -k_1),
            (W_L, b_1),
            (TH_R, k_a - g_p),
            (W_R, b_a),
        ];
        for &(j, v) in &row_1 {
            a0[(W_1, j)] = v / j_1;
        }
        a1[(W_1, W_R)] = -g_v / j_1;
        // phi_1' = w_1 - w_L
        a0[(PHI_1, W_1)] = 1.0;
        a0[(PHI_1, W_L)] = -1.0;
        // J_load w_L' = T_s - c_aero w_L
        a0[(W_L, W_1)] = b_1 / self.j_load;
        a0[(W_L, PHI_1)] = k_1 / self.j_load;
        a0[(W_L, W_L)] = -(b_1 + c_aero) / self.j_load;
        // th_r' = w_r
        a0[(TH_R, W_R)] = 1.0;
        // w_r' = (-(k_a - g_p) th_r - b_a w_r + g_v w_r(t - tau)) / J_a - w_1'
        for &(j, v) in &row_1 {
            a0[(W_R, j)] = -v / j_1;
        }
        a0[(W_R, TH_R)] -= (k_a - g_p) / j_a;
        a0[(W_R, W_R)] -= b_a / j_a;
        a1[(W_R, W_R)] = g_v / j_a + g_v / j_1;
        (a0, a1)
    }

    /// The input vector of the ripple torque, `B = e_{w_e} / J_e`.
    pub fn forcing_vector(&self) -> Vec<f64> {
        let mut b = vec![0.0; DIM];
        b[W_E] = 1.0 / self.params.j_e;
        b
    }

    /// The complex steady-state response `X(j w) = M(j w)^{-1} B` of the linearisation's state
    /// to a unit ripple `e^{j w t}` (N m), DR on or off; `None` when `M(j w)` is singular.
    pub fn frequency_response(&self, omega: f64, dr_on: bool) -> Option<Vec<Complex64>> {
        let m = self
            .linear_system(dr_on)
            .characteristic_matrix(Complex64::new(0.0, omega));
        let b = DVector::from_iterator(DIM, self.forcing_vector().into_iter().map(Complex64::from));
        m.lu().solve(&b).map(|x| x.iter().copied().collect())
    }

    /// Simulates from the operating point (constant history) from `t = 0` to `t_end` with the
    /// RK4-Hermite integrator and step `dt`; a switch-on time inside `(0, t_end)` is a segment
    /// boundary (the second segment's history is the first segment), so that no RK4 step
    /// straddles the switch. Samples every step.
    ///
    /// # Errors
    /// Invalid options (e.g. a step larger than the delay), blow-up.
    pub fn simulate(&self, t_end: f64, dt: f64) -> Result<Run, IntegratorError> {
        let rk4 = integrator_by_name("rk4-hermite")?;
        let options = IntegratorOptions {
            dt,
            output: Output::Every(1),
            ..IntegratorOptions::default()
        };
        let history = History::constant(self.op.state.to_vec());
        match self.control {
            Control::SwitchedOn { t_on, .. } if t_on > 0.0 && t_on < t_end => {
                let off = Segment {
                    model: self,
                    dr_on: false,
                };
                let first = rk4.integrate(&off, &history, 0.0, t_on, &options)?;
                let on = Segment {
                    model: self,
                    dr_on: true,
                };
                let second = rk4.integrate(
                    &on,
                    &History::from_trajectory(first.clone()),
                    t_on,
                    t_end,
                    &options,
                )?;
                Ok(Run {
                    trajectory: concatenate(&first, &second)?,
                    counts: add_counts(first.counts(), second.counts()),
                })
            }
            _ => {
                let trajectory = rk4.integrate(self, &history, 0.0, t_end, &options)?;
                Ok(Run {
                    counts: trajectory.counts(),
                    trajectory,
                })
            }
        }
    }

    #[inline]
    fn rhs_with(&self, t: f64, x: &[f64], w_r_delayed: f64, dr_on: bool, dx: &mut [f64]) {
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

/// One segment of a switched simulation: the DR fixed on or off.
struct Segment<'a> {
    model: &'a Driveline,
    dr_on: bool,
}

impl DdeSystem for Segment<'_> {
    fn dim(&self) -> usize {
        DIM
    }

    fn delays(&self) -> &[f64] {
        &self.model.delays
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], delayed: &[&[f64]], dx: &mut [f64]) {
        let w_r_delayed = delayed.first().map_or(0.0, |d| d[W_R]);
        self.model.rhs_with(t, x, w_r_delayed, self.dr_on, dx);
    }
}

/// `first` followed by `second` (whose first sample, at the joint, is dropped).
fn concatenate(first: &Trajectory, second: &Trajectory) -> Result<Trajectory, IntegratorError> {
    let n = first.dim();
    let mut times = first.times().to_vec();
    let mut states = first.states().to_vec();
    let mut derivatives: Vec<f64> = (0..first.len())
        .flat_map(|i| first.derivative(i).to_vec())
        .collect();
    for i in 1..second.len() {
        times.push(second.times()[i]);
        states.extend_from_slice(second.state(i));
        derivatives.extend_from_slice(second.derivative(i));
    }
    Trajectory::from_samples(n, times, states, derivatives)
}

fn add_counts(a: Counts, b: Counts) -> Counts {
    Counts {
        rhs_evaluations: a.rhs_evaluations + b.rhs_evaluations,
        steps: a.steps + b.steps,
        rejected_steps: a.rejected_steps + b.rejected_steps,
        fixed_point_iterations: a.fixed_point_iterations + b.fixed_point_iterations,
        peak_history_steps: a.peak_history_steps.max(b.peak_history_steps),
    }
}

/// A simulation: the samples and the work done.
#[derive(Debug, Clone)]
pub struct Run {
    /// The samples (absolute states, every step).
    pub trajectory: Trajectory,
    /// The work of all segments together.
    pub counts: Counts,
}

/// The least-squares amplitude of the component at `omega` of the samples `(t_i, y_i)`, fitted
/// together with an offset and a linear drift: `y ~ c0 + c1 t + a cos(w t) + b sin(w t)`;
/// returns `(a, b)`, so that the amplitude is `hypot(a, b)`.
///
/// # Panics
/// Fewer than four samples.
pub fn harmonic_fit(times: &[f64], values: &[f64], omega: f64) -> (f64, f64) {
    assert!(times.len() >= 4 && times.len() == values.len());
    let t_mid = 0.5 * (times[0] + times[times.len() - 1]);
    let mut ata = nalgebra::Matrix4::<f64>::zeros();
    let mut aty = nalgebra::Vector4::<f64>::zeros();
    for (&t, &y) in times.iter().zip(values) {
        let row = nalgebra::Vector4::new(1.0, t - t_mid, (omega * t).cos(), (omega * t).sin());
        ata += row * row.transpose();
        aty += row * y;
    }
    let c = ata
        .lu()
        .solve(&aty)
        .unwrap_or_else(nalgebra::Vector4::zeros);
    (c[2], c[3])
}
