//! The driveline's physical parameters with their sources (the table of `docs/driveline.md`,
//! section 2) and the paper's operating case: the 40 Hz ripple at 1170 rpm output-shaft speed.
//!
//! The absorber and the output shaft are the paper's Table 1 ([`crate::params`]); the engine,
//! clutch, gearbox, final drive, wheels and vehicle follow Kiencke & Nielsen, *Automotive
//! Control Systems* (the paper's ref. \[18\]) with typical passenger-car values; the road load is
//! Gillespie's (*Fundamentals of Vehicle Dynamics*, road loads). Values marked as assumptions
//! are ours and justified in `docs/driveline.md`.

use std::f64::consts::PI;

use crate::error::ModelError;
use crate::params::Parameters;

/// rad/s to rpm.
pub const RAD_S_TO_RPM: f64 = 60.0 / (2.0 * PI);

/// The paper's case: the 40 Hz firing-order ripple of a 4-cylinder at 1200 rpm.
pub const RIPPLE_HZ: f64 = 40.0;
/// The output-shaft speed of the operating point (rpm).
pub const OUTPUT_RPM: f64 = 1170.0;
/// The assumed ripple amplitude (N m) (see `docs/driveline.md`).
pub const RIPPLE_AMPLITUDE: f64 = 30.0;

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
