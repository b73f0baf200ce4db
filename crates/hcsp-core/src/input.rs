//! The supported range of every input, and reading input files within bounds.
//!
//! Collision geometry is computed in f32 (parry3d), where a size of 1e39 is
//! infinite and a coordinate of 1e9 has a resolution of 64 m: such values do
//! not fail, they give wrong answers. So every length, coordinate and count an
//! input file gives is checked against the range below when it is loaded, and
//! a value outside it is refused with an error naming the item, rather than
//! passed on to be silently rounded. The range is documented in
//! `docs/problem-format.md` ("Supported range").
//!
//! Files are read only when they are regular files (not a FIFO, which would
//! block, nor `/dev/zero`, which never ends) and no larger than a cap per kind
//! of file, so that reading never allocates without bound.

use std::io::Read;
use std::path::Path;

/// The largest absolute coordinate (m) of any position: poses, base limits,
/// URDF joint and collision origins. Below 1024 m an f32 resolves 2⁻¹⁴ m
/// (0.06 mm), far below the 2 mm surface tolerance and the 1 mm cylinder
/// margin; at 1e4 m it would be 1 mm, the size of those tolerances.
pub const MAX_COORDINATE: f64 = 1e3;
/// The largest size (m): half extents, radii, half heights (same reason).
pub const MAX_SIZE: f64 = 1e3;
/// The smallest size (m) of a shape: thinner shapes fall below f32's
/// resolution at the largest coordinates.
pub const MIN_SIZE: f64 = 1e-4;
/// The smallest joint velocity limit (m/s or rad/s) of a robot model: slower
/// joints make plans (and their 240 Hz output) grow without a useful bound.
pub const MIN_VELOCITY: f64 = 1e-2;
/// The largest joint velocity limit (m/s or rad/s).
pub const MAX_VELOCITY: f64 = 1e3;
/// The largest absolute joint position limit (rad, or m for the base joints).
pub const MAX_JOINT_LIMIT: f64 = 1e4;

/// The longest plan (s) that is validated or exported: 2.4 million instants
/// at 240 Hz. The validator and the JSON export work per 240 Hz instant, so
/// a plan file with a waypoint at t = 1e300 must not make them loop (or
/// allocate) for ever.
pub const MAX_PLAN_DURATION_S: f64 = 1e4;

/// The most robots a problem may have.
pub const MAX_ROBOTS: usize = 100;
/// The most fixed objects a problem may have.
pub const MAX_FIXED: usize = 10_000;
/// The most movable objects a problem may have.
pub const MAX_MOVABLE: usize = 10_000;
/// The most regions a problem may have.
pub const MAX_REGIONS: usize = 10_000;
/// The most abstract actions a problem's plan may have, over all robots.
pub const MAX_ACTIONS: usize = 10_000;
/// The most orderings a problem's plan may have.
pub const MAX_ORDERINGS: usize = 100_000;
/// The most links a robot model (URDF) may have.
pub const MAX_LINKS: usize = 1_000;
/// The deepest nesting of XML elements a URDF may have (a URDF needs 4).
pub const MAX_XML_DEPTH: usize = 32;

/// The largest problem file (bytes).
pub const MAX_PROBLEM_BYTES: u64 = 16 << 20;
/// The largest URDF file (bytes).
pub const MAX_URDF_BYTES: u64 = 16 << 20;
/// The largest plan file (bytes): plans carry trajectories, so more room.
pub const MAX_PLAN_BYTES: u64 = 256 << 20;

/// Why an input file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The operating system refused.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// Not a regular file (a directory, FIFO, device…).
    #[error("not a regular file ({0}): only regular files are read")]
    NotRegular(&'static str),
    /// Larger than the cap for its kind.
    #[error("the file is larger than the limit of {limit} bytes")]
    TooLarge {
        /// The cap (bytes).
        limit: u64,
    },
    /// Not UTF-8 text.
    #[error("the file is not UTF-8 text (invalid byte at offset {0})")]
    NotUtf8(usize),
}

/// Reads a text file of at most `limit` bytes. Refuses anything but a regular
/// file before opening it (opening a FIFO blocks), reads at most `limit + 1`
/// bytes (a file can grow after the size check), and drops a leading UTF-8
/// byte-order mark, which is legal in XML and harmless elsewhere but which
/// parsers report as a confusing syntax error at 1:1.
pub fn read_text(path: &Path, limit: u64) -> Result<String, ReadError> {
    let meta = std::fs::metadata(path)?;
    let kind = meta.file_type();
    if !kind.is_file() {
        return Err(ReadError::NotRegular(if kind.is_dir() {
            "a directory"
        } else {
            "a device, FIFO or socket"
        }));
    }
    if meta.len() > limit {
        return Err(ReadError::TooLarge { limit });
    }
    let mut bytes = Vec::with_capacity(usize::try_from(meta.len()).unwrap_or(0));
    std::fs::File::open(path)?
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge { limit });
    }
    let text =
        String::from_utf8(bytes).map_err(|e| ReadError::NotUtf8(e.utf8_error().valid_up_to()))?;
    Ok(strip_bom(&text).to_owned())
}

/// `text` without a leading UTF-8 byte-order mark.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// Which bound a value breaks, if any: `Err(reason)` for a value that is not
/// finite or whose magnitude exceeds `max`.
pub fn within(value: f64, max: f64) -> Result<(), String> {
    if !value.is_finite() {
        Err(format!("{value} is not a finite number"))
    } else if value.abs() > max {
        Err(format!("{value} is outside the supported range ±{max:e}"))
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_what_is_not_a_regular_file() {
        let e = read_text(Path::new("/dev/zero"), 10).expect_err("a device");
        assert!(matches!(e, ReadError::NotRegular(_)), "{e}");
        let e = read_text(Path::new("/"), 10).expect_err("a directory");
        assert!(matches!(e, ReadError::NotRegular("a directory")), "{e}");
    }

    #[test]
    fn caps_the_size_and_strips_a_bom() {
        let path = std::env::temp_dir().join(format!("hcsp-input-{}.txt", std::process::id()));
        std::fs::write(&path, "\u{feff}hello").expect("temp file");
        assert_eq!(read_text(&path, 100).expect("readable"), "hello");
        let e = read_text(&path, 4).expect_err("too large");
        assert!(matches!(e, ReadError::TooLarge { limit: 4 }), "{e}");
        std::fs::write(&path, [b'a', 0xff]).expect("temp file");
        assert!(matches!(read_text(&path, 100), Err(ReadError::NotUtf8(1))));
        std::fs::remove_file(&path).expect("temp file");
    }
}
