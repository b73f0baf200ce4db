//! Typed ids for the things a problem names.
//!
//! Every id is an index into the matching list of a [`Problem`](crate::Problem)
//! (robots, fixed objects, movable objects, regions, actions), wrapped in its
//! own type so that a region can never be passed where an object is expected.
//! Ids are only created by the problem loader and by code that walks a
//! problem's lists, so an id taken from a problem is always in range for it.

use serde::{Deserialize, Serialize};
use std::fmt;

macro_rules! typed_id {
    ($(#[$doc:meta])* $name:ident, $prefix:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
        #[serde(transparent)]
        pub struct $name(u32);

        impl $name {
            /// The id of the item at `index` in its problem list.
            ///
            /// # Panics
            /// If `index` does not fit in a `u32` (no problem has that many items).
            #[inline]
            pub fn new(index: usize) -> Self {
                Self(u32::try_from(index).expect(concat!(stringify!($name), " index fits in u32")))
            }

            /// The index of this item in its problem list.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl fmt::Debug for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, concat!($prefix, "#{}"), self.0)
            }
        }
    };
}

typed_id!(
    /// A robot: an index into [`Problem::robots`](crate::Problem::robots).
    RobotId,
    "robot"
);
typed_id!(
    /// A fixed object (wall, table, shelf): an index into [`Problem::fixed`](crate::Problem::fixed).
    FixedId,
    "fixed"
);
typed_id!(
    /// A movable object: an index into [`Problem::movable`](crate::Problem::movable).
    MovableId,
    "movable"
);
typed_id!(
    /// A workspace region (a support surface): an index into [`Problem::regions`](crate::Problem::regions).
    RegionId,
    "region"
);
typed_id!(
    /// An abstract action of the task plan: an index into [`TaskPlan::actions`](crate::TaskPlan::actions).
    ActionId,
    "action"
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip_their_index_and_serialise_as_numbers() {
        let id = MovableId::new(3);
        assert_eq!(id.index(), 3);
        assert_eq!(format!("{id:?}"), "movable#3");
        assert_eq!(ron::to_string(&id).expect("serialise"), "3");
        let back: MovableId = ron::from_str("3").expect("deserialise");
        assert_eq!(back, id);
    }
}
