//! The report: our figure, the peer's and the ratio, one row per pairing, as a
//! Markdown table (printed, and written to `target/peers/report.md`).

use super::BenchRun;
use serde_json::Value;
use std::fmt::Write;

/// One row: what is measured, our figure, the peer and its figure, and how
/// many times faster we are.
struct Row {
    work: String,
    ours: String,
    peer: String,
    theirs: String,
    ratio: String,
}

/// The table and its notes. `loads` are the 1-minute load averages at the
/// start of each phase (the machine's two cores are shared).
pub(crate) fn render(ours: &[BenchRun], peers: &Value, loads: &[(&str, Option<f64>)]) -> String {
    let mut rows = Vec::new();
    let find = |bench: &str| ours.iter().find(|b| b.name == bench);

    // FK: every link's pose from the 10 joint values.
    let fk_peer = peers["fk_pybullet"]["per_s"].as_f64();
    if let Some(b) = find("fk") {
        for e in b.estimates.iter().filter(|e| e.id.starts_with("fk/full")) {
            let us = 1e9 / e.ns;
            rows.push(Row {
                work: format!("FK, all links (`{}`)", e.id),
                ours: rate(us),
                peer: format!(
                    "PyBullet: reset 10 joints + getLinkStates of all {} links",
                    peers["fk_pybullet"]["links"]
                ),
                theirs: fk_peer.map_or("—".into(), rate),
                ratio: fk_peer.map_or("—".into(), |p| times(us / p)),
            });
        }
    }

    // IK: solves per second, success rate beside it, for each model against the peers run on
    // the same model (the iiwa's under `peers["iiwa14"]`).
    if let Some(b) = find("ik") {
        for e in b.estimates.iter().filter(|e| e.id.starts_with("ik/")) {
            let (model, model_peers) = if e.id.ends_with("_iiwa14") {
                ("mobile_iiwa14.urdf", &peers["iiwa14"])
            } else {
                ("mobile_panda.urdf", peers)
            };
            let us = 1e9 / e.ns;
            let ours_cell = match ik_success(&b.stdout, model) {
                Some(s) => format!("{}, {s:.1}% success", rate(us)),
                None => rate(us),
            };
            for (key, label) in [
                (
                    "ik_pybullet",
                    "PyBullet calculateInverseKinematics, re-called from its answer",
                ),
                ("ik_pybullet_fast", "PyBullet, one call per attempt"),
                (
                    "ik_pybullet_single_call",
                    "PyBullet, one call from a random seed",
                ),
                ("ik_ikpy", "ikpy (scipy), full pose"),
            ] {
                let p = &model_peers[key];
                let Some(their_rate) = p["solves_per_s"].as_f64() else {
                    continue;
                };
                let detail = match (
                    p["calls_per_attempt"].as_u64(),
                    p["iterations_per_call"].as_u64(),
                ) {
                    (Some(1), Some(i)) if p["max_restarts"].as_u64() == Some(0) => {
                        format!("{label} ({i} iterations)")
                    }
                    (Some(c), Some(i)) => format!(
                        "{label} ({c} call{} × {i} iterations per attempt, ≤ {} restarts)",
                        if c == 1 { "" } else { "s" },
                        p["max_restarts"]
                    ),
                    _ => format!("{label} (≤ {} restarts)", p["max_restarts"]),
                };
                rows.push(Row {
                    work: format!(
                        "IK to random reachable poses, 1 mm / 0.5°, in limits, {model} (`{}`)",
                        e.id
                    ),
                    ours: ours_cell.clone(),
                    peer: detail,
                    theirs: format!(
                        "{}, {:.1}% success (n = {})",
                        rate(their_rate),
                        100.0 * p["success"].as_f64().unwrap_or(f64::NAN),
                        p["n"]
                    ),
                    ratio: times(us / their_rate),
                });
            }
        }
    }

    // Collision: one configuration against the scene's fixed boxes (free and
    // colliding sets timed apart, as kin's bench does), and self-collision.
    let c = &peers["collision_pybullet"];
    let sc = &peers["self_collision_pybullet"];
    for bench in ["robot_collision", "collision"] {
        let Some(b) = find(bench) else { continue };
        let same = bench == "robot_collision";
        for e in &b.estimates {
            if !same && !e.id.starts_with("robot_vs_world") {
                continue;
            }
            let us = e.ns / 1e3;
            let (set, peer_label) = if e.id.contains("self") {
                (
                    &sc["contact_us"],
                    format!(
                        "PyBullet self-collision, performCollisionDetection + getContactPoints, \
                         kin's allowed-pair rule ({} pairs checked)",
                        sc["checked_pairs"]
                    ),
                )
            } else {
                let set = if e.id.contains("colliding") {
                    "colliding"
                } else {
                    "free"
                };
                (
                    &c[set]["contact_us"],
                    format!(
                        "PyBullet performCollisionDetection + getContactPoints, {set} set, fig1.ron's {} boxes",
                        c["boxes"]
                    ),
                )
            };
            let work = if same {
                format!("one configuration: FK + check (`{}`)", e.id)
            } else {
                format!(
                    "one configuration (`{}`: geom's synthetic robot and flat; kin's robot_collision bench gave no figure)",
                    e.id
                )
            };
            let mut peer_rows = vec![(set.as_f64(), peer_label)];
            if !e.id.contains("self") {
                let set = if e.id.contains("colliding") {
                    "colliding"
                } else {
                    "free"
                };
                peer_rows.push((
                    c[set]["closest_us"].as_f64(),
                    format!("PyBullet getClosestPoints(distance = 0), {set} set"),
                ));
            }
            for (their, label) in peer_rows {
                let Some(their) = their else { continue };
                rows.push(Row {
                    work: work.clone(),
                    ours: format!("{us:.2} µs"),
                    peer: label,
                    theirs: format!("{their:.1} µs"),
                    ratio: times(their / us),
                });
            }
        }
    }

    let mut s = String::new();
    let _ = writeln!(s, "| work | ours | peer | peer's figure | ours vs peer |");
    let _ = writeln!(s, "| --- | --- | --- | --- | --- |");
    for r in &rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            r.work, r.ours, r.peer, r.theirs, r.ratio
        );
    }
    if rows.is_empty() {
        let _ = writeln!(s, "| (no figures: did the benches run?) | | | | |");
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "Peers: pybullet {}, ikpy {} (numpy {}). PyBullet's tcp matches the URDF's own FK to {:.1e}. \
         Collision peer: base at (x, y, yaw) = {} facing fig1.ron's table2 from 0.5 m, 256 free and 256 colliding \
         arm configurations ({:.1}% of uniform draws collide with the scene; both PyBullet methods \
         give each set's verdict: {}); {:.1}% of the free set self-collide in PyBullet. \
         Ratios are speeds (higher: we are faster).",
        peers["peers"]["pybullet"].as_str().unwrap_or("?"),
        peers["peers"]["ikpy"].as_str().unwrap_or("?"),
        peers["peers"]["numpy"].as_str().unwrap_or("?"),
        peers["sanity"]["tcp_vs_urdf_max_err"]
            .as_f64()
            .unwrap_or(f64::NAN),
        base(&c["base"]),
        100.0 * c["colliding_fraction"].as_f64().unwrap_or(f64::NAN),
        c["free"]["methods_agree"].as_bool() == Some(true)
            && c["colliding"]["methods_agree"].as_bool() == Some(true),
        100.0 * sc["self_colliding_fraction"].as_f64().unwrap_or(f64::NAN),
    );
    let commands: Vec<String> = ours
        .iter()
        .map(|b| format!("`cargo bench -p {} --bench {}`", b.package, b.name))
        .collect();
    let _ = writeln!(
        s,
        "Our figures: criterion's estimates (slope, else mean) from {}, run after the peers.",
        commands.join(", ")
    );
    let loads: Vec<String> = loads
        .iter()
        .filter_map(|(phase, l)| l.map(|l| format!("{l:.2} at {phase}")))
        .collect();
    if !loads.is_empty() {
        let _ = writeln!(
            s,
            "1-minute load average: {} (2 cores, shared with other work).",
            loads.join(", ")
        );
    }
    s
}

