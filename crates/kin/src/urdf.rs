//! Reading a URDF into a [`RobotModel`]: the tree, the 10-joint chain, limits
//! and collision primitives, with every check the planner relies on.

use crate::allowed::{always_touching_pairs, rigid_allowed_pairs};
use crate::chain::{LinkData, Motion, OriginKind};
use crate::error::ModelError;
use crate::model::{ArmChain, RobotModel};
use hcsp_core::input::{
    MAX_COORDINATE, MAX_JOINT_LIMIT, MAX_LINKS, MAX_SIZE, MAX_VELOCITY, MIN_SIZE, MIN_VELOCITY,
    within,
};
use hcsp_core::{ARM_DOF, Pose, ROBOT_DOF, Shape};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::Path;
use urdf_rs::{Geometry, JointType};

/// Tolerance for "this axis is +x" and for matching capsule end spheres.
const GEOM_EPS: f64 = 1e-6;

/// How much every URDF cylinder is grown, in radius and in half length (and so every capsule
/// spelled as a cylinder plus two end spheres, in radius), so that the planner's solid contains
/// the one Bullet loads.
///
/// Bullet's URDF importer (PyBullet's `loadURDF`, unless the caller passes
/// `URDF_USE_IMPLICIT_CYLINDER`, which the cross-check in `tools/pybullet` does not) turns a
/// cylinder into the convex hull of two 32-gons inscribed in its end discs and gives that hull
/// a collision margin of 1 mm (`gUrdfDefaultCollisionMargin`), which Bullet adds outside the
/// hull: its surface lies 0.69–1.0 mm outside the URDF's for a 65 mm radius (measured with
/// `getClosestPoints`; docs/pybullet-crosscheck.md). The spheres, boxes and capsules of a URDF
/// are loaded exactly or smaller (a box's margin rounds its edges inwards), so cylinders are
/// the only primitives whose Bullet solid sticks out of the URDF's. The hull plus margin lies
/// inside the cylinder grown by the margin, and so the arm capsules (cylinder and end spheres)
/// lie inside the capsule grown by it.
pub const URDF_CYLINDER_MARGIN: f64 = 1e-3;

impl RobotModel {
    /// Reads and checks a URDF file (see [`from_urdf_str`](Self::from_urdf_str)).
    pub fn from_urdf_file(path: &Path, tcp_link: &str) -> Result<Self, ModelError> {
        let text = hcsp_core::input::read_text(path, hcsp_core::input::MAX_URDF_BYTES).map_err(
            |source| ModelError::Io {
                path: path.to_path_buf(),
                source,
            },
        )?;
        Self::from_urdf_str(&text, tcp_link, &path.display().to_string())
    }

