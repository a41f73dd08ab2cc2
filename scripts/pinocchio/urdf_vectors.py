#!/usr/bin/env python3
"""Reference dynamics of the vendored URDFs from Pinocchio, for `wip-runtime/tests/urdf.rs`.

For each robot in tests/data/urdf/ this writes `<robot>.pinocchio.txt`: at 3 fixed pseudo-random
states (q, q̇, q̈ uniform in [-1, 1], seeded), Pinocchio's M (`crba`, upper triangle mirrored),
C q̇ + G (`nonLinearEffects`), G (`computeGeneralizedGravity`) and τ = M q̈ + C q̇ + G (`rnea`).

Everything is written in *our* coordinate order and naming (wip_runtime::urdf module docs),
computed here independently of the Rust loader:

- coordinates are the movable joints in depth-first pre-order from the root link, a link's child
  joints in file order, fixed joints contributing none and mimic joints none; names are the joint
  names sanitized to Rust identifiers; a floating base added in Rust with `with_base` (solo) is
  Pinocchio's root joint, a composite PX·PY·PZ·RZ·RY·RX, the same elementary joints in the same
  order;
- Pinocchio orders siblings its own way and gives a continuous joint two configuration entries
  (cos q, sin q) but one velocity, so each of our coordinates is mapped to Pinocchio's idx_q /
  idx_v through its joint's name;
- mimic joints are Pinocchio's own (`mimic=True`, JointModelMimic, nq = nv = 0), so the reduced
  dynamics M = Gᵀ H G, τ = Gᵀ τ_full come from Pinocchio directly;
- the loader snaps rpy angles within 1e-6 rad of a multiple of π/2 to that multiple and
  normalizes axes (components below 1e-9 dropped); Pinocchio does not, so the same snapping is
  applied to the URDF text before Pinocchio reads it (otherwise `1.57079632679` would differ
  from π/2 by 5e-12 and the comparison could not be held to 1e-12).

    python3 scripts/pinocchio/urdf_vectors.py        # rewrites tests/data/urdf/*.pinocchio.txt
"""

import math
import os
import re
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "..", "tests", "data", "urdf")
STATES = 3
SEED = 12

# robot file -> floating base added in front of the URDF (our coordinate names), or None.
ROBOTS = {
    "ur5_robot.urdf": None,
    "panda.urdf": None,
    "kinova.urdf": None,
    "solo.urdf": ["base_x", "base_y", "base_z", "base_rz", "base_ry", "base_rx"],
}

RUST_KEYWORDS = set(
    "as break const continue crate else enum extern false fn for if impl in let loop match mod "
    "move mut pub ref return self Self static struct super trait true type unsafe use where while "
    "async await dyn abstract become box do final macro override priv typeof unsized virtual "
    "yield try gen".split()
)


def sanitize(name):
    s = re.sub(r"[^A-Za-z0-9_]", "_", name)
    if s[:1].isdigit():
        s = "j_" + s
    if s in RUST_KEYWORDS:
        s += "_"
    return s


def snap_angle(a):
    k = round(a / (math.pi / 2))
    return k * (math.pi / 2) if abs(a - k * (math.pi / 2)) < 1e-6 else a


def snap_axis(v):
    v = np.array(v, dtype=float)
    v /= np.linalg.norm(v)
    v[np.abs(v) < 1e-9] = 0.0
    return v / np.linalg.norm(v)


def snapped(text):
    def rpy(m):
        return 'rpy="%s"' % " ".join(repr(snap_angle(float(x))) for x in m.group(1).split())

    def axis(m):
        v = [float(x) for x in m.group(2).split()]
        if not any(v):  # ignored on fixed joints, where such axes occur
            return m.group(0)
        return '%sxyz="%s"' % (m.group(1), " ".join(repr(float(x)) for x in snap_axis(v)))

    text = re.sub(r'rpy="([^"]*)"', rpy, text)
    return re.sub(r'(<axis\s+)xyz="([^"]*)"', axis, text)


