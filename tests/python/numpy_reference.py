"""Independent numpy implementations of what hudor computes, written from the definitions (the paper,
the URDF), not from the C++ code: the tests check hudor against them, bench/python times them
against hudor. Vectorised where numpy allows, as a researcher would write them.

- object_motion: [tx, ty] the centroid's shift since frame 0 and rot = (1/K) sum (p_t - c_t) x (p_0 - c_0)
  over the K points scored in frame t and in frame 0 (every point when occluded estimates count);
- object_rewards: r_t = -scale |W (T_R^t - T_H^t)|, dense or on the last k frames, truncated or resampled;
- sinkhorn: Sinkhorn-Knopp as POT's ot.sinkhorn (u = 1/n; v = b / K^T u, u = a / K v);
- point_ot_rewards, image_ot_rewards: the OT baselines on top of it;
- UrdfKinematics: tip positions and the geometric Jacobian of a URDF's chains, batched over (M, dof).
"""
import math
import xml.etree.ElementTree as ET

import numpy as np


def object_motion(positions, visible=None, use_occluded=True, normalise=None):
    p = np.asarray(positions, np.float64)
    if normalise is not None:
        p = p / np.array(normalise[:2])
    T, N = p.shape[:2]
    w = np.ones((T, N)) if use_occluded or visible is None else (visible & visible[0]).astype(np.float64)
    k = w.sum(1)
    c_t = np.einsum("tn,tnd->td", w, p) / k[:, None]
    c_0 = np.einsum("tn,nd->td", w, p[0]) / k[:, None]
    a = p - c_t[:, None]
    b = p[0][None] - c_0[:, None]
    rot = (w * (a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0])).sum(1) / k
    if normalise is not None:
        rot = rot / normalise[2]
    return np.column_stack([c_t - c_0, rot])


def object_rewards(human, robot, rotation=False, last=0, scale=1.0, weights=(1, 1, 1), resample=False):
    length = robot.shape[0] if resample else min(human.shape[0], robot.shape[0])
    if resample:
        s = np.linspace(0, human.shape[0] - 1, length)
        human = np.stack([np.interp(s, np.arange(human.shape[0]), human[:, a]) for a in range(3)], axis=1)
    w = np.array(weights, float) * np.array([1, 1, 1 if rotation else 0])
    r = -scale * np.linalg.norm(w * (robot[:length] - human[:length]), axis=1)
    if last:
        r[:max(0, length - last)] = 0
    return r


def sinkhorn(a, b, cost, eps=0.01, iterations=100, tolerance=1e-9):
    """Stops when |v K^T u - b| < tolerance, checked every iteration."""
    K = np.exp(-cost / eps)
    u, v = np.full(len(a), 1.0 / len(a)), np.ones(len(b))
    for it in range(iterations):
        ktu = K.T @ u
        if it > 0 and np.linalg.norm(v * ktu - b) < tolerance:
            break
        v = b / ktu
        u = a / (K @ v)
    return u[:, None] * K * v[None, :]


def point_ot_rewards(human, robot, size=(640, 480), max_points=256):
    """Every point scored (occluded estimates count), at most max_points taken evenly."""
    out = []
    for t in range(min(len(human), len(robot))):
        sets = []
        for p in (robot[t], human[t]):
            k = min(len(p), max_points)
            sets.append(np.asarray(p, np.float64)[np.arange(k) * len(p) // k] / np.array(size))
        x, y = sets
        cost = ((x[:, None, :] - y[None, :, :]) ** 2).sum(2)
        plan = sinkhorn(np.full(len(x), 1 / len(x)), np.full(len(y), 1 / len(y)), cost)
        out.append(-(plan * cost).sum())
    return np.array(out)


def cosine_cost(x, y):
    return 1 - (x @ y.T) / np.linalg.norm(x, axis=1)[:, None] / np.linalg.norm(y, axis=1)[None, :]


def image_ot_rewards(robot, human):
    cost = cosine_cost(robot, human)
    plan = sinkhorn(np.full(len(robot), 1 / len(robot)), np.full(len(human), 1 / len(human)), cost)
    return -(plan * cost).sum(1)


def _rotation(axis, angle):
    """(M, 4, 4) rotations about a unit axis by angles (M,) (Rodrigues)."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    out = np.tile(np.eye(4), (len(angle), 1, 1))
    out[:, :3, :3] = np.eye(3) + s * k + (1 - c) * (k @ k)
    return out


def _origin(element):
    xyz = [float(v) for v in (element.get("xyz") or "0 0 0").split()] if element is not None else [0, 0, 0]
    r, p, y = [float(v) for v in (element.get("rpy") or "0 0 0").split()] if element is not None else [0, 0, 0]
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    out = np.eye(4)
    out[:3, :3] = rz @ ry @ rx
    out[:3, 3] = xyz
    return out


class UrdfKinematics:
    """The tips of a URDF's kinematic tree (no mimic joints), q in joint_names order."""

    def __init__(self, urdf, joint_names, tip_names):
        self.joints = {}
        for j in ET.parse(urdf).getroot().iter("joint"):
            axis = j.find("axis")
            a = np.array([float(v) for v in (axis.get("xyz") if axis is not None else "1 0 0").split()])
            self.joints[j.find("child").get("link")] = (j.find("parent").get("link"), _origin(j.find("origin")),
                                                      a / np.linalg.norm(a), j.get("type"), j.get("name"))
        self.index = {name: i for i, name in enumerate(joint_names)}
        self.tips = list(tip_names)
        self.dof = len(joint_names)

    def _frames(self, q):
        """Each link's pose (M, 4, 4), and for each moving joint its axis and origin in the root frame."""
        poses, axes = {}, {}

        def pose(link):
            if link in poses:
                return poses[link]
            if link not in self.joints:
                poses[link] = np.tile(np.eye(4), (len(q), 1, 1))
                return poses[link]
            parent, origin, axis, kind, name = self.joints[link]
            at_joint = pose(parent) @ origin
            if kind in ("revolute", "continuous"):
                poses[link] = at_joint @ _rotation(axis, q[:, self.index[name]])
            elif kind == "prismatic":
                shift = np.tile(np.eye(4), (len(q), 1, 1))
                shift[:, :3, 3] = axis * q[:, self.index[name], None]
                poses[link] = at_joint @ shift
            else:
                poses[link] = at_joint
            if kind != "fixed":
                axes[link] = (name, kind, at_joint[:, :3, :3] @ axis, at_joint[:, :3, 3])
            return poses[link]

        for tip in self.tips:
            pose(tip)
        return poses, axes

    def tip_positions(self, q):
        q = np.atleast_2d(q)
        poses, _ = self._frames(q)
        return np.stack([poses[t][:, :3, 3] for t in self.tips], axis=1)

    def tip_jacobian(self, q):
        q = np.atleast_2d(q)
        poses, axes = self._frames(q)
        jac = np.zeros((len(q), 3 * len(self.tips), self.dof))
        for t, tip in enumerate(self.tips):
            p = poses[tip][:, :3, 3]
            link = tip
            while link in self.joints:
                if link in axes:
                    name, kind, z, origin = axes[link]
                    column = z if kind == "prismatic" else np.cross(z, p - origin)
                    jac[:, 3 * t:3 * t + 3, self.index[name]] = column
                link = self.joints[link][0]
        return jac
