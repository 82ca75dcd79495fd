//! Shards of a study for a batch scheduler: `--shard K/N` computes the `K`-th of `N` interleaved
//! parts (1-based), and `merge` joins the parts into the output of the unsharded run, bit for
//! bit.
//!
//! A sweep is sharded by warm-start chunks (chunk `c` of [`crate::study::sweep::SweepOptions::chunk_size`]
//! consecutive grid indices belongs to part `c mod N + 1`), a chart by grid rows (row `j` to part
//! `j mod N + 1`): the units within which points are warm-started, so that every point is
//! computed exactly as in the unsharded run. A part stores its points with each `f64` as its bit
//! pattern (`f64::to_bits`), so nothing is lost in decimal; `merge` checks that the parts come
//! from one study and cover it once, then does what the unsharded run does after its grid (the
//! interval ends, the boundary tracing) and prints the same JSON.

use num_complex::Complex64;
use serde_json::{json, Value};
use thiserror::Error;

use crate::study::sweep::Point;

/// `K/N`: the `K`-th of `N` parts, `1 <= K <= N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which part, from 1.
    pub k: usize,
    /// How many parts.
    pub n: usize,
}

/// A bad `--shard` or a set of parts that does not make one study.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ShardError {
    /// `--shard` is not `K/N` with `1 <= K <= N`.
    #[error("--shard `{0}`: expected K/N with 1 <= K <= N (e.g. 3/8)")]
    Syntax(String),
    /// A part file is not a part of `dde sweep` or `dde chart`.
    #[error("{file}: not a part written by `dde sweep --shard` or `dde chart --shard`: {message}")]
    NotAPart {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// Parts of different studies, or not every part exactly once.
    #[error("the parts do not make one study: {0}")]
    Mismatch(String),
}

impl Shard {
    /// Parses `K/N`.
    ///
    /// # Errors
    /// [`ShardError::Syntax`].
    pub fn parse(text: &str) -> Result<Shard, ShardError> {
        let bad = || ShardError::Syntax(text.to_string());
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// Whether unit `index` (a chunk or a row) belongs to this part.
    pub fn owns(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

fn bits(x: f64) -> Value {
    json!(x.to_bits())
}

fn unbits(v: &Value) -> Option<f64> {
    v.as_u64().map(f64::from_bits)
}

/// A point as stored in a part: `[index, value, abscissa, re, im, certified, stable, warm,
/// evaluations, abscissa_error]`, the floats as bit patterns (`null` when absent).
pub fn point_to_part(index: usize, p: &Point) -> Value {
    json!([
        index,
        bits(p.value),
        p.abscissa.map(bits),
        p.rightmost.map(|r| bits(r.re)),
        p.rightmost.map(|r| bits(r.im)),
        p.certified,
        p.stable,
        p.warm_started,
        p.evaluations,
        p.abscissa_error.map(bits),
    ])
}

/// The inverse of [`point_to_part`]: `(index, point)`.
pub fn point_from_part(v: &Value) -> Option<(usize, Point)> {
    let a = v.as_array()?;
    if a.len() != 10 {
        return None;
    }
    let opt = |x: &Value| -> Option<Option<f64>> {
        if x.is_null() {
            Some(None)
        } else {
            unbits(x).map(Some)
        }
    };
    let rightmost = match (opt(&a[3])?, opt(&a[4])?) {
        (Some(re), Some(im)) => Some(Complex64::new(re, im)),
        _ => None,
    };
    Some((
        usize::try_from(a[0].as_u64()?).ok()?,
        Point {
            value: unbits(&a[1])?,
            abscissa: opt(&a[2])?,
            abscissa_error: opt(&a[9])?,
            rightmost,
            certified: a[5].as_bool()?,
            stable: if a[6].is_null() {
                None
            } else {
                Some(a[6].as_bool()?)
            },
            warm_started: a[7].as_bool()?,
            evaluations: a[8].as_u64()?,
        },
    ))
}