    /// Parses and checks a URDF: the moving joints must be exactly the chain
    /// root → `base_x` (prismatic along +x) → `base_y` (prismatic along +y) →
    /// `base_yaw` (revolute or continuous about +z), with identity origins so
    /// that the base link sits at [`BasePose::to_pose`](hcsp_core::BasePose::to_pose),
    /// then 7 revolute arm joints; every other joint is fixed. The tcp link must
    /// be rigidly attached after the last arm joint. Collision geometry must be
    /// primitives (box, cylinder, sphere, or urdf-rs's capsule). `source` names
    /// the URDF in errors.
    pub fn from_urdf_str(urdf: &str, tcp_link: &str, source: &str) -> Result<Self, ModelError> {
        let src = || source.to_string();
        let urdf = hcsp_core::input::strip_bom(urdf);
        // urdf-rs recurses over the document: check its depth and shape first.
        crate::xml::prescan(urdf).map_err(|message| ModelError::Parse {
            urdf: src(),
            message,
        })?;
        let robot = urdf_rs::read_from_string(urdf).map_err(|e| ModelError::Parse {
            urdf: src(),
            message: e.to_string(),
        })?;
        if robot.links.is_empty() {
            return Err(ModelError::Parse {
                urdf: src(),
                message: "no <link> elements".into(),
            });
        }
        check_names_and_numbers(&robot, source)?;

        // ---- the tree: link names, each link's parent joint, parents-first order
        let link_by_name: HashMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        for (j, joint) in robot.joints.iter().enumerate() {
            let find = |name: &str| {
                link_by_name
                    .get(name)
                    .copied()
                    .ok_or_else(|| ModelError::UnknownLink {
                        urdf: src(),
                        joint: joint.name.clone(),
                        link: name.to_string(),
                    })
            };
            let parent = find(&joint.parent.link)?;
            let child = find(&joint.child.link)?;
            if parent_joint[child].is_some() {
                return Err(ModelError::NotAChain {
                    urdf: src(),
                    item: joint.child.link.clone(),
                    detail: "link has two parent joints".into(),
                });
            }
            parent_joint[child] = Some(j);
            children[parent].push(j);
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&i| parent_joint[i].is_none())
            .collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(ModelError::NotAChain {
                    urdf: src(),
                    item: robot.links[0].name.clone(),
                    detail: "no root link (the joints form a cycle)".into(),
                });
            }
            many => {
                let names: Vec<&str> = many.iter().map(|&i| robot.links[i].name.as_str()).collect();
                return Err(ModelError::NotAChain {
                    urdf: src(),
                    item: names.join(", "),
                    detail: "several root links (links not connected by joints)".into(),
                });
            }
        };
        // Depth-first from the root: parents before children.
        let mut order: Vec<usize> = Vec::with_capacity(robot.links.len());
        let mut stack = vec![root];
        while let Some(l) = stack.pop() {
            order.push(l);
            for &j in children[l].iter().rev() {
                if let Some(&c) = link_by_name.get(robot.joints[j].child.link.as_str()) {
                    stack.push(c);
                }
            }
        }
        if order.len() != robot.links.len() {
            return Err(ModelError::NotAChain {
                urdf: src(),
                item: robot.links[root].name.clone(),
                detail: "some links are not reachable from the root (cycle)".into(),
            });
        }
        let mut new_index = vec![0usize; robot.links.len()];
        for (k, &l) in order.iter().enumerate() {
            new_index[l] = k;
        }

        // ---- the moving joints: one chain from the root, in chain order
        let moving: Vec<usize> = order
            .iter()
            .filter_map(|&l| parent_joint[l])
            .filter(|&j| robot.joints[j].joint_type != JointType::Fixed)
            .collect();
        for &j in &moving {
            let t = &robot.joints[j].joint_type;
            if !matches!(
                t,
                JointType::Revolute | JointType::Continuous | JointType::Prismatic
            ) {
                return Err(ModelError::UnsupportedJoint {
                    urdf: src(),
                    joint: robot.joints[j].name.clone(),
                    found: format!("{t:?}").to_lowercase(),
                });
            }
        }
        let names = || {
            if moving.is_empty() {
                return "none".to_string();
            }
            moving
                .iter()
                .map(|&j| robot.joints[j].name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let prismatic = |k: usize| {
            moving
                .get(k)
                .is_some_and(|&j| robot.joints[j].joint_type == JointType::Prismatic)
        };
        if moving.len() != ROBOT_DOF && moving.len() >= 3 && prismatic(0) && prismatic(1) {
            // A base, then an arm of another size.
            let arm: Vec<&str> = moving[3..]
                .iter()
                .map(|&j| robot.joints[j].name.as_str())
                .collect();
            return Err(ModelError::ArmJointCount {
                urdf: src(),
                found: arm.len(),
                names: if arm.is_empty() {
                    "none".into()
                } else {
                    arm.join(", ")
                },
            });
        }
        if moving.len() != ROBOT_DOF {
            return Err(ModelError::JointCount {
                urdf: src(),
                found: moving.len(),
                names: names(),
            });
        }
        // Each moving joint's parent link must descend from the previous one's child.
        let is_ancestor = |anc: usize, mut l: usize| loop {
            if l == anc {
                return true;
            }
            match parent_joint[l] {
                Some(j) => match link_by_name.get(robot.joints[j].parent.link.as_str()) {
                    Some(&p) => l = p,
                    None => return false,
                },
                None => return false,
            }
        };
        for w in moving.windows(2) {
            let prev_child = link_by_name[robot.joints[w[0]].child.link.as_str()];
            let next_parent = link_by_name[robot.joints[w[1]].parent.link.as_str()];
            if !is_ancestor(prev_child, next_parent) {
                return Err(ModelError::NotAChain {
                    urdf: src(),
                    item: robot.joints[w[1]].name.clone(),
                    detail: format!(
                        "moving joints branch: {} does not follow {} on one chain",
                        robot.joints[w[1]].name, robot.joints[w[0]].name
                    ),
                });
            }
        }

        // ---- joint kinds, axes and limits per chain position
        let mut joint_names: [String; ROBOT_DOF] = Default::default();
        let mut lower = [0.0; ROBOT_DOF];
        let mut upper = [0.0; ROBOT_DOF];
        let mut velocity = [0.0; ROBOT_DOF];
        let mut q_index_of_joint: HashMap<usize, usize> = HashMap::new();
        for (k, &j) in moving.iter().enumerate() {
            let joint = &robot.joints[j];
            let kind_err = |expected: &'static str, found: String| ModelError::JointKind {
                urdf: src(),
                joint: joint.name.clone(),
                position: k,
                expected,
                found,
            };
            let t = &joint.joint_type;
            let axis = Vector3::from(joint.axis.xyz.0);
            let parent_ok = match k {
                0 => link_by_name.get(joint.parent.link.as_str()) == Some(&root),
                1 | 2 => joint.parent.link == robot.joints[moving[k - 1]].child.link,
                _ => true,
            };
            // The base joints hang directly one from the other from the root,
            // with identity origins, so the base link is at BasePose::to_pose().
            let identity_origin =
                parent_ok && joint.origin.xyz.0 == [0.0; 3] && joint.origin.rpy.0 == [0.0; 3];
            let along =
                |a: Vector3<f64>| axis.norm() > 0.0 && (axis.normalize() - a).norm() < GEOM_EPS;
            match k {
                0 | 1 => {
                    let (expected, dir) = if k == 0 {
                        (
                            "a prismatic joint along +x on the root link with an identity origin (base x)",
                            Vector3::x(),
                        )
                    } else {
                        (
                            "a prismatic joint along +y on base_x's child with an identity origin (base y)",
                            Vector3::y(),
                        )
                    };
                    if *t != JointType::Prismatic || !along(dir) || !identity_origin {
                        return Err(kind_err(expected, describe(joint)));
                    }
                }
                2 => {
                    if !matches!(t, JointType::Revolute | JointType::Continuous)
                        || !along(Vector3::z())
                        || !identity_origin
                    {
                        return Err(kind_err(
                            "a revolute joint about +z on base_y's child with an identity origin (base yaw)",
                            describe(joint),
                        ));
                    }
                }
                _ => {
                    if *t != JointType::Revolute || axis.norm() < GEOM_EPS {
                        return Err(kind_err(
                            "a revolute arm joint with a non-zero axis",
                            describe(joint),
                        ));
                    }
                }
            }
            let (lo, hi) = if *t == JointType::Continuous {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                (joint.limit.lower, joint.limit.upper)
            };
            let v = joint.limit.velocity;
            // Within the supported range, so that hi - lo is finite for sampling
            // and plans stay bounded in length.
            let in_range = |x: f64| x.is_finite() && x.abs() <= MAX_JOINT_LIMIT;
            let limits_ok = (*t == JointType::Continuous
                || (in_range(lo) && in_range(hi) && lo <= hi))
                && (MIN_VELOCITY..=MAX_VELOCITY).contains(&v);
            if !limits_ok {
                return Err(ModelError::BadLimits {
                    urdf: src(),
                    joint: joint.name.clone(),
                    lower: lo,
                    upper: hi,
                    velocity: v,
                });
            }
            joint_names[k] = joint.name.clone();
            lower[k] = lo;
            upper[k] = hi;
            velocity[k] = v;
            q_index_of_joint.insert(j, k);
        }

        // ---- links in tree order with their joint transforms
        let mut links = Vec::with_capacity(order.len());
        let mut link_names = Vec::with_capacity(order.len());
        let mut collision = Vec::with_capacity(order.len());
        for &l in &order {
            let link = &robot.links[l];
            link_names.push(link.name.clone());
            let data = match parent_joint[l] {
                None => LinkData {
                    parent: None,
                    origin: Pose::identity(),
                    local_kind: OriginKind::Identity,
                    motion: Motion::Fixed,
                },
                Some(j) => {
                    let joint = &robot.joints[j];
                    let origin = urdf_pose(&joint.origin);
                    let axis = Vector3::from(joint.axis.xyz.0);
                    let motion = match q_index_of_joint.get(&j) {
                        None => Motion::Fixed,
                        Some(&index) => {
                            let axis = axis.normalize();
                            if joint.joint_type == JointType::Prismatic {
                                Motion::Prismatic {
                                    index,
                                    axis: origin.rotation * axis,
                                }
                            } else if (axis - Vector3::z()).norm() < 1e-12 {
                                Motion::RevoluteZ { index }
                            } else {
                                Motion::Revolute { index, axis }
                            }
                        }
                    };
                    LinkData {
                        parent: Some(new_index[link_by_name[joint.parent.link.as_str()]]),
                        local_kind: OriginKind::of(&origin, &motion),
                        origin,
                        motion,
                    }
                }
            };
            links.push(data);
            collision.push(link_collision(link, source)?);
        }

        // ---- tcp, gripper links, the arm chain for IK
        let tcp = *link_by_name
            .get(tcp_link)
            .ok_or_else(|| ModelError::UnknownTcpLink {
                urdf: src(),
                link: tcp_link.to_string(),
            })?;
        let last_arm = moving[ROBOT_DOF - 1];
        let last_arm_link = link_by_name[robot.joints[last_arm].child.link.as_str()];
        if !is_ancestor(last_arm_link, tcp) {
            return Err(ModelError::TcpNotOnGripper {
                urdf: src(),
                link: tcp_link.to_string(),
                last_arm_joint: robot.joints[last_arm].name.clone(),
            });
        }
        let tcp = new_index[tcp];
        let last_arm_link = new_index[last_arm_link];
        let mut tcp_path = Vec::new();
        let mut l = tcp;
        while let Some(p) = links[l].parent {
            tcp_path.push(l);
            l = p;
        }
        tcp_path.reverse();
        // Everything below the last arm link is rigidly attached (all 10 moving
        // joints are above it).
        let gripper: Vec<usize> = (0..links.len())
            .filter(|&i| i != last_arm_link && descends_from(&links, i, last_arm_link))
            .collect();
        let arm = arm_chain(&links, &tcp_path);

        let allowed = rigid_allowed_pairs(&links, &collision);
        let mut model = RobotModel {
            name: robot.name.clone(),
            joint_names,
            lower,
            upper,
            velocity,
            link_names,
            links,
            tcp,
            tcp_path,
            gripper,
            collision,
            allowed,
            arm,
            steps: Vec::new(),
        };
        model.steps = crate::fk::compile(&model.links);
        let touching = always_touching_pairs(&model).map_err(|e| ModelError::Geometry {
            urdf: src(),
            message: e.to_string(),
        })?;
        model.allowed.extend(touching);
        model.allowed.sort_unstable();
        Ok(model)
    }
}

