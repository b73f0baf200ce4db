"""The PyBullet world of a plan: robots from their URDFs, fixed and movable
objects from the JSON shapes, and ``World.show(k)`` to put everything where
sample ``k`` says (kinematic replay: joint states and poses are set, physics
is never stepped). A plan densified from its knots (hcsp-plan/2 without samples) gets its
objects' poses here, from PyBullet's forward kinematics of the gripper link.
"""

import contextlib
import ctypes
import os
import sys

import dense


@contextlib.contextmanager
def quiet_stdout():
    """Silences Bullet's C-level chatter ("pybullet build time", "No inertial
    data for link"), which goes to file descriptor 1 through C's stdio, not
    through Python's ``sys.stdout``, and would mix with the check's report."""
    sys.stdout.flush()
    libc = ctypes.CDLL(None)
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        libc.fflush(None)
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


with quiet_stdout():
    import pybullet as p


def connect(mode=None):
    """A new PyBullet client (DIRECT by default), without the build-time banner."""
    with quiet_stdout():
        return p.connect(p.DIRECT if mode is None else mode)

# Colours (RGBA) for the renderer and the GUI.
FIXED_RGBA = (0.62, 0.52, 0.42, 1.0)
FLOOR_RGBA = (0.9, 0.9, 0.88, 1.0)
REGION_RGBA = (0.35, 0.7, 0.35, 1.0)
MOVABLE_RGBA = [
    (0.85, 0.2, 0.2, 1.0),
    (0.2, 0.4, 0.85, 1.0),
    (0.95, 0.75, 0.1, 1.0),
    (0.6, 0.25, 0.75, 1.0),
    (0.1, 0.7, 0.7, 1.0),
    (0.95, 0.5, 0.1, 1.0),
]


class WorldError(Exception):
    """The plan does not fit its robot models (unknown joint or link names)."""


def _collision_shape(client, kind, params):
    if kind == "box":
        return p.createCollisionShape(p.GEOM_BOX, halfExtents=params["half_extents"],
                                      physicsClientId=client)
    if kind == "sphere":
        return p.createCollisionShape(p.GEOM_SPHERE, radius=params["radius"],
                                      physicsClientId=client)
    # PyBullet's cylinder height is the full length; its capsule height is the
    # cylinder part's length (the distance between the caps' centres), which is
    # exactly twice our half_height (checked in test_replay.py).
    geom = p.GEOM_CYLINDER if kind == "cylinder" else p.GEOM_CAPSULE
    return p.createCollisionShape(geom, radius=params["radius"],
                                  height=2.0 * params["half_height"], physicsClientId=client)


def _visual_shape(client, kind, params, rgba):
    if kind == "box":
        return p.createVisualShape(p.GEOM_BOX, halfExtents=params["half_extents"],
                                   rgbaColor=rgba, physicsClientId=client)
    if kind == "sphere":
        return p.createVisualShape(p.GEOM_SPHERE, radius=params["radius"], rgbaColor=rgba,
                                   physicsClientId=client)
    geom = p.GEOM_CYLINDER if kind == "cylinder" else p.GEOM_CAPSULE
    return p.createVisualShape(geom, radius=params["radius"], length=2.0 * params["half_height"],
                               rgbaColor=rgba, physicsClientId=client)


