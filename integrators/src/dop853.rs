//! The method of steps with Dormand and Prince's 8th-order pair "DOP853" and its 7th-order
//! continuous extension.
//!
//! # Method
//! The step engine of [`crate::method_of_steps`] (breakpoints stepped onto exactly, the step
//! never above the smallest delay, delayed values from the continuous extension of the computed
//! past) with the explicit Runge-Kutta method of order 8 of Prince & Dormand (*J. Comput. Appl.
//! Math.* 7, 1981) in the form of Hairer's `DOP853` code (Hairer, Norsett & Wanner, *Solving
//! Ordinary Differential Equations I*, 2nd ed., §II.10): twelve stages, the first same as the
//! last, so twelve new evaluations per step, plus three evaluated after acceptance for the
//! continuous extension of order 7, `x(t_n + theta h) = r1 + theta (r2 + (1-theta) (r3 +
//! theta (r4 + (1-theta) (r5 + theta (r6 + (1-theta) (r7 + theta r8))))))`: fifteen per accepted
//! step. The interpolation error `O(h^8)` of the delayed values enters a step multiplied by `h`,
//! so the global order stays 8 (Bellen & Zennaro, *Numerical Methods for Delay Differential
//! Equations*, OUP 2003, on continuous extensions of one-step methods).
//!
//! Breakpoints `t0 + sum_k m_k tau_k` are stepped onto up to `sum_k m_k <=
//! max(`[`IntegratorOptions::breakpoint_order`]`, 7)`: a jump in the derivative of order
//! `m + 1 <= 8` inside a step would spoil the local error `O(h^9)`.
//!
//! Error control (as `DOP853`): with the 5th- and 3rd-order embedded estimates `e5`, `e3`, the
//! sums `s5 = sum_i (e5_i / sk_i)^2`, `s3 = sum_i (e3_i / sk_i)^2`,
//! `sk_i = atol + rtol max(|x_n,i|, |x_{n+1},i|)`, the norm is `err = h s5 / sqrt(n (s5 + 0.01
//! s3))`; a step is accepted when `err <= 1`; `h_new = h * clamp(0.9 err^(-1/8), 1/3, 6)`.
//!
//! Cost: per accepted step fifteen right-hand side evaluations, one delayed dense evaluation
//! (an 8-term Horner) per delay and stage, found by a cursor that walks with `t - tau`.

// The coefficients are quoted with the digits of the published code; rounding them to f64 is the
// compiler's job.
#![allow(clippy::excessive_precision)]

use crate::method_of_steps::{alternating_horner, integrate_pair, Pair};
use crate::{
    Counts, DdeIntegrator, DdeSystem, History, IntegratorError, IntegratorOptions, SampleSink,
    Trajectory,
};

/// The method of steps with DOP853; see the [module documentation](self).
#[derive(Debug, Clone, Copy, Default)]
pub struct MethodOfStepsDop853;

/// The DOP853 pair (coefficients of Hairer's `dop853.f`).
pub(crate) struct Dop853;

/// The 5th-order error weights over `k_1 .. k_12`.
const E5: [f64; 12] = [
    0.1312004499419488073250102996e-1,
    0.0,
    0.0,
    0.0,
    0.0,
    -0.1225156446376204440720569753e1,
    -0.4957589496572501915214079952,
    0.1664377182454986536961530415e1,
    -0.3503288487499736816886487290,
    0.3341791187130174790297318841,
    0.8192320648511571246570742613e-1,
    -0.2235530786388629525884427845e-1,
];
/// The weights of the embedded 3rd-order solution over `k_1 .. k_12`.
const BHAT3: [f64; 12] = [
    0.244094488188976377952755905512,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.733846688281611857341361741547,
    0.0,
    0.0,
    0.220588235294117647058823529412e-1,
];