/// A base pose from the peers' JSON, `(x, y, yaw)` rounded.
fn base(v: &Value) -> String {
    match v.as_array() {
        Some(a) => {
            let parts: Vec<String> = a
                .iter()
                .map(|x| x.as_f64().map_or("?".into(), |x| format!("{x:.2}")))
                .collect();
            format!("({})", parts.join(", "))
        }
        None => "?".into(),
    }
}

/// The success rate kin's `ik` bench prints for `model`:
/// `ik: mobile_panda.urdf, N targets, success 99.87%, …`.
fn ik_success(stdout: &str, model: &str) -> Option<f64> {
    let line = stdout
        .lines()
        .find(|l| l.starts_with("ik:") && l.contains(model))?;
    let after = line.split("success ").nth(1)?;
    after.split('%').next()?.trim().parse().ok()
}

/// A rate per second, to three significant figures.
fn rate(per_s: f64) -> String {
    if per_s >= 1e6 {
        format!("{:.2} M/s", per_s / 1e6)
    } else if per_s >= 1e3 {
        format!("{:.1} k/s", per_s / 1e3)
    } else {
        format!("{per_s:.1}/s")
    }
}

/// How many times faster (or, below 1, slower) we are.
fn times(x: f64) -> String {
    if !x.is_finite() {
        "—".into()
    } else if x >= 100.0 {
        format!("×{x:.0}")
    } else {
        format!("×{x:.1}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_ik_success_line() {
        let out = "ik: mobile_panda.urdf, 10000 targets, success 99.87%, 21000 solves/s\n\
                   ik: mobile_iiwa14.urdf, 10000 targets, success 99.12%, 19000 solves/s\nother";
        assert_eq!(ik_success(out, "mobile_panda.urdf"), Some(99.87));
        assert_eq!(ik_success(out, "mobile_iiwa14.urdf"), Some(99.12));
        assert_eq!(ik_success(out, "other.urdf"), None);
        assert_eq!(ik_success("nothing", "mobile_panda.urdf"), None);
    }

    #[test]
    fn formats_rates_and_ratios() {
        assert_eq!(rate(5_234_000.0), "5.23 M/s");
        assert_eq!(rate(24_052.0), "24.1 k/s");
        assert_eq!(rate(28.62), "28.6/s");
        assert_eq!(times(217.4), "×217");
        assert_eq!(times(0.5), "×0.5");
        assert_eq!(times(f64::NAN), "—");
    }
}
