//! Random streams by purpose, not by order.
//!
//! Every random choice draws from a stream derived from (seed, step, item,
//! attempt) instead of one shared generator, so re-sampling one action after
//! a backtrack does not change what any other action draws, and results do
//! not depend on the order (or thread) in which items are processed.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// What a stream is for: the step and the item it samples for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Purpose {
    /// Step 1: placement samples of a transfer (by its action index).
    Placement {
        /// The transfer's action index.
        transfer: usize,
    },
    /// Step 2: grasps, base poses and IK restarts of a transit–transfer pair.
    Transition {
        /// The transit's action index.
        transit: usize,
    },
    /// Step 3: the roadmap of one motion segment of an action.
    Motion {
        /// The action's index.
        action: usize,
        /// The segment's index within the action (base, approach, retract, return).
        segment: usize,
    },
    /// Step 4: the composite search.
    Composite,
}

/// The stream for `purpose` on `attempt` under `seed`.
pub fn stream(seed: u64, purpose: Purpose, attempt: u64) -> ChaCha8Rng {
    let (tag, item) = match purpose {
        Purpose::Placement { transfer } => (1u64, transfer as u64),
        Purpose::Transition { transit } => (2u64, transit as u64),
        // Segments per action are few (< 16): one word holds both.
        Purpose::Motion { action, segment } => (3u64, ((action as u64) << 4) | segment as u64),
        Purpose::Composite => (4u64, 0),
    };
    let mut h = splitmix(seed);
    for v in [tag, item, attempt] {
        h = splitmix(h ^ v);
    }
    ChaCha8Rng::seed_from_u64(h)
}

/// The seed of anytime improvement's round `round` (`refine solve --improve`) of a run with
/// `seed`: well mixed, so that the rounds of neighbouring seeds in a sweep (1, 2, 3, …) draw
/// unrelated values, and below 2³² so that it is short to type and exact in any JSON reader.
/// Round 0 is the run's own seed.
pub fn round_seed(seed: u64, round: u32) -> u64 {
    if round == 0 {
        return seed;
    }
    // A tag of its own, so that the mix differs from every stream's.
    splitmix(splitmix(seed) ^ 0x494d_5052_4f56_4500 ^ u64::from(round)) >> 32
}

/// SplitMix64's finaliser: a fixed, well-mixing hash of one word.
fn splitmix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_by_purpose_and_attempt_and_repeat_exactly() {
        let draw = |p, a| stream(7, p, a).next_u64();
        let p1 = Purpose::Placement { transfer: 1 };
        assert_eq!(draw(p1, 0), draw(p1, 0));
        assert_ne!(draw(p1, 0), draw(p1, 1));
        assert_ne!(draw(p1, 0), draw(Purpose::Placement { transfer: 3 }, 0));
        assert_ne!(draw(p1, 0), draw(Purpose::Transition { transit: 1 }, 0));
        assert_ne!(stream(7, p1, 0).next_u64(), stream(8, p1, 0).next_u64());
    }

    #[test]
    fn round_seeds_are_the_run_seed_first_then_distinct_and_below_two_to_the_32() {
        assert_eq!(round_seed(7, 0), 7);
        let mut seen = std::collections::BTreeSet::new();
        for seed in 1..=25 {
            for round in 1..=40 {
                let s = round_seed(seed, round);
                assert!(s < 1 << 32, "{s}");
                assert!(seen.insert(s), "round {round} of seed {seed} repeats {s}");
            }
        }
        // Not the neighbouring seeds a sweep runs anyway.
        assert!(seen.iter().all(|&s| s > 25));
    }
}
