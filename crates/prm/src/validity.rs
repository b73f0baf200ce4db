//! What the roadmap asks about the world: is this configuration free? Edges are checked by the
//! roadmap itself, point by point in bisection order, through the same question.

/// A collision oracle for configurations of type `C`.
///
/// The roadmap calls [`is_free`](Self::is_free) for every sample it keeps and for the interior
/// points of every edge it validates (see [`check_motion`]); implementations keep their scratch
/// (FK buffers, collision checker) between calls so that a call does not allocate.
pub trait Validity<C> {
    /// Whether the configuration is collision-free.
    fn is_free(&mut self, q: &C) -> bool;
}

/// Any `FnMut(&C) -> bool` is a validity oracle (handy for toy worlds in tests and examples).
impl<C, F: FnMut(&C) -> bool> Validity<C> for F {
    fn is_free(&mut self, q: &C) -> bool {
        self(q)
    }
}

/// Checks the interior of the straight edge `a → b` of `space` at the space's resolution, in
/// bisection order (midpoint first: a blocked edge is usually found after a few points). The end
/// points are not checked (they are roadmap vertices, checked when added). Returns whether the
/// edge is free and how many points were checked.
pub fn check_motion<S, const K: usize, V>(
    space: &S,
    validity: &mut V,
    a: &S::Config,
    b: &S::Config,
) -> (bool, u64)
where
    S: crate::Space<K>,
    V: Validity<S::Config> + ?Sized,
{
    let n = space.interior_samples(a, b);
    let denom = n as f64 + 1.0;
    let mut checks = 0;
    for k in geom::BisectionOrder::new(n) {
        checks += 1;
        let q = space.interpolate(a, b, k as f64 / denom);
        if !validity.is_free(&q) {
            return (false, checks);
        }
    }
    (true, checks)
}