impl Pair for Dop853 {
    const ORDER: u32 = 8;
    const STAGES: usize = 13;
    const EXTRA: usize = 3;
    const NCOEF: usize = 8;
    const C: &'static [f64] = &[
        0.0,
        5.26001519587677318785587544488e-2,
        7.89002279381515978178381316732e-2,
        0.118350341907227396726757197510,
        0.281649658092772603273242802490,
        1.0 / 3.0,
        0.25,
        4.0 / 13.0,
        127.0 / 195.0,
        0.6,
        6.0 / 7.0,
        1.0,
        1.0,
        0.1,
        0.2,
        7.0 / 9.0,
    ];
    const A: &'static [&'static [f64]] = &[
        &[],
        &[5.26001519587677318785587544488e-2],
        &[
            1.97250569845378994544595329183e-2,
            5.91751709536136983633785987549e-2,
        ],
        &[
            2.95875854768068491816892993775e-2,
            0.0,
            8.87627564304205475450678981324e-2,
        ],
        &[
            2.41365134159266685502369798665e-1,
            0.0,
            -8.84549479328286085344864962717e-1,
            9.24834003261792003115737966543e-1,
        ],
        &[
            3.7037037037037037037037037037e-2,
            0.0,
            0.0,
            1.70828608729473871279604482173e-1,
            1.25467687566822425016691814123e-1,
        ],
        &[
            3.7109375e-2,
            0.0,
            0.0,
            1.70252211019544039314978060272e-1,
            6.02165389804559606850219397283e-2,
            -1.7578125e-2,
        ],
        &[
            3.70920001185047927108779319836e-2,
            0.0,
            0.0,
            1.70383925712239993810214054705e-1,
            1.07262030446373284651809199168e-1,
            -1.53194377486244017527936158236e-2,
            8.27378916381402288758473766002e-3,
        ],
        &[
            6.24110958716075717114429577812e-1,
            0.0,
            0.0,
            -3.36089262944694129406857109825,
            -8.68219346841726006818189891453e-1,
            2.75920996994467083049415600797e1,
            2.01540675504778934086186788979e1,
            -4.34898841810699588477366255144e1,
        ],
        &[
            4.77662536438264365890433908527e-1,
            0.0,
            0.0,
            -2.48811461997166764192642586468,
            -5.90290826836842996371446475743e-1,
            2.12300514481811942347288949897e1,
            1.52792336328824235832596922938e1,
            -3.32882109689848629194453265587e1,
            -2.03312017085086261358222928593e-2,
        ],
        &[
            -9.3714243008598732571704021658e-1,
            0.0,
            0.0,
            5.18637242884406370830023853209,
            1.09143734899672957818500254654,
            -8.14978701074692612513997267357,
            -1.85200656599969598641566180701e1,
            2.27394870993505042818970056734e1,
            2.49360555267965238987089396762,
            -3.0467644718982195003823669022,
        ],
        &[
            2.27331014751653820792359768449,
            0.0,
            0.0,
            -1.05344954667372501984066689879e1,
            -2.00087205822486249909675718444,
            -1.79589318631187989172765950534e1,
            2.79488845294199600508499808837e1,
            -2.85899827713502369474065508674,
            -8.87285693353062954433549289258,
            1.23605671757943030647266201528e1,
            6.43392746015763530355970484046e-1,
        ],
        &[
            5.42937341165687622380535766363e-2,
            0.0,
            0.0,
            0.0,
            0.0,
            4.45031289275240888144113950566,
            1.89151789931450038304281599044,
            -5.8012039600105847814672114227,
            3.1116436695781989440891606237e-1,
            -1.52160949662516078556178806805e-1,
            2.01365400804030348374776537501e-1,
            4.47106157277725905176885569043e-2,
        ],
        &[
            5.61675022830479523392909219681e-2,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            2.53500210216624811088794765333e-1,
            -2.46239037470802489917441475441e-1,
            -1.24191423263816360469010140626e-1,
            1.5329179827876569731206322685e-1,
            8.20105229563468988491666602057e-3,
            7.56789766054569976138603589584e-3,
            -8.298e-3,
        ],
        &[
            3.18346481635021405060768473261e-2,
            0.0,
            0.0,
            0.0,
            0.0,
            2.83009096723667755288322961402e-2,
            5.35419883074385676223797384372e-2,
            -5.49237485713909884646569340306e-2,
            0.0,
            0.0,
            -1.08347328697249322858509316994e-4,
            3.82571090835658412954920192323e-4,
            -3.40465008687404560802977114492e-4,
            1.41312443674632500278074618366e-1,
        ],
        &[
            -4.28896301583791923408573538692e-1,
            0.0,
            0.0,
            0.0,
            0.0,
            -4.69762141536116384314449447206,
            7.68342119606259904184240953878,
            4.06898981839711007970213554331,
            3.56727187455281109270669543021e-1,
            0.0,
            0.0,
            0.0,
            -1.39902416515901462129418009734e-3,
            2.9475147891527723389556272149,
            -9.15095847217987001081870187138,
        ],
    ];
    const D: &'static [&'static [f64]] = &[
        &[
            -0.84289382761090128651353491142e1,
            0.0,
            0.0,
            0.0,
            0.0,
            0.56671495351937776962531783590,
            -0.30689499459498916912797304727e1,
            0.23846676565120698287728149680e1,
            0.21170345824450282767155149946e1,
            -0.87139158377797299206789907490,
            0.22404374302607882758541771650e1,
            0.63157877876946881815570249290,
            -0.88990336451333310820698117400e-1,
            0.18148505520854727256656404962e2,
            -0.91946323924783554000451984436e1,
            -0.44360363875948939664310572000e1,
        ],
        &[
            0.10427508642579134603413151009e2,
            0.0,
            0.0,
            0.0,
            0.0,
            0.24228349177525818288430175319e3,
            0.16520045171727028198505394887e3,
            -0.37454675472269020279518312152e3,
            -0.22113666853125306036270938578e2,
            0.77334326684722638389603898808e1,
            -0.30674084731089398182061213626e2,
            -0.93321305264302278729567221706e1,
            0.15697238121770843886131091075e2,
            -0.31139403219565177677282850411e2,
            -0.93529243588444783865713862664e1,
            0.35816841486394083752465898540e2,
        ],
        &[
            0.19985053242002433820987653617e2,
            0.0,
            0.0,
            0.0,
            0.0,
            -0.38703730874935176555105901742e3,
            -0.18917813819516756882830838328e3,
            0.52780815920542364900561016686e3,
            -0.11573902539959630126141871134e2,
            0.68812326946963000169666922661e1,
            -0.10006050966910838403183860980e1,
            0.77771377980534432092869265740,
            -0.27782057523535084065932004339e1,
            -0.60196695231264120758267380846e2,
            0.84320405506677161018159903784e2,
            0.11992291136182789328035130030e2,
        ],
        &[
            -0.25693933462703749003312586129e2,
            0.0,
            0.0,
            0.0,
            0.0,
            -0.15418974869023643374053993627e3,
            -0.23152937917604549567536039109e3,
            0.35763911791061412378285349910e3,
            0.93405324183624310003907691704e2,
            -0.37458323136451633156875139351e2,
            0.10409964950896230045147246184e3,
            0.29840293426660503123344363579e2,
            -0.43533456590011143754432175058e2,
            0.96324553959188282948394950600e2,
            -0.39177261675615439165231486172e2,
            -0.14972683625798562581422125276e3,
        ],
    ];
    const EXPO1: f64 = 1.0 / 8.0;
    const BETA: f64 = 0.0;
    const SAFE: f64 = 0.9;
    const FAC_MIN: f64 = 1.0 / 3.0;
    const FAC_MAX: f64 = 6.0;
    const MIN_BREAKPOINT_ORDER: usize = 7;

    #[inline(always)]
    fn dense_eval(r: &[f64], dim: usize, theta: f64, out: &mut [f64]) {
        alternating_horner::<8>(r, dim, theta, out);
    }

    #[inline]
    fn error_norm(k: &[f64], dim: usize, h: f64, scale: &[f64]) -> f64 {
        let b = Self::A[12];
        let (mut s5, mut s3) = (0.0, 0.0);
        for (i, s) in scale.iter().enumerate().take(dim) {
            let (mut e5, mut e3) = (0.0, 0.0);
            for j in 0..12 {
                let kv = k[j * dim + i];
                e5 += E5[j] * kv;
                e3 += (b[j] - BHAT3[j]) * kv;
            }
            s5 += (e5 / s) * (e5 / s);
            s3 += (e3 / s) * (e3 / s);
        }
        let mut deno = s5 + 0.01 * s3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        h.abs() * s5 / (dim as f64 * deno).sqrt()
    }
}

impl DdeIntegrator for MethodOfStepsDop853 {
    fn name(&self) -> &'static str {
        "method-of-steps-dop853"
    }

    fn order(&self) -> u32 {
        Dop853::ORDER
    }

    fn is_adaptive(&self) -> bool {
        true
    }

    fn integrate(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &IntegratorOptions,
    ) -> Result<Trajectory, IntegratorError> {
        let mut traj = Trajectory::empty(system.dim(), self.name());
        let counts = self.integrate_into(system, history, t0, t_end, options, &mut traj)?;
        traj.set_counts(counts);
        Ok(traj)
    }

    fn integrate_into(
        &self,
        system: &dyn DdeSystem,
        history: &History,
        t0: f64,
        t_end: f64,
        options: &IntegratorOptions,
        sink: &mut dyn SampleSink,
    ) -> Result<Counts, IntegratorError> {
        integrate_pair::<Dop853>(system, history, t0, t_end, options, sink)
    }
}
