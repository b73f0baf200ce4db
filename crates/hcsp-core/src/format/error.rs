//! Errors of loading a problem file.

use std::fmt;
use std::path::PathBuf;

/// A line and column in the problem file (both from 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Position {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub column: usize,
}

/// A problem file that cannot be used: which file, where (when the RON parser
/// knows), which item and what is wrong with it.
#[derive(Debug, thiserror::Error)]
pub struct LoadError {
    /// The problem file.
    pub file: PathBuf,
    /// Where in the file, for syntax errors.
    pub position: Option<Position>,
    /// The item at fault, e.g. `region "w3"` or `robot "r1" action 2`.
    pub item: String,
    /// What is wrong.
    pub kind: LoadErrorKind,
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(p) = self.position {
            write!(f, ":{}:{}", p.line, p.column)?;
        }
        write!(f, ": {}: {}", self.item, self.kind)
    }
}

impl LoadError {
    /// An error about an item of a file.
    pub fn new(file: impl Into<PathBuf>, item: impl Into<String>, kind: LoadErrorKind) -> Self {
        Self {
            file: file.into(),
            position: None,
            item: item.into(),
            kind,
        }
    }
}

/// What is wrong with a problem file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LoadErrorKind {
    /// The file cannot be read.
    #[error("cannot read the file: {0}")]
    Io(String),
    /// The file is not valid RON, or does not have the expected structure.
    #[error("{0}")]
    Syntax(String),
    /// A name refers to nothing.
    #[error("there is no {kind} named {name:?}")]
    UnknownName {
        /// What kind of thing was named (robot, region…).
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// Two items of one kind share a name.
    #[error("the name {name:?} is used by two {kind}s")]
    DuplicateName {
        /// What kind of thing.
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// A size is zero, negative or not a number.
    #[error("{field} must be a positive number")]
    NonPositiveSize {
        /// The field.
        field: String,
    },
    /// A number is infinite or NaN.
    #[error("{field} must be a finite number")]
    NotFinite {
        /// The field.
        field: String,
    },
    /// A number lies outside the supported range (`hcsp_core::input`;
    /// docs/problem-format.md, "Supported range").
    #[error("{field} = {value} is outside the supported range [{min}, {max}]")]
    OutOfRange {
        /// The field.
        field: String,
        /// Its value.
        value: f64,
        /// The lowest supported value.
        min: f64,
        /// The highest supported value.
        max: f64,
    },
    /// More items of one kind than the supported maximum.
    #[error("{found} {what}, more than the supported maximum of {max}")]
    TooMany {
        /// What is counted.
        what: &'static str,
        /// How many the file has.
        found: usize,
        /// The maximum.
        max: usize,
    },
    /// A quaternion is not of unit length.
    #[error("quat_xyzw has norm {norm}, not 1 (a rotation quaternion must be normalised)")]
    NonUnitQuaternion {
        /// Its norm.
        norm: f64,
    },
    /// A pose gives its rotation twice.
    #[error("give the rotation either as quat_xyzw or as rpy, not both")]
    TwoRotations,
    /// A region does not lie on the surface of its fixed object.
    #[error("{0}")]
    RegionNotOnFixed(String),
    /// An object's initial pose is not contained in its initial region.
    #[error("{0}")]
    NotContained(String),
    /// Limits are empty or reversed.
    #[error("{0}")]
    InvalidLimits(String),
    /// A start or home configuration lies outside the limits.
    #[error("{0}")]
    OutsideLimits(String),
    /// A robot's actions do not form a chain.
    #[error("{0}")]
    BrokenChain(String),
    /// An ordering refers to an action that does not exist.
    #[error("{0}")]
    NoSuchAction(String),
    /// The robot sequences and ≺ together are cyclic.
    #[error("the robots' sequences and the orderings form a cycle through {}", .0.join(", "))]
    Cycle(Vec<String>),
    /// An object is moved by two actions that ≺ does not order.
    #[error("{0}")]
    UnorderedMoves(String),
    /// A shape the collision library cannot build.
    #[error("{0}")]
    Geometry(String),
    /// The initial state is not collision-free.
    #[error("{0}")]
    InCollision(String),
    /// The goal is malformed, or the file gives neither a plan nor a goal.
    #[error("{0}")]
    InvalidGoal(String),
    /// The file's plan does not meet its goal.
    #[error("{0}")]
    GoalUnmet(String),
    /// A robot model file is missing or not a usable URDF.
    #[error("{0}")]
    RobotModel(String),
}