def our_coordinates(text):
    """(coordinate name, URDF joint name) in our order; movable, non-mimic joints only."""
    robot = ET.fromstring(text)
    joints = [j for j in robot if j.tag == "joint"]
    children = {}
    child_links = set()
    for j in joints:
        children.setdefault(j.find("parent").get("link"), []).append(j)
        child_links.add(j.find("child").get("link"))
    (root,) = [l.get("name") for l in robot if l.tag == "link" and l.get("name") not in child_links]
    out = []

    def visit(link):
        for j in children.get(link, []):
            if j.get("type") not in ("fixed", "floating", "planar") and j.find("mimic") is None:
                out.append((sanitize(j.get("name")), j.get("name")))
            assert j.get("type") not in ("floating", "planar"), "not needed by the vendored robots"
            visit(j.find("child").get("link"))

    visit(root)
    return out


def build(text, base):
    if base is None:
        return pin.buildModelFromXML(text, mimic=True)
    root = pin.JointModelComposite()
    for j in (pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(),
              pin.JointModelRZ(), pin.JointModelRY(), pin.JointModelRX()):
        root.addJoint(j)
    return pin.buildModelFromXML(text, root, "root_joint", mimic=True)


def fmt(values):
    return " ".join(repr(float(x)) for x in values)


def main():
    for robot, base in ROBOTS.items():
        with open(os.path.join(DATA, robot)) as f:
            text = snapped(f.read())
        model = build(text, base)
        data = model.createData()
        coords = our_coordinates(text)
        # (name, Pinocchio idx_q, idx_v, nq) per our coordinate.
        slots = []
        if base is not None:
            jid = model.getJointId("root_joint")
            for k, name in enumerate(base):
                slots.append((name, model.idx_qs[jid] + k, model.idx_vs[jid] + k, 1))
        for name, joint in coords:
            jid = model.getJointId(joint)
            assert jid < model.njoints, joint
            slots.append((name, model.idx_qs[jid], model.idx_vs[jid], model.nqs[jid]))
        n = len(slots)
        assert n == model.nv, (robot, n, model.nv)
        perm = [s[2] for s in slots]
        rng = np.random.default_rng(SEED)
        out = [
            f"# Pinocchio {pin.__version__} reference dynamics of {robot}, generated by",
            "# scripts/pinocchio/urdf_vectors.py (see its docstring): our coordinate order,",
            "# rpy/axis snapping applied before Pinocchio read the file, gravity (0, 0, -9.81),",
            f"# {STATES} states from numpy default_rng({SEED}) uniform in [-1, 1].",
            "# Lines: `coordinates <names>`, then per state s: `q s ...`, `qd s ...`, `qdd s ...`,",
            "# `M s <row> ...` (n rows), `nle s ...` (C q̇ + G), `gravity s ...`, `tau s ...`",
            "# (M q̈ + C q̇ + G, Pinocchio rnea).",
            "coordinates " + " ".join(s[0] for s in slots),
        ]
        for s in range(STATES):
            q, qd, qdd = (rng.uniform(-1.0, 1.0, n) for _ in range(3))
            q_pin = np.zeros(model.nq)
            v_pin, a_pin = np.zeros(model.nv), np.zeros(model.nv)
            for i, (_, iq, iv, nq) in enumerate(slots):
                if nq == 2:  # continuous: (cos, sin)
                    q_pin[iq], q_pin[iq + 1] = math.cos(q[i]), math.sin(q[i])
                else:
                    q_pin[iq] = q[i]
                v_pin[iv], a_pin[iv] = qd[i], qdd[i]
            m = pin.crba(model, data, q_pin).copy()
            m = np.triu(m) + np.triu(m, 1).T
            nle = pin.nonLinearEffects(model, data, q_pin, v_pin).copy()
            g = pin.computeGeneralizedGravity(model, data, q_pin).copy()
            tau = pin.rnea(model, data, q_pin, v_pin, a_pin).copy()
            out += [f"q {s} " + fmt(q), f"qd {s} " + fmt(qd), f"qdd {s} " + fmt(qdd)]
            out += [f"M {s} {r} " + fmt(m[perm[r], perm]) for r in range(n)]
            out += [f"nle {s} " + fmt(nle[perm]), f"gravity {s} " + fmt(g[perm])]
            out += [f"tau {s} " + fmt(tau[perm])]
        name = os.path.join(DATA, robot.replace(".urdf", ".pinocchio.txt"))
        with open(name, "w") as f:
            f.write("\n".join(out) + "\n")
        print(f"{robot}: n = {n}, nq_pinocchio = {model.nq} -> {name}")


if __name__ == "__main__":
    main()
