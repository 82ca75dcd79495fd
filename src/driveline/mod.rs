//! A vehicle driveline in 4th gear with a torsional delayed resonator (DR) on the output shaft:
//! the model behind the paper's Figs. 7-8 (section 4.2), which the paper does not print
//! (it cites Kiencke & Nielsen, *Automotive Control Systems*, its ref. \[18\]). Parameters and their
//! sources are in `docs/driveline.md` and [`params`].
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
//!
//! Files: [`params`] (parameters with their sources, the paper's case), [`model`] (operating
//! point, control, right-hand side), [`linearisation`] (`A0`, `A1`, `B`, frequency response),
//! [`switched`] (the simulation with the DR switched on); the 40 Hz amplitudes are measured by
//! [`crate::harmonic::harmonic_fit`].

pub mod linearisation;
pub mod model;
pub mod params;
pub mod switched;

pub use crate::harmonic::harmonic_fit;
pub use model::{operating_point, Control, Driveline, OperatingPoint};
pub use params::{DrivelineParams, OUTPUT_RPM, RAD_S_TO_RPM, RIPPLE_AMPLITUDE, RIPPLE_HZ};
pub use switched::Run;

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
