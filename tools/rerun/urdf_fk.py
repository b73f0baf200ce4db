"""A URDF's links, their primitive visuals and forward kinematics, in pure Python (numpy).

Enough for the viewer: fixed, revolute, continuous and prismatic joints; box, cylinder and
sphere visuals (a mesh is left out, and said). The root link is the world frame, as in
this project's URDFs (base_x, base_y, base_yaw move the base on the floor).
"""

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np


class UrdfError(Exception):
    """The URDF cannot be read."""


def _floats(text, n, where):
    try:
        values = [float(x) for x in (text or "").split()]
    except ValueError:
        values = []
    if len(values) != n:
        raise UrdfError(f"{where}: expected {n} numbers, got {text!r}")
    return values


def _rpy(r, p, y):
    """The rotation matrix of URDF roll-pitch-yaw (fixed axes x, then y, then z)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), \
        math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _origin(elem, where):
    """The 4x4 transform of an element's <origin> (identity without one)."""
    m = np.eye(4)
    o = elem.find("origin")
    if o is not None:
        m[:3, :3] = _rpy(*_floats(o.get("rpy", "0 0 0"), 3, f"{where} origin rpy"))
        m[:3, 3] = _floats(o.get("xyz", "0 0 0"), 3, f"{where} origin xyz")
    return m


def _axis_angle(axis, angle):
    x, y, z = axis
    c, s, t = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    return np.array([[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
                     [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
                     [t * x * z - s * y, t * y * z + s * x, t * z * z + c]])


@dataclass
class Visual:
    origin: np.ndarray  # 4x4, in the link's frame
    kind: str  # "box" | "cylinder" | "sphere"
    size: tuple  # box: half sizes; cylinder: (radius, length); sphere: (radius,)
    rgba: tuple  # 0..1


@dataclass
class Joint:
    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray
    axis: tuple


class Robot:
    """A URDF: ``links`` (name -> [Visual]), ``joints`` in tree order from the root, and
    ``poses(values)``: every link's world pose for the moving joints' values by name."""

    def __init__(self, path):
        try:
            root = ET.parse(path).getroot()
        except (OSError, ET.ParseError) as e:
            raise UrdfError(f"{path}: cannot read the URDF: {e}") from None
        colours = {m.get("name"): m.find("color") for m in root.findall("material")}
        self.skipped = 0  # visuals that are not primitives (meshes)
        self.links = {}
        for link in root.findall("link"):
            name = link.get("name")
            visuals = []
            for v in link.findall("visual"):
                where = f"{path}: link {name}"
                geom = v.find("geometry")
                shape = geom[0] if geom is not None and len(geom) else None
                mat = v.find("material")
                colour = mat.find("color") if mat is not None else None
                if colour is None and mat is not None:
                    colour = colours.get(mat.get("name"))
                rgba = tuple(_floats(colour.get("rgba"), 4, where)) if colour is not None \
                    else (0.7, 0.7, 0.7, 1.0)
                if shape is None:
                    continue
                if shape.tag == "box":
                    size = tuple(s / 2 for s in _floats(shape.get("size"), 3, where))
                elif shape.tag == "cylinder":
                    size = (_floats(shape.get("radius"), 1, where)[0],
                            _floats(shape.get("length"), 1, where)[0])
                elif shape.tag == "sphere":
                    size = (_floats(shape.get("radius"), 1, where)[0],)
                else:
                    self.skipped += 1
                    continue
                visuals.append(Visual(_origin(v, where), shape.tag, size, rgba))
            self.links[name] = visuals
        joints = {}
        for j in root.findall("joint"):
            name, kind = j.get("name"), j.get("type")
            parent, child = j.find("parent"), j.find("child")
            if parent is None or child is None:
                raise UrdfError(f"{path}: joint {name} lacks its parent or child")
            axis = _floats(j.find("axis").get("xyz"), 3, f"{path}: joint {name} axis") \
                if j.find("axis") is not None else [1.0, 0.0, 0.0]
            norm = math.sqrt(sum(a * a for a in axis)) or 1.0
            joints[child.get("link")] = Joint(name, kind, parent.get("link"), child.get("link"),
                                              _origin(j, f"{path}: joint {name}"),
                                              tuple(a / norm for a in axis))
        roots = [n for n in self.links if n not in joints]
        if len(roots) != 1:
            raise UrdfError(f"{path}: expected one root link, found {roots}")
        self.root = roots[0]
        # Parents before children.
        self.joints, frontier = [], [self.root]
        while frontier:
            parent = frontier.pop(0)
            for j in joints.values():
                if j.parent == parent:
                    self.joints.append(j)
                    frontier.append(j.child)
        self.joint_names = {j.name for j in self.joints}

    def poses(self, values):
        """{link name: 4x4 world pose} for ``values`` {joint name: value} (a moving joint not
        in it at 0)."""
        out = {self.root: np.eye(4)}
        for j in self.joints:
            m = out[j.parent] @ j.origin
            v = values.get(j.name, 0.0)
            if j.kind in ("revolute", "continuous"):
                motion = np.eye(4)
                motion[:3, :3] = _axis_angle(j.axis, v)
                m = m @ motion
            elif j.kind == "prismatic":
                motion = np.eye(4)
                motion[:3, 3] = [a * v for a in j.axis]
                m = m @ motion
            out[j.child] = m
        return out


def quat_xyzw(m):
    """The unit quaternion (x, y, z, w) of a rotation matrix (Shepperd's method)."""
    r = m[:3, :3]
    t = r[0, 0] + r[1, 1] + r[2, 2]
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = ((r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4)
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
        q = (s / 4, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s)
    elif r[1, 1] > r[2, 2]:
        s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
        q = ((r[0, 1] + r[1, 0]) / s, s / 4, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s)
    else:
        s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
        q = ((r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, s / 4, (r[1, 0] - r[0, 1]) / s)
    return q


def matrix(pose):
    """The 4x4 matrix of a pose ((x, y, z), (qx, qy, qz, qw))."""
    (x, y, z), (qx, qy, qz, qw) = pose
    m = np.eye(4)
    m[:3, :3] = [[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                 [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                 [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]]
    m[:3, 3] = (x, y, z)
    return m


def pose(m):
    """The pose ((x, y, z), (qx, qy, qz, qw)) of a 4x4 matrix."""
    return tuple(float(v) for v in m[:3, 3]), tuple(float(v) for v in quat_xyzw(m))