class RobotBody:
    """One robot in PyBullet: its body, joint indices in the plan's q order,
    link names by index (-1 = the URDF root) and its gripper links."""

    def __init__(self, client, robot):
        self.name = robot.name
        with quiet_stdout():
            # Self-collision between every pair of links, parent and child
            # included (PyBullet skips those by default): the only pairs left
            # out are the plan's allowed_collisions, switched off below.
            self.body = p.loadURDF(robot.urdf, useFixedBase=True,
                                   flags=p.URDF_USE_SELF_COLLISION
                                   | p.URDF_USE_SELF_COLLISION_INCLUDE_PARENT,
                                   physicsClientId=client)
        n = p.getNumJoints(self.body, physicsClientId=client)
        root = p.getBodyInfo(self.body, physicsClientId=client)[0].decode()
        self.link_names = {-1: root}
        joint_index, parent, joint_limits = {}, {}, {}
        for j in range(n):
            info = p.getJointInfo(self.body, j, physicsClientId=client)
            jname, jtype = info[1].decode(), info[2]
            joint_index[jname] = j
            self.link_names[j] = info[12].decode()  # joint j's child is link j
            parent[j] = info[16]
            if jtype in (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC):
                joint_limits[jname] = (info[8], info[9])
        link_index = {v: k for k, v in self.link_names.items()}
        missing = [j for j in robot.joints if j not in joint_index]
        if missing:
            raise WorldError(f"robot {robot.name}: joints {missing} are not in {robot.urdf}")
        self.joints = [joint_index[j] for j in robot.joints]
        self.joint_names = list(robot.joints)
        self.joint_limits = [joint_limits.get(j) for j in robot.joints]
        if robot.gripper_link not in link_index:
            raise WorldError(f"robot {robot.name}: gripper link {robot.gripper_link!r} "
                             f"is not in {robot.urdf}")
        self.tcp = link_index[robot.gripper_link]
        # The gripper: every link strictly below the last moving joint's child
        # link (flange, hand, fingers, tcp) -- the links that may touch a held
        # object (docs/plan-format.md, robots[i].gripper_link).
        last = self.joints[-1]

        def below(link):
            while link != -1:
                link = parent[link]
                if link == last:
                    return True
            return False

        self.gripper = {j for j in range(n) if below(j)}
        if self.tcp not in self.gripper:
            raise WorldError(f"robot {robot.name}: gripper link {robot.gripper_link!r} is not "
                             f"below the last joint {robot.joints[-1]!r}")
        self.allowed = set()
        for a, b in robot.allowed_collisions:
            if a not in link_index or b not in link_index:
                raise WorldError(f"robot {robot.name}: allowed pair ({a}, {b}) names a link "
                                 f"that is not in {robot.urdf}")
            la, lb = link_index[a], link_index[b]
            self.allowed.add((min(la, lb), max(la, lb)))
            # Bullet then never reports the pair (its own self-collision filter).
            p.setCollisionFilterPair(self.body, self.body, la, lb, 0, physicsClientId=client)
        # Never stepped, so never asleep; said anyway, since Bullet skips pairs
        # of sleeping bodies.
        for link in range(-1, n):
            p.changeDynamics(self.body, link,
                             activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING,
                             physicsClientId=client)

    def link(self, index):
        return self.link_names.get(index, f"link#{index}")