/// Refuses duplicate link and joint names (a duplicate link would otherwise
/// look like a second root), more links or joints than
/// [`MAX_LINKS`], and NaN, infinite or out-of-range joint axes and origins and
/// collision origins, naming the item (otherwise they surface much later as a
/// puzzling collision of a link with itself).
fn check_names_and_numbers(robot: &urdf_rs::Robot, urdf: &str) -> Result<(), ModelError> {
    for (kind, found) in [("link", robot.links.len()), ("joint", robot.joints.len())] {
        if found > MAX_LINKS {
            return Err(ModelError::TooMany {
                urdf: urdf.into(),
                kind,
                found,
                max: MAX_LINKS,
            });
        }
    }
    let mut seen = std::collections::HashSet::new();
    for l in &robot.links {
        if !seen.insert(l.name.as_str()) {
            return Err(ModelError::DuplicateName {
                urdf: urdf.into(),
                kind: "link",
                name: l.name.clone(),
            });
        }
    }
    seen.clear();
    for j in &robot.joints {
        if !seen.insert(j.name.as_str()) {
            return Err(ModelError::DuplicateName {
                urdf: urdf.into(),
                kind: "joint",
                name: j.name.clone(),
            });
        }
    }
    let bad = |item: String, field: String, v: f64, max: f64| {
        within(v, max).map_err(|detail| ModelError::BadNumber {
            urdf: urdf.into(),
            item,
            field,
            detail: format!("= {detail}"),
        })
    };
    let pose = |item: &dyn Fn() -> String, what: &str, p: &urdf_rs::Pose| {
        for (k, v) in p.xyz.0.iter().enumerate() {
            bad(item(), format!("{what} xyz[{k}]"), *v, MAX_COORDINATE)?;
        }
        for (k, v) in p.rpy.0.iter().enumerate() {
            bad(item(), format!("{what} rpy[{k}]"), *v, MAX_JOINT_LIMIT)?;
        }
        Ok::<(), ModelError>(())
    };
    for j in &robot.joints {
        let item = || format!("joint {:?}", j.name);
        for (k, v) in j.axis.xyz.0.iter().enumerate() {
            bad(item(), format!("axis xyz[{k}]"), *v, MAX_JOINT_LIMIT)?;
        }
        pose(&item, "origin", &j.origin)?;
    }
    for l in &robot.links {
        let item = || format!("link {:?} collision", l.name);
        for c in &l.collision {
            pose(&item, "origin", &c.origin)?;
            if let Geometry::Box { size } = &c.geometry {
                for (k, v) in size.0.iter().enumerate() {
                    bad(item(), format!("box size[{k}]"), *v, 2.0 * MAX_SIZE)?;
                }
            }
        }
    }
    Ok(())
}

