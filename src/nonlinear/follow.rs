//! Following an equilibrium along a parameter (natural continuation): at each value Newton starts
//! from the secant prediction through the two previous equilibria (the previous one at the
//! second point, the file's guess at the first), so that a sweep stays on one branch and needs
//! few iterations (Allgower & Georg, *Introduction to Numerical Continuation Methods*, SIAM 2003,
//! ch. 2). Turning points (folds), where the branch turns back in the parameter, are not
//! passed: Newton fails there, and that point's result is the error.

use super::error::NonlinearError;
use super::file::NonlinearProblem;
use super::linearise::Linearisation;

/// The equilibrium and linearisation at each of `values` of parameter `name`, in order; a point
/// that fails does not stop the others (the next one restarts from the last success).
pub fn follow(
    problem: &NonlinearProblem,
    name: &str,
    values: &[f64],
) -> Vec<Result<Linearisation, NonlinearError>> {
    let mut out = Vec::with_capacity(values.len());
    let mut previous: Vec<(f64, Vec<f64>)> = Vec::new();
    for &v in values {
        let guess = match previous.as_slice() {
            [.., (v1, x1), (v2, x2)] if v2 != v1 => {
                let r = (v - v2) / (v2 - v1);
                x2.iter().zip(x1).map(|(b, a)| b + r * (b - a)).collect()
            }
            [.., (_, x)] => x.clone(),
            [] => problem.guess.clone(),
        };
        let result = problem
            .with_parameter(name, v, Some(&guess))
            .and_then(|p| p.linearise());
        if let Ok(lin) = &result {
            previous.push((v, lin.equilibrium.state.clone()));
            if previous.len() > 2 {
                previous.remove(0);
            }
        } else if previous.len() > 1 {
            // No secant across a failed point: restart from the last success alone.
            previous.remove(0);
        }
        out.push(result);
    }
    out
}
