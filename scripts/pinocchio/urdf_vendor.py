#!/usr/bin/env python3
"""Vendor URDFs from the example-robot-data wheel into tests/data/urdf/, text only.

Removes the <visual>, <collision>, <gazebo> and <transmission> elements (meshes, materials,
simulator plugins, actuator wiring): none of them enters the rigid-body dynamics, and the meshes
they point to are not vendored. Everything else, comments included, is kept byte for byte. Then
checks that Pinocchio builds the same model from the stripped file as from the original (same
joints, same M and nle at a random state), so the stripping provably changed no dynamics.

    pip download example-robot-data==6.0.0 --no-deps -d /tmp/erd && unzip -q -d /tmp/erd/x /tmp/erd/*.whl
    python3 scripts/pinocchio/urdf_vendor.py /tmp/erd/x/cmeel.prefix/share/example-robot-data/robots
"""

import os
import re
import sys

import numpy as np
import pinocchio as pin

ROBOTS = {
    "ur5_robot.urdf": "ur_description/urdf/ur5_robot.urdf",
    "panda.urdf": "panda_description/urdf/panda.urdf",
    "kinova.urdf": "kinova_description/robots/kinova.urdf",
    "solo.urdf": "solo_description/robots/solo.urdf",
}
STRIPPED = ("visual", "collision", "gazebo", "transmission")


def strip(text):
    for tag in STRIPPED:
        # An element with its content (these never nest in themselves), or a self-closed one,
        # together with the indentation before it and the line break after it.
        text = re.sub(r"[ \t]*<%s\b[^>]*?/>[ \t]*\n?" % tag, "", text)
        text = re.sub(r"[ \t]*<%s\b.*?</%s>[ \t]*\n?" % (tag, tag), "", text, flags=re.S)
    return text


def same_dynamics(original, stripped):
    a = pin.buildModelFromXML(original, mimic=True)
    b = pin.buildModelFromXML(stripped, mimic=True)
    assert list(a.names) == list(b.names), "joint names changed"
    rng = np.random.default_rng(0)
    q = pin.randomConfiguration(a, -np.ones(a.nq), np.ones(a.nq))
    v = rng.uniform(-1, 1, a.nv)
    da, db = a.createData(), b.createData()
    assert np.array_equal(pin.crba(a, da, q), pin.crba(b, db, q)), "M changed"
    assert np.array_equal(pin.nonLinearEffects(a, da, q, v), pin.nonLinearEffects(b, db, q, v))


def main(robots, out):
    for name, path in ROBOTS.items():
        with open(os.path.join(robots, path)) as f:
            original = f.read()
        stripped = strip(original)
        same_dynamics(original, stripped)
        with open(os.path.join(out, name), "w") as f:
            f.write(stripped)
        print(f"{path}: {len(original)} -> {len(stripped)} bytes")


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    main(sys.argv[1], os.path.join(here, "..", "..", "tests", "data", "urdf"))