/// Whether link `i` is `anc` or below it.
pub(crate) fn descends_from(links: &[LinkData], mut i: usize, anc: usize) -> bool {
    loop {
        if i == anc {
            return true;
        }
        match links[i].parent {
            Some(p) => i = p,
            None => return false,
        }
    }
}

/// A joint's type, axis and origin for error messages.
fn describe(joint: &urdf_rs::Joint) -> String {
    format!(
        "{} with axis {:?}, origin xyz {:?} rpy {:?}",
        format!("{:?}", joint.joint_type).to_lowercase(),
        joint.axis.xyz.0,
        joint.origin.xyz.0,
        joint.origin.rpy.0
    )
}

/// URDF origin → pose (URDF rpy is fixed-axis roll, pitch, yaw: R = Rz·Ry·Rx,
/// which is what nalgebra's `from_euler_angles` builds).
fn urdf_pose(p: &urdf_rs::Pose) -> Pose {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    )
}

/// A link's collision primitives, with URDF-spelled capsules merged and every cylinder (merged
/// or not) grown by [`URDF_CYLINDER_MARGIN`].
fn link_collision(link: &urdf_rs::Link, source: &str) -> Result<Vec<(Shape, Pose)>, ModelError> {
    let mut shapes = Vec::with_capacity(link.collision.len());
    for c in &link.collision {
        let shape = match &c.geometry {
            Geometry::Box { size } => Shape::cuboid(size.0[0], size.0[1], size.0[2]),
            Geometry::Cylinder { radius, length } => Shape::Cylinder {
                radius: *radius,
                half_height: length / 2.0,
            },
            Geometry::Capsule { radius, length } => Shape::Capsule {
                radius: *radius,
                half_height: length / 2.0,
            },
            Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
            Geometry::Mesh { filename, .. } => {
                return Err(ModelError::MeshGeometry {
                    urdf: source.to_string(),
                    link: link.name.clone(),
                    filename: filename.clone(),
                });
            }
        };
        shape
            .check_sizes()
            .map_err(|field| ModelError::BadGeometry {
                urdf: source.to_string(),
                link: link.name.clone(),
                field,
            })?;
        shape
            .check_range()
            .map_err(|(field, value)| ModelError::BadNumber {
                urdf: source.to_string(),
                item: format!("link {:?} collision", link.name),
                field: field.to_string(),
                detail: format!(
                    "= {value} is outside the supported range of sizes [{MIN_SIZE}, {MAX_SIZE}] m"
                ),
            })?;
        shapes.push((shape, urdf_pose(&c.origin)));
    }
    Ok(merge_capsules(shapes))
}

