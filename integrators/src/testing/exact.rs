//! Exact solutions: the closed form of `x' = -x(t - 1)`, `x = 1` before 0, by the method of
//! steps done by hand in exact rational arithmetic.
//!
//! On `[k - 1, k]` the solution is a polynomial `p_k(u)`, `u = t - (k - 1)`, with
//! `p_k(u) = p_{k-1}(1) - int_0^u p_{k-1}(v) dv`, `p_0 = 1` (Bellman & Cooke, *Differential-
//! Difference Equations*, 1963, the method of steps): `p_1 = 1 - u`, `p_2 = -u + u^2/2`, ...
//! Its degree is `k`: a method whose steps are exact on polynomials of degree `p` reproduces the
//! first `p` pieces to rounding.

/// Exact rational arithmetic (i128) for the closed form of `x' = -x(t - 1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rational {
    /// The numerator.
    pub num: i128,
    /// The denominator, positive.
    pub den: i128,
}

fn gcd(a: i128, b: i128) -> i128 {
    if b == 0 {
        a.abs()
    } else {
        gcd(b, a % b)
    }
}

impl Rational {
    /// `num / den` in lowest terms; panics for `den = 0` (a test oracle, not user input).
    pub fn new(num: i128, den: i128) -> Self {
        assert!(den != 0);
        let g = gcd(num, den).max(1);
        let s = if den < 0 { -1 } else { 1 };
        Self {
            num: s * num / g,
            den: s * den / g,
        }
    }
    /// The integer `n`.
    pub fn int(n: i128) -> Self {
        Self::new(n, 1)
    }
    /// The sum.
    #[allow(clippy::should_implement_trait)]
    pub fn add(self, o: Self) -> Self {
        Self::new(self.num * o.den + o.num * self.den, self.den * o.den)
    }
    /// The negative.
    #[allow(clippy::should_implement_trait)]
    pub fn neg(self) -> Self {
        Self::new(-self.num, self.den)
    }
    /// Divided by the integer `k`.
    pub fn div_int(self, k: i128) -> Self {
        Self::new(self.num, self.den * k)
    }
    /// The nearest `f64` (num and den rounded first).
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }
}

/// The pieces `p_k(u)`, `u = t - (k - 1) in [0, 1]`, of the solution of `x' = -x(t - 1)`,
/// `x = 1` on `[-1, 0]`, on `[k - 1, k]`, `k = 1..=pieces`, with exact rational coefficients
/// (ascending powers of `u`), by the method of steps done by hand:
/// `p_k(u) = p_{k-1}(1) - int_0^u p_{k-1}(v) dv`, `p_0 = 1`.
pub fn neg_delay_pieces(pieces: usize) -> Vec<Vec<Rational>> {
    let mut prev = vec![Rational::int(1)];
    let mut out = Vec::new();
    for _ in 0..pieces {
        let at_one = prev.iter().fold(Rational::int(0), |acc, &c| acc.add(c));
        let mut p = vec![at_one];
        for (j, &c) in prev.iter().enumerate() {
            p.push(c.neg().div_int(j as i128 + 1));
        }
        out.push(p.clone());
        prev = p;
    }
    out
}

/// Evaluates the closed form of `x' = -x(t - 1)` at `t` in `[-inf, pieces.len()]`.
pub fn neg_delay_exact(pieces: &[Vec<Rational>], t: f64) -> f64 {
    if t <= 0.0 {
        return 1.0;
    }
    let k = (t.ceil() as usize).clamp(1, pieces.len());
    let u = t - (k - 1) as f64;
    pieces[k - 1]
        .iter()
        .rev()
        .fold(0.0, |acc, c| acc * u + c.to_f64())
}