class World:
    """Everything of one plan in one PyBullet client."""

    def __init__(self, plan, client, visuals=False):
        self.plan = plan
        self.client = client
        p.setGravity(0, 0, 0, physicsClientId=client)
        self.robots = [RobotBody(client, r) for r in plan.robots]
        if plan.objects is None:
            plan.objects = dense.objects([m.pose for m in plan.movable], plan.extra["moves"],
                                         plan.times, plan.q, self.attach)
        self.fixed = []
        for f in plan.fixed:
            kind, params = f.shape
            vis = _visual_shape(client, kind, params, FIXED_RGBA) if visuals else -1
            self.fixed.append(p.createMultiBody(
                baseMass=0, baseCollisionShapeIndex=_collision_shape(client, kind, params),
                baseVisualShapeIndex=vis, basePosition=f.pose[0], baseOrientation=f.pose[1],
                physicsClientId=client))
        # Movable objects get a mass so that Bullet computes their contacts with
        # the (static) fixed objects; gravity is off and nothing is stepped.
        self.movable = []
        for i, m in enumerate(plan.movable):
            kind, params = m.shape
            rgba = MOVABLE_RGBA[i % len(MOVABLE_RGBA)]
            vis = _visual_shape(client, kind, params, rgba) if visuals else -1
            pose = plan.objects[0][i]
            b = p.createMultiBody(
                baseMass=1.0, baseCollisionShapeIndex=_collision_shape(client, kind, params),
                baseVisualShapeIndex=vis, basePosition=pose[0], baseOrientation=pose[1],
                physicsClientId=client)
            p.changeDynamics(b, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING,
                             physicsClientId=client)
            self.movable.append(b)
        if visuals:
            self._decor()
        # body id -> ("robot", r) | ("fixed", f) | ("movable", m)
        self.kind = {}
        for i, r in enumerate(self.robots):
            self.kind[r.body] = ("robot", i)
        for i, b in enumerate(self.fixed):
            self.kind[b] = ("fixed", i)
        for i, b in enumerate(self.movable):
            self.kind[b] = ("movable", i)
        self.shown = None

    def _decor(self):
        """Visual-only floor and region patches (no collision shape: never in a check)."""
        lo, hi = self.bounds()
        cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
        he = [(hi[0] - lo[0]) / 2 + 0.3, (hi[1] - lo[1]) / 2 + 0.3, 0.005]
        floor = p.createVisualShape(p.GEOM_BOX, halfExtents=he, rgbaColor=FLOOR_RGBA,
                                    physicsClientId=self.client)
        p.createMultiBody(baseMass=0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=floor,
                          basePosition=[cx, cy, -0.006], physicsClientId=self.client)
        for g in self.plan.regions:
            v = p.createVisualShape(p.GEOM_BOX, halfExtents=[g.half_extents[0],
                                                             g.half_extents[1], 0.001],
                                    rgbaColor=REGION_RGBA, physicsClientId=self.client)
            pos = (g.pose[0][0], g.pose[0][1], g.pose[0][2] + 0.0011)
            p.createMultiBody(baseMass=0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=v,
                              basePosition=pos, baseOrientation=g.pose[1],
                              physicsClientId=self.client)

    def bounds(self):
        """The xy box around the fixed objects, the regions and the robots' start bases."""
        xs, ys = [], []
        for b in self.fixed:
            lo, hi = p.getAABB(b, physicsClientId=self.client)
            xs += [lo[0], hi[0]]
            ys += [lo[1], hi[1]]
        for q in self.plan.q[0]:
            xs.append(q[0])
            ys.append(q[1])
        if not xs:
            return (-1.0, -1.0), (1.0, 1.0)
        return (min(xs), min(ys)), (max(xs), max(ys))

    def show(self, k):
        """Puts every robot and object where sample k says."""
        plan, c = self.plan, self.client
        for r, q in zip(self.robots, plan.q[k]):
            p.resetJointStatesMultiDof(r.body, r.joints, [[v] for v in q], physicsClientId=c)
        for b, pose in zip(self.movable, plan.objects[k]):
            p.resetBasePositionAndOrientation(b, pose[0], pose[1], physicsClientId=c)
        self.shown = k

    def tcp_pose(self, r):
        """Robot r's gripper-link frame in the world, by PyBullet's forward kinematics."""
        s = p.getLinkState(self.robots[r].body, self.robots[r].tcp,
                           computeForwardKinematics=True, physicsClientId=self.client)
        return s[4], s[5]

    def tcp_at(self, r, q):
        """Robot r's gripper-link frame at configuration q (the robot is moved
        there; ``restore(r)`` puts it back to the shown sample)."""
        robot = self.robots[r]
        p.resetJointStatesMultiDof(robot.body, robot.joints, [[v] for v in q],
                                   physicsClientId=self.client)
        return self.tcp_pose(r)

    def attach(self, r, q, grasp):
        """The world pose of an object robot r holds with ``grasp`` at configuration q."""
        pos, orn = self.tcp_at(r, q)
        pos, orn = p.multiplyTransforms(pos, orn, grasp[0], grasp[1], physicsClientId=self.client)
        return tuple(pos), tuple(orn)

    def restore(self, r):
        robot = self.robots[r]
        p.resetJointStatesMultiDof(robot.body, robot.joints,
                                   [[v] for v in self.plan.q[self.shown][r]],
                                   physicsClientId=self.client)

    def describe(self, body, link):
        kind, i = self.kind[body]
        if kind == "robot":
            return f"robot {self.robots[i].name} link {self.robots[i].link(link)}"
        if kind == "fixed":
            return f"fixed {self.plan.fixed[i].name}"
        return f"object {self.plan.movable[i].name}"