/// Replaces each cylinder that has a sphere of its radius centred on each end
/// by one capsule: one primitive instead of three for the collision checker,
/// and exactly the shape the URDF describes. Then grows what came from a
/// cylinder by [`URDF_CYLINDER_MARGIN`]: such a capsule in radius (its end
/// spheres are exact in Bullet, but its cylinder part is not, and the grown
/// capsule contains both), a cylinder left alone in radius and half length. A
/// URDF `<capsule>` is loaded exactly by Bullet and stays as it is.
fn merge_capsules(shapes: Vec<(Shape, Pose)>) -> Vec<(Shape, Pose)> {
    let n = shapes.len();
    let mut consumed = vec![false; n]; // spheres that became capsule caps
    let mut capsule = vec![false; n]; // cylinders that became capsules
    for (i, (shape, pose)) in shapes.iter().enumerate() {
        let Shape::Cylinder {
            radius,
            half_height,
        } = *shape
        else {
            continue;
        };
        let axis = pose.rotation * Vector3::z();
        let cap_at = |end: Vector3<f64>, consumed: &[bool], skip: Option<usize>| {
            shapes.iter().enumerate().position(|(k, (s, p))| {
                !consumed[k]
                    && Some(k) != skip
                    && matches!(s, Shape::Sphere { radius: r } if (r - radius).abs() < GEOM_EPS)
                    && (p.translation.vector - end).norm() < GEOM_EPS
            })
        };
        let top = cap_at(
            pose.translation.vector + axis * half_height,
            &consumed,
            None,
        );
        let bottom = cap_at(pose.translation.vector - axis * half_height, &consumed, top);
        if let (Some(a), Some(b)) = (top, bottom) {
            consumed[a] = true;
            consumed[b] = true;
            capsule[i] = true;
        }
    }
    shapes
        .into_iter()
        .enumerate()
        .filter(|(i, _)| !consumed[*i])
        .map(|(i, (shape, pose))| match shape {
            Shape::Cylinder {
                radius,
                half_height,
            } if capsule[i] => (
                Shape::Capsule {
                    radius: radius + URDF_CYLINDER_MARGIN,
                    half_height,
                },
                pose,
            ),
            Shape::Cylinder {
                radius,
                half_height,
            } => (
                Shape::Cylinder {
                    radius: radius + URDF_CYLINDER_MARGIN,
                    half_height: half_height + URDF_CYLINDER_MARGIN,
                },
                pose,
            ),
            _ => (shape, pose),
        })
        .collect()
}

