//! Edge checking by interpolation at a fixed resolution, in bisection order (midpoint first, then
//! quarter points, ...), so that a collision somewhere inside an edge is found after few samples.

use crate::body::Contact;
use crate::error::GeomError;

/// Number of interior samples of an edge of `length` checked every `resolution` (both in the
/// same unit, m or rad): the edge is cut into `ceil(length / resolution)` equal steps, whose
/// inner end points are the samples (the two edge end points are the caller's).
///
/// A non-finite or non-positive `resolution` is a configuration error. Rather than loop forever
/// or leave the edge unchecked, it is replaced by 1 µm (many samples, but safe); validate
/// resolutions once, when the planner configuration is loaded, with [`try_edge_sample_count`].
pub fn edge_sample_count(length: f64, resolution: f64) -> usize {
    let resolution = if resolution.is_finite() && resolution > 0.0 {
        resolution
    } else {
        1e-6
    };
    if !(length.is_finite() && length > 0.0) {
        return 0;
    }
    // `as` saturates; NaN cannot occur here.
    ((length / resolution).ceil() as usize).saturating_sub(1)
}

/// [`edge_sample_count`] with the resolution checked.
pub fn try_edge_sample_count(length: f64, resolution: f64) -> Result<usize, GeomError> {
    if resolution.is_finite() && resolution > 0.0 {
        Ok(edge_sample_count(length, resolution))
    } else {
        Err(GeomError::InvalidResolution { resolution })
    }
}

/// The sample indices `1..=n` of an edge with `n` interior samples (sample `k` at
/// `t = k / (n + 1)`), in bisection order: the midpoint first, then the quarter points, then the
/// eighths, ... Every index is visited exactly once; for `n = 2^b − 1` this is exactly the van der
/// Corput order.
///
/// Level `l` splits `[0, n + 1]` at the points `floor(i · (n + 1) / 2^l)`; the odd `i` are the
/// new points of the level. A point is emitted at the first level where it appears, which is the
/// one where it differs from both even neighbours. No allocation; O(n) steps in total.
///
/// # Example
/// ```
/// let order: Vec<usize> = geom::BisectionOrder::new(7).collect();
/// assert_eq!(order, [4, 2, 6, 1, 3, 5, 7]);
/// ```
#[derive(Clone, Debug)]
pub struct BisectionOrder {
    n: usize,
    emitted: usize,
    level: u32,
    i: u128,
}

impl BisectionOrder {
    /// The bisection order of the indices `1..=n`.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            emitted: 0,
            level: 1,
            i: 1,
        }
    }

    fn point(&self, i: u128) -> u128 {
        (i * (self.n as u128 + 1)) >> self.level
    }
}

impl Iterator for BisectionOrder {
    type Item = usize;

    fn next(&mut self) -> Option<usize> {
        while self.emitted < self.n {
            let count = 1u128 << self.level;
            if self.i >= count {
                self.level += 1;
                self.i = 1;
                continue;
            }
            let i = self.i;
            self.i += 2;
            let p = self.point(i);
            if self.point(i - 1) < p && p < self.point(i + 1) {
                self.emitted += 1;
                return Some(p as usize);
            }
        }
        None
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = self.n - self.emitted;
        (left, Some(left))
    }
}

impl ExactSizeIterator for BisectionOrder {}

/// Checks the `samples` interior interpolation parameters `t = k / (samples + 1)` of an edge in
/// bisection order (the end points are assumed checked by the caller) and returns the first
/// failing `t` with its contact, or `None` if every sample is free.
///
/// # Example
/// ```
/// use geom::{Body, Contact, check_edge, edge_sample_count};
/// use hcsp_core::FixedId;
/// let wall = Contact { a: Body::Fixed(FixedId::new(0)), b: Body::Fixed(FixedId::new(1)) };
/// // A 1 m edge at 1 cm resolution, blocked between t = 0.40 and t = 0.45.
/// let n = edge_sample_count(1.0, 0.01);
/// let hit = check_edge(n, |t| (0.40..=0.45).contains(&t).then_some(wall));
/// assert!(matches!(hit, Some((t, _)) if (0.40..=0.45).contains(&t)));
/// ```
pub fn check_edge<F: FnMut(f64) -> Option<Contact>>(
    samples: usize,
    mut check: F,
) -> Option<(f64, Contact)> {
    let denom = samples as f64 + 1.0;
    BisectionOrder::new(samples).find_map(|k| {
        let t = k as f64 / denom;
        check(t).map(|c| (t, c))
    })
}
