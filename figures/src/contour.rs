//! Zero-level curves of a function sampled on a grid (marching squares), as polylines with NaN
//! separators ready for [`crate::plot::Series::line`].

use std::collections::HashMap;

/// A cell edge: horizontal `(i, j)-(i+1, j)` or vertical `(i, j)-(i, j+1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Edge {
    H(usize, usize),
    V(usize, usize),
}

/// The curves `f = 0` of `f` sampled at `values[j * xs.len() + i] = f(xs[i], ys[j])`.
///
/// Each grid cell whose corners change sign contributes one segment (two for a saddle, resolved
/// by the mean of the corners); the crossing on a cell edge is located by linear interpolation
/// between the edge's two samples. Segments sharing an edge are joined into polylines, which are
/// returned one after the other separated by a `(NaN, NaN)` point (a gap for a line series).
pub fn zero_contour(xs: &[f64], ys: &[f64], values: &[f64]) -> Vec<(f64, f64)> {
    let nx = xs.len();
    assert_eq!(values.len(), nx * ys.len(), "one value per grid point");
    let f = |i: usize, j: usize| values[j * nx + i];
    let point = |e: Edge| -> (f64, f64) {
        let ((i0, j0), (i1, j1)) = match e {
            Edge::H(i, j) => ((i, j), (i + 1, j)),
            Edge::V(i, j) => ((i, j), (i, j + 1)),
        };
        let (a, b) = (f(i0, j0), f(i1, j1));
        let t = a / (a - b);
        (
            xs[i0] + t * (xs[i1] - xs[i0]),
            ys[j0] + t * (ys[j1] - ys[j0]),
        )
    };
    let mut segments: Vec<(Edge, Edge)> = Vec::new();
    for j in 0..ys.len().saturating_sub(1) {
        for i in 0..nx.saturating_sub(1) {
            let v = [f(i, j), f(i + 1, j), f(i + 1, j + 1), f(i, j + 1)];
            if v.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let pos = v.map(|x| x >= 0.0);
            // Edges counter-clockwise: bottom, right, top, left (edge k joins corners k, k+1).
            let e = [
                Edge::H(i, j),
                Edge::V(i + 1, j),
                Edge::H(i, j + 1),
                Edge::V(i, j),
            ];
            let crossed: Vec<usize> = (0..4).filter(|&k| pos[k] != pos[(k + 1) % 4]).collect();
            match crossed.len() {
                2 => segments.push((e[crossed[0]], e[crossed[1]])),
                4 => {
                    // Centre on corner 0's side: corners 0 and 2 connect, the curves cut off
                    // corners 1 (edges 0, 1) and 3 (edges 2, 3); otherwise corners 0 and 2.
                    let centre = v.iter().sum::<f64>() / 4.0;
                    if (centre >= 0.0) == pos[0] {
                        segments.push((e[0], e[1]));
                        segments.push((e[2], e[3]));
                    } else {
                        segments.push((e[3], e[0]));
                        segments.push((e[1], e[2]));
                    }
                }
                _ => {}
            }
        }
    }
    // Join segments that share an edge into polylines.
    let mut at: HashMap<Edge, Vec<usize>> = HashMap::new();
    for (k, &(a, b)) in segments.iter().enumerate() {
        at.entry(a).or_default().push(k);
        at.entry(b).or_default().push(k);
    }
    let mut used = vec![false; segments.len()];
    let mut out = Vec::new();
    let next_from = |edge: Edge, used: &[bool]| -> Option<usize> {
        at.get(&edge)?.iter().copied().find(|&k| !used[k])
    };
    for start in 0..segments.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let (a, b) = segments[start];
        let mut chain = std::collections::VecDeque::from([a, b]);
        // Extend forward from b, then backward from a.
        for forward in [true, false] {
            loop {
                let end = if forward {
                    *chain.back().unwrap()
                } else {
                    chain[0]
                };
                let Some(k) = next_from(end, &used) else {
                    break;
                };
                used[k] = true;
                let (p, q) = segments[k];
                let other = if p == end { q } else { p };
                if forward {
                    chain.push_back(other);
                } else {
                    chain.push_front(other);
                }
            }
        }
        out.extend(chain.into_iter().map(point));
        out.push((f64::NAN, f64::NAN));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_unit_circle_is_one_closed_curve_within_the_grid_step() {
        let xs: Vec<f64> = (0..81).map(|i| -2.0 + 0.05 * i as f64).collect();
        let ys = xs.clone();
        let v: Vec<f64> = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| x * x + y * y - 1.0))
            .collect();
        let pts = zero_contour(&xs, &ys, &v);
        assert_eq!(
            pts.iter().filter(|p| p.0.is_nan()).count(),
            1,
            "one polyline"
        );
        let finite: Vec<_> = pts.iter().filter(|p| p.0.is_finite()).collect();
        assert!(finite.len() > 100);
        assert_eq!(finite.first(), finite.last(), "closed");
        for p in finite {
            assert!(((p.0 * p.0 + p.1 * p.1).sqrt() - 1.0).abs() < 0.01);
        }
    }
}