/// Folds the fixed transforms along the tcp path into the 7-joint chain IK
/// iterates over.
fn arm_chain(links: &[LinkData], tcp_path: &[usize]) -> ArmChain {
    let mut pre = [Pose::identity(); ARM_DOF];
    let mut axis = [Vector3::z(); ARM_DOF];
    let mut acc = Pose::identity();
    let mut k = 0usize; // next arm joint to place
    for &i in tcp_path {
        let l = &links[i];
        match l.motion {
            Motion::Revolute { index, .. }
            | Motion::RevoluteZ { index }
            | Motion::Prismatic { index, .. }
                if index < 3 =>
            {
                // A base joint: the arm chain starts in the base link's frame.
                acc = Pose::identity();
            }
            Motion::Revolute { axis: a, .. } => {
                pre[k] = acc * l.origin;
                axis[k] = a;
                acc = Pose::identity();
                k += 1;
            }
            Motion::RevoluteZ { .. } => {
                pre[k] = acc * l.origin;
                axis[k] = Vector3::z();
                acc = Pose::identity();
                k += 1;
            }
            Motion::Prismatic { .. } | Motion::Fixed => acc *= l.origin,
        }
    }
    let tail = acc;
    let reach = pre[1..]
        .iter()
        .map(|p| p.translation.vector.norm())
        .sum::<f64>()
        + tail.translation.vector.norm();
    ArmChain {
        kernel: crate::model::ArmKernel::new(&pre, &axis, &tail),
        pre,
        reach,
    }
}
