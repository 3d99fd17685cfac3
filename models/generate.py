#!/usr/bin/env python3
"""Writes the bundled URDF models: models/uam.urdf and models/objects/*.urdf.

The URDF files are generated, checked in, and must not be edited by hand: change the numbers here,
run `python3 models/generate.py`, and update models/README.md, which states every dimension with
its reason. `python3 models/generate.py --check` exits non-zero when a checked-in file differs from
what this script writes (a CTest runs it).

Conventions: SI units and radians; every link frame is axis-aligned with its parent at the zero
configuration unless an `rpy` says otherwise; geometry is primitive only (boxes and spheres for
collision, boxes, spheres and cylinders for visuals). Composite links get their mass split over
their collision parts (by volume unless a part carries its own mass) and their inertia about the
centre of mass from the parallel-axis theorem.

Pure Python 3, no third-party modules.
"""

import argparse
import math
import os
import sys

PI = math.pi
HERE = os.path.dirname(os.path.abspath(__file__))

# ----------------------------------------------------------------------------------------------
# Geometry and mass helpers


def rpy_matrix(rpy):
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y),
                              math.sin(y))
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


class Box:
    def __init__(self, size, xyz=(0, 0, 0), rpy=(0, 0, 0), mass=None, name=None):
        self.size, self.xyz, self.rpy, self.mass, self.name = size, xyz, rpy, mass, name

    def volume(self):
        return self.size[0] * self.size[1] * self.size[2]

    def inertia_own(self, m):
        a, b, c = self.size
        return [[m * (b * b + c * c) / 12, 0, 0], [0, m * (a * a + c * c) / 12, 0],
                [0, 0, m * (a * a + b * b) / 12]]

    def xml_geometry(self):
        return '<box size="%s"/>' % vec(self.size)


class Sphere:
    def __init__(self, radius, xyz=(0, 0, 0), mass=None, name=None):
        self.radius, self.xyz, self.rpy, self.mass, self.name = radius, xyz, (0, 0, 0), mass, name

    def volume(self):
        return 4.0 / 3.0 * PI * self.radius**3

    def inertia_own(self, m):
        i = 0.4 * m * self.radius**2
        return [[i, 0, 0], [0, i, 0], [0, 0, i]]

    def xml_geometry(self):
        return '<sphere radius="%s"/>' % num(self.radius)


class Cylinder:
    """Visual only: FCL 0.7's cylinder pairs are unreliable, so no collision uses a cylinder."""

    def __init__(self, radius, length, xyz=(0, 0, 0), rpy=(0, 0, 0)):
        self.radius, self.length, self.xyz, self.rpy = radius, length, xyz, rpy

    def xml_geometry(self):
        return '<cylinder radius="%s" length="%s"/>' % (num(self.radius), num(self.length))


def span_box(x, y, z, **kwargs):
    """A box given by its extents (lo, hi) along each axis."""
    size = (x[1] - x[0], y[1] - y[0], z[1] - z[0])
    centre = ((x[0] + x[1]) / 2, (y[0] + y[1]) / 2, (z[0] + z[1]) / 2)
    return Box(size, centre, **kwargs)


def offset(parts, dx, dy, dz):
    """The same parts shifted by (dx, dy, dz): world-like extents expressed in a link frame."""
    out = []
    for p in parts:
        xyz = (p.xyz[0] + dx, p.xyz[1] + dy, p.xyz[2] + dz)
        if isinstance(p, Box):
            out.append(Box(p.size, xyz, p.rpy, p.mass, p.name))
        elif isinstance(p, Sphere):
            out.append(Sphere(p.radius, xyz, p.mass, p.name))
        else:
            out.append(Cylinder(p.radius, p.length, xyz, p.rpy))
    return out


class Inertial:
    def __init__(self, mass, com, tensor):
        self.mass, self.com, self.tensor = mass, com, tensor


def diagonal_inertial(mass, diag, com=(0, 0, 0)):
    return Inertial(mass, com, [[diag[0], 0, 0], [0, diag[1], 0], [0, 0, diag[2]]])


def composite_inertial(parts, total_mass):
    """Mass split over `parts` (explicit part masses first, the rest by volume), inertia about the
    centre of mass in the link axes."""
    fixed = sum(p.mass for p in parts if p.mass is not None)
    rest = [p for p in parts if p.mass is None]
    rest_volume = sum(p.volume() for p in rest)
    if rest and (total_mass - fixed) <= 0:
        raise ValueError("explicit part masses exceed the link mass")
    if not rest and abs(fixed - total_mass) > 1e-12:
        raise ValueError("explicit part masses do not add up to the link mass")
    masses = [p.mass if p.mass is not None else (total_mass - fixed) * p.volume() / rest_volume
              for p in parts]
    com = [sum(m * p.xyz[k] for m, p in zip(masses, parts)) / total_mass for k in range(3)]
    tensor = [[0.0] * 3 for _ in range(3)]
    for m, p in zip(masses, parts):
        rot = rpy_matrix(p.rpy)
        own = matmul(matmul(rot, p.inertia_own(m)), transpose(rot))
        d = [p.xyz[k] - com[k] for k in range(3)]
        dd = sum(x * x for x in d)
        for i in range(3):
            for j in range(3):
                tensor[i][j] += own[i][j] + m * ((dd if i == j else 0.0) - d[i] * d[j])
    return Inertial(total_mass, com, tensor)


# ----------------------------------------------------------------------------------------------
# XML writing


def num(x):
    if abs(x) < 1e-13:
        return "0"
    s = "%.12g" % x
    return s


def vec(v):
    return " ".join(num(x) for x in v)


def origin_xml(xyz, rpy):
    return '<origin xyz="%s" rpy="%s"/>' % (vec(xyz), vec(rpy))


class Link:
    def __init__(self, name, inertial=None, collisions=(), visuals=(), material="grey",
                 comment=None):
        self.name, self.inertial, self.comment = name, inertial, comment
        self.collisions, self.visuals, self.material = list(collisions), list(visuals), material

    def xml(self):
        out = []
        if self.comment:
            out.append("  <!-- %s -->" % self.comment)
        if not self.inertial and not self.collisions and not self.visuals:
            out.append('  <link name="%s"/>' % self.name)
            return out
        out.append('  <link name="%s">' % self.name)
        if self.inertial:
            t = self.inertial.tensor
            out += ["    <inertial>",
                    "      %s" % origin_xml(self.inertial.com, (0, 0, 0)),
                    '      <mass value="%s"/>' % num(self.inertial.mass),
                    '      <inertia ixx="%s" ixy="%s" ixz="%s" iyy="%s" iyz="%s" izz="%s"/>' %
                    (num(t[0][0]), num(t[0][1]), num(t[0][2]), num(t[1][1]), num(t[1][2]),
                     num(t[2][2])),
                    "    </inertial>"]
        for v in self.visuals:
            material = getattr(v, "material", None) or self.material
            out += ["    <visual>", "      %s" % origin_xml(v.xyz, v.rpy),
                    "      <geometry>%s</geometry>" % v.xml_geometry(),
                    '      <material name="%s"/>' % material, "    </visual>"]
        for i, c in enumerate(self.collisions):
            name = c.name or "%s_%d" % (self.name, i)
            out += ['    <collision name="%s">' % name, "      %s" % origin_xml(c.xyz, c.rpy),
                    "      <geometry>%s</geometry>" % c.xml_geometry(), "    </collision>"]
        out.append("  </link>")
        return out


class Joint:
    def __init__(self, name, kind, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=None,
                 limit=None, damping=None, friction=None, mimic=None, passive=False,
                 comment=None):
        self.name, self.kind, self.parent, self.child = name, kind, parent, child
        self.xyz, self.rpy, self.axis, self.limit = xyz, rpy, axis, limit
        self.damping, self.friction, self.mimic, self.passive = damping, friction, mimic, passive
        self.comment = comment

    def xml(self):
        out = []
        if self.comment:
            out.append("  <!-- %s -->" % self.comment)
        out += ['  <joint name="%s" type="%s">' % (self.name, self.kind),
                '    <parent link="%s"/>' % self.parent, '    <child link="%s"/>' % self.child,
                "    %s" % origin_xml(self.xyz, self.rpy)]
        if self.axis is not None:
            out.append('    <axis xyz="%s"/>' % vec(self.axis))
        if self.limit is not None:
            lower, upper, effort, velocity = self.limit
            out.append('    <limit lower="%s" upper="%s" effort="%s" velocity="%s"/>' %
                       (num(lower), num(upper), num(effort), num(velocity)))
        if self.damping is not None:
            out.append('    <dynamics damping="%s" friction="%s"/>' %
                       (num(self.damping), num(self.friction or 0.0)))
        if self.mimic is not None:
            out.append('    <mimic joint="%s" multiplier="%s" offset="%s"/>' %
                       (self.mimic[0], num(self.mimic[1]), num(self.mimic[2])))
        if self.passive:
            out.append('    <uamp passive="true"/>')
        out.append("  </joint>")
        return out


MATERIALS = {
    "grey": "0.55 0.55 0.58 1",
    "dark": "0.15 0.15 0.17 1",
    "carbon": "0.08 0.08 0.08 1",
    "orange": "0.95 0.45 0.1 1",
    "prop": "0.2 0.5 0.9 0.6",
    "aluminium": "0.75 0.76 0.78 1",
    "wood": "0.72 0.56 0.38 1",
    "wood_dark": "0.55 0.4 0.26 1",
    "metal": "0.7 0.7 0.72 1",
    "glass": "0.95 0.95 0.8 0.6",
    "white": "0.93 0.93 0.9 1",
    "red": "0.85 0.15 0.15 1",
}


def robot_xml(name, description, links, joints, extension=None):
    used = set()
    for link in links:
        if link.visuals:
            used.add(link.material)
        for v in link.visuals:
            if getattr(v, "material", None):
                used.add(v.material)
    out = ['<?xml version="1.0"?>',
           "<!-- Generated by models/generate.py: edit that script, not this file.",
           "     %s" % description,
           "     Every dimension and its reason: models/README.md. -->",
           '<robot name="%s">' % name]
    if extension:
        out.append("  " + extension)
    for m in sorted(used):
        out.append('  <material name="%s"><color rgba="%s"/></material>' % (m, MATERIALS[m]))
    for link in links:
        out += link.xml()
    for joint in joints:
        out += joint.xml()
    out.append("</robot>")
    return "\n".join(out) + "\n"


def with_material(shape, material):
    shape.material = material
    return shape


# ----------------------------------------------------------------------------------------------
# The robot (seed paper, Table I)

ARM_LENGTH = 0.21  # l: frame centre to each gimbal centre
GENERATOR_YAW = [PI / 4, 3 * PI / 4, 5 * PI / 4, 7 * PI / 4]  # psi_i, X layout, i = 1..4
KG_CM2 = 1e-4  # kg·cm² -> kg·m²

FRAME_MASS, FRAME_INERTIA = 0.168, (0.30, 0.30, 0.60)
ROTOR_MASS, ROTOR_INERTIA = 0.222, (2.23, 2.84, 4.51)
ARM_MASS = (0.044, 0.040, 0.043)
ARM_INERTIA = ((0.22, 0.21, 0.04), (0.22, 0.19, 0.06), (0.82, 0.80, 0.15))
TOTAL_MASS = 1.21

# Quadcopter collision box covering the four 3-inch props, in the rotor frame.
ROTOR_BOX = (0.16, 0.16, 0.04)
GIMBAL_TILT_LIMIT = PI        # alpha_i: full turn about the tube, the vehicle flies inverted
GIMBAL_TWIST_LIMIT = PI / 2   # beta_i: the yoke's mechanical range
GIMBAL_EFFORT = 0.2           # N·m, differential thrust of the quadcopter's motors
GIMBAL_VELOCITY = 10.0        # rad/s
GIMBAL_DAMPING = 5e-4         # N·m·s/rad, bearing

# Arm: three pitch joints (axes parallel to the body y axis) hanging below the frame.
SHOULDER_DROP = 0.04          # base_link origin to the arm_1 axis (down)
LINK_1, LINK_2 = 0.14, 0.13   # arm_1 -> arm_2, arm_2 -> arm_3
LINK_3 = 0.05                 # arm_3 -> gripper mount (palm)
PALM_TO_EE = 0.055            # gripper mount -> ee_link (centre of the finger pads)
ARM_LIMITS = ((-1.75, 1.75), (-2.4, 2.4), (-2.0, 2.0))
SERVO_EFFORT = 0.76           # N·m, Dynamixel XC330-T181-T stall torque at 11.1 V
SERVO_VELOCITY = 10.9         # rad/s, its no-load speed at 11.1 V (104 rev/min)
ARM_DAMPING = 2e-3            # N·m·s/rad
LINK_SECTION = (0.026, 0.034)  # link collision cross-section (x, y): an XC330 is 20 x 34 x 26 mm

GRIPPER_BODY_MASS, FINGER_MASS = 0.017, 0.005
GRIPPER_TRAVEL = (0.002, 0.0175)   # one finger; opening 2q = 4..35 mm
GRIPPER_EFFORT, GRIPPER_VELOCITY, GRIPPER_DAMPING = 10.0, 0.05, 0.5
FINGER_SIZE = (0.016, 0.005, 0.045)  # width (x), thickness (y), length (z, along the approach)
FINGER_TIP_BEYOND_EE = 0.012


def make_uam():
    links, joints = [], []

    hub = Box((0.10, 0.10, 0.03), name="hub")
    tubes = []
    tube_visuals = []
    for i, psi in enumerate(GENERATOR_YAW, start=1):
        r = 0.085
        tubes.append(Box((0.07, 0.012, 0.012), (r * math.cos(psi), r * math.sin(psi), 0),
                         (0, 0, psi), name="tube_%d" % i))
        rv = 0.09
        tube_visuals.append(with_material(
            Cylinder(0.006, 0.18 - 0.0, (rv * math.cos(psi), rv * math.sin(psi), 0),
                     (0, PI / 2, psi)), "carbon"))
    shoulder_servo = with_material(Box((0.034, 0.026, 0.02), (0, 0, -0.025)), "dark")
    links.append(Link(
        "base_link", diagonal_inertial(FRAME_MASS, [x * KG_CM2 for x in FRAME_INERTIA]),
        [hub] + tubes, [with_material(Box(hub.size), "dark")] + tube_visuals + [shoulder_servo],
        material="dark",
        comment="Central frame: resin block and four carbon tubes (Table I: 0.168 kg)."))

    for i, psi in enumerate(GENERATOR_YAW, start=1):
        gimbal, rotor = "gen%d_gimbal" % i, "gen%d_rotor" % i
        links.append(Link(gimbal, visuals=[with_material(Box((0.012, 0.012, 0.03)), "aluminium")],
                          material="aluminium",
                          comment="Generator %d: massless link between the gimbal's two axes." % i))
        prop_visuals = []
        for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
            prop_visuals.append(with_material(Cylinder(0.038, 0.004, (0.042 * sx, 0.042 * sy,
                                                                       0.012)), "prop"))
            prop_visuals.append(with_material(Cylinder(0.009, 0.016, (0.042 * sx, 0.042 * sy,
                                                                       0.002)), "dark"))
        body_visuals = [with_material(Box((0.05, 0.05, 0.02)), "orange"),
                        with_material(Box((0.125, 0.012, 0.006), (0, 0, 0), (0, 0, PI / 4)),
                                      "carbon"),
                        with_material(Box((0.125, 0.012, 0.006), (0, 0, 0), (0, 0, -PI / 4)),
                                      "carbon")]
        links.append(Link(
            rotor, diagonal_inertial(ROTOR_MASS, [x * KG_CM2 for x in ROTOR_INERTIA]),
            [Box(ROTOR_BOX, name="%s_props" % rotor)], body_visuals + prop_visuals,
            material="orange",
            comment="Generator %d: a quadcopter with 3-inch props (Table I: 0.222 kg)." % i))
        joints.append(Joint(
            "gen%d_tilt" % i, "revolute", "base_link", gimbal,
            (ARM_LENGTH * math.cos(psi), ARM_LENGTH * math.sin(psi), 0), (0, 0, psi), (1, 0, 0),
            (-GIMBAL_TILT_LIMIT, GIMBAL_TILT_LIMIT, GIMBAL_EFFORT, GIMBAL_VELOCITY),
            GIMBAL_DAMPING, 0.0, passive=True,
            comment="alpha_%d: about the arm's x axis, psi_%d = %g deg" % (i, i,
                                                                           math.degrees(psi))))
        joints.append(Joint(
            "gen%d_twist" % i, "revolute", gimbal, rotor, axis=(0, 1, 0),
            limit=(-GIMBAL_TWIST_LIMIT, GIMBAL_TWIST_LIMIT, GIMBAL_EFFORT, GIMBAL_VELOCITY),
            damping=GIMBAL_DAMPING, friction=0.0, passive=True,
            comment="beta_%d: about the gimbal's new y axis" % i))

    # Arm. Each link frame sits on its proximal joint axis; the link runs along -z at q = 0.
    lengths = (LINK_1, LINK_2, LINK_3)
    margins = 0.015  # keep each link box clear of the joint axes at both ends
    parents = ("base_link", "arm_link_1", "arm_link_2")
    origins = (-SHOULDER_DROP, -LINK_1, -LINK_2)
    for k in range(3):
        name = "arm_link_%d" % (k + 1)
        length = lengths[k]
        if k < 2:
            z_lo, z_hi = -length + margins, -margins
        else:
            z_lo, z_hi = -length + 0.002, -margins
        box = span_box((-LINK_SECTION[0] / 2, LINK_SECTION[0] / 2),
                       (-LINK_SECTION[1] / 2, LINK_SECTION[1] / 2), (z_lo, z_hi), name=name)
        com = (0, 0, (z_lo + z_hi) / 2)
        visuals = [with_material(Box(box.size, box.xyz), "dark"),
                   with_material(Cylinder(0.014, 0.036, (0, 0, 0), (PI / 2, 0, 0)), "aluminium")]
        links.append(Link(name, diagonal_inertial(ARM_MASS[k],
                                                  [x * KG_CM2 for x in ARM_INERTIA[k]], com),
                          [box], visuals, material="dark",
                          comment="Arm link %d (Table I: %g kg)." % (k + 1, ARM_MASS[k])))
        lo, hi = ARM_LIMITS[k]
        joints.append(Joint("arm_%d" % (k + 1), "revolute", parents[k], name,
                            (0, 0, origins[k]), (0, 0, 0), (0, 1, 0),
                            (lo, hi, SERVO_EFFORT, SERVO_VELOCITY), ARM_DAMPING, 0.0))

    body = Box((0.03, 0.06, 0.02), (0, 0, -0.01), name="gripper_body")
    links.append(Link("gripper_body", composite_inertial([body], GRIPPER_BODY_MASS), [body],
                      [with_material(Box(body.size, body.xyz), "aluminium")],
                      material="aluminium",
                      comment="Gripper palm with the finger guide (0.017 kg of the 0.027 kg left "
                              "by Table I)."))
    joints.append(Joint("gripper_mount", "fixed", "arm_link_3", "gripper_body",
                        (0, 0, -LINK_3)))
    # Finger frames lie on the finger's inner (gripping) face at the ee_link height.
    finger_z = (-FINGER_TIP_BEYOND_EE, -FINGER_TIP_BEYOND_EE + FINGER_SIZE[2])
    for side, sign in (("left", 1), ("right", -1)):
        name = "gripper_finger_%s" % side
        box = span_box((-FINGER_SIZE[0] / 2, FINGER_SIZE[0] / 2),
                       sorted((0.0, sign * FINGER_SIZE[1])), finger_z, name=name)
        links.append(Link(name, composite_inertial([box], FINGER_MASS), [box],
                          [with_material(Box(box.size, box.xyz), "dark")], material="dark",
                          comment="Gripper finger (%g kg)." % FINGER_MASS))
        joints.append(Joint(
            "gripper" if side == "left" else "gripper_mimic", "prismatic", "gripper_body", name,
            (0, 0, -PALM_TO_EE), (0, 0, 0), (0, sign, 0),
            (GRIPPER_TRAVEL[0], GRIPPER_TRAVEL[1], GRIPPER_EFFORT, GRIPPER_VELOCITY),
            GRIPPER_DAMPING, 0.0, mimic=None if side == "left" else ("gripper", 1.0, 0.0),
            comment=("one finger's travel q: the opening is 2q" if side == "left" else
                     "the other finger mirrors it")))
    links.append(Link("ee_link", comment="End-effector frame between the finger pads: +z the "
                                         "approach, y the closing axis."))
    joints.append(Joint("ee_joint", "fixed", "gripper_body", "ee_link", (0, 0, -PALM_TO_EE),
                        (0, PI, 0)))

    total = sum(link.inertial.mass for link in links if link.inertial)
    if abs(total - TOTAL_MASS) > 1e-12:
        raise ValueError("uam mass %.15g != %g" % (total, TOTAL_MASS))
    return robot_xml(
        "uam", "The seed paper's over-actuated aerial manipulator (masses and inertias: Table I).",
        links, joints,
        '<uamp end_effector="ee_link" gripper_joint="gripper" arm_joints="arm_1 arm_2 arm_3"/>')


# ----------------------------------------------------------------------------------------------
# Objects. Every object's root frame: x pointing away from the robot's side (the robot comes
# from -x), z up; articulated furniture stands on the floor with its root at floor level.

HANDLE_BAR = 0.02          # square bar the fingers close on
HANDLE_STANDOFF = 0.045    # bar axis to the face it is mounted on
HANDLE_POST = 0.015
GRASP_RPY_FORWARD = (0, PI / 2, 0)  # +z along the object's +x, y along its y, x down


def handle_parts(bar_length, post_spacing):
    bar = Box((HANDLE_BAR, HANDLE_BAR, bar_length), name="bar")
    posts = [span_box((0.0, HANDLE_STANDOFF - 0.001), (-HANDLE_POST / 2, HANDLE_POST / 2),
                      (z - HANDLE_POST / 2, z + HANDLE_POST / 2), name="post_%s" % tag)
             for tag, z in (("low", -post_spacing / 2), ("high", post_spacing / 2))]
    return [bar] + posts


def tint(shapes, material):
    return [with_material(Box(s.size, s.xyz, s.rpy), material) for s in shapes]


# Cabinet
CAB_DEPTH, CAB_WIDTH, CAB_HEIGHT, CAB_WALL = 0.40, 0.60, 0.90, 0.02
CAB_SHELF_TOP = 0.52
CAB_DOOR_THICKNESS, CAB_DOOR_GAP = 0.02, 0.002
CAB_DOOR_OPEN = 2.0
CAB_HANDLE_FROM_EDGE, CAB_HANDLE_HEIGHT = 0.05, 0.70


def make_cabinet():
    x0, x1 = -CAB_DEPTH / 2, CAB_DEPTH / 2
    y1 = CAB_WIDTH / 2
    t = CAB_WALL
    carcass = [
        span_box((x0, x1), (y1 - t, y1), (0, CAB_HEIGHT), name="side_left"),
        span_box((x0, x1), (-y1, -y1 + t), (0, CAB_HEIGHT), name="side_right"),
        span_box((x0, x1 - t), (-y1 + t, y1 - t), (0, t), name="bottom"),
        span_box((x0, x1 - t), (-y1 + t, y1 - t), (CAB_HEIGHT - t, CAB_HEIGHT), name="top"),
        span_box((x1 - t, x1), (-y1 + t, y1 - t), (t, CAB_HEIGHT - t), name="back"),
    ]
    links = [Link("cabinet", composite_inertial(carcass, 14.0), carcass, tint(carcass, "wood"),
                  material="wood",
                  comment="Carcass; frame at floor level, centre of the footprint, opening "
                          "towards -x.")]
    joints = []
    # Shelf: frame at the centre of its top surface; 2 mm clear of the walls, 20 mm behind the
    # front plane.
    shelf_board = offset([span_box((x0 + 0.02, x1 - t - 0.002), (-y1 + t + 0.002, y1 - t - 0.002),
                                   (CAB_SHELF_TOP - t, CAB_SHELF_TOP), name="shelf")],
                         0, 0, -CAB_SHELF_TOP)
    links.append(Link("shelf", composite_inertial(shelf_board, 1.5), shelf_board,
                      tint(shelf_board, "wood_dark"), material="wood_dark",
                      comment="Container: frame at the centre of the shelf's top surface."))
    joints.append(Joint("shelf_mount", "fixed", "cabinet", "shelf", (0, 0, CAB_SHELF_TOP)))
    # Door: frame on the hinge axis at floor level, at the carcass's front right corner.
    door_width = CAB_WIDTH
    panel = [span_box((-CAB_DOOR_GAP - CAB_DOOR_THICKNESS, -CAB_DOOR_GAP), (0, door_width),
                      (0.01, CAB_HEIGHT - 0.01), name="door")]
    links.append(Link("door", composite_inertial(panel, 2.0), panel, tint(panel, "wood_dark"),
                      material="wood_dark", comment="Door panel; frame on the hinge axis."))
    joints.append(Joint("door_hinge", "revolute", "cabinet", "door", (x0, -y1, 0), (0, 0, 0),
                        (0, 0, 1), (0.0, CAB_DOOR_OPEN, 20.0, 2.0), 0.2, 0.1,
                        comment="0 closed; positive opens towards -x (the robot's side)"))
    handle = handle_parts(0.16, 0.13)
    links.append(Link("door_handle", composite_inertial(handle, 0.1), handle,
                      tint(handle, "metal"), material="metal",
                      comment="Vertical bar; frame at the bar's centre."))
    handle_xyz = (-CAB_DOOR_GAP - CAB_DOOR_THICKNESS - HANDLE_STANDOFF,
                  door_width - CAB_HANDLE_FROM_EDGE, CAB_HANDLE_HEIGHT)
    joints.append(Joint("door_handle_mount", "fixed", "door", "door_handle", handle_xyz))
    links.append(Link("door_handle_grasp", comment="Grasp pose of ee_link on the handle."))
    joints.append(Joint("door_handle_grasp_joint", "fixed", "door_handle", "door_handle_grasp",
                        (0, 0, 0), GRASP_RPY_FORWARD))
    return robot_xml("cabinet", "A floor cabinet with a hinged door and one shelf.", links, joints)


# Chest of drawers
CHEST_DEPTH, CHEST_WIDTH, CHEST_HEIGHT, CHEST_WALL = 0.40, 0.50, 0.70, 0.02
CHEST_DIVIDER_TOP = 0.50
DRAWER_FLOOR = 0.515           # top of the drawer's bottom board (chest frame, closed)
DRAWER_INTERIOR = (0.32, 0.40, 0.125)  # depth (x), width (y), wall height (z)
DRAWER_TRAVEL = 0.30


def make_chest():
    x0, x1 = -CHEST_DEPTH / 2, CHEST_DEPTH / 2
    y1, t, h = CHEST_WIDTH / 2, CHEST_WALL, CHEST_HEIGHT
    carcass = [
        span_box((x0, x1), (y1 - t, y1), (0, h), name="side_left"),
        span_box((x0, x1), (-y1, -y1 + t), (0, h), name="side_right"),
        span_box((x0, x1), (-y1 + t, y1 - t), (h - t, h), name="top"),
        span_box((x0, x1 - t), (-y1 + t, y1 - t), (0, t), name="bottom"),
        span_box((x1 - t, x1), (-y1 + t, y1 - t), (t, h - t), name="back"),
        span_box((x0, x1 - t), (-y1 + t, y1 - t), (CHEST_DIVIDER_TOP - t, CHEST_DIVIDER_TOP),
                 name="divider"),
        span_box((x0, x0 + t), (-y1 + t, y1 - t), (t, CHEST_DIVIDER_TOP - t), name="lower_front"),
    ]
    links = [Link("chest", composite_inertial(carcass, 12.0), carcass, tint(carcass, "wood"),
                  material="wood",
                  comment="Carcass; frame at floor level, centre of the footprint, drawer "
                          "towards -x.")]
    joints = []
    d, w, wall_h = DRAWER_INTERIOR
    front_t, side_t = 0.02, 0.01
    # Drawer frame: centre of the interior floor. The front panel is flush with the carcass front.
    xc = x0 + front_t + d / 2  # interior centre x in the chest frame (closed)
    front_top = h - t - 0.005
    drawer_parts = [
        span_box((-d / 2, d / 2 + side_t), (-w / 2 - side_t, w / 2 + side_t), (-side_t, 0),
                 name="drawer_bottom"),
        span_box((-d / 2 - front_t, -d / 2), (-y1 + t + 0.005, y1 - t - 0.005),
                 (-side_t, front_top - DRAWER_FLOOR), name="drawer_front"),
        span_box((d / 2, d / 2 + side_t), (-w / 2 - side_t, w / 2 + side_t), (0, wall_h),
                 name="drawer_back"),
        span_box((-d / 2, d / 2), (w / 2, w / 2 + side_t), (0, wall_h), name="drawer_left"),
        span_box((-d / 2, d / 2), (-w / 2 - side_t, -w / 2), (0, wall_h), name="drawer_right"),
    ]
    links.append(Link("drawer", composite_inertial(drawer_parts, 1.0), drawer_parts,
                      tint(drawer_parts, "wood_dark"), material="wood_dark",
                      comment="Container: frame at the centre of the drawer's interior floor."))
    joints.append(Joint("drawer_slider", "prismatic", "chest", "drawer", (xc, 0, DRAWER_FLOOR),
                        (0, 0, 0), (-1, 0, 0), (0.0, DRAWER_TRAVEL, 50.0, 0.5), 2.0, 0.5,
                        comment="0 closed; positive pulls the drawer out towards -x"))
    handle = handle_parts(0.12, 0.09)
    links.append(Link("drawer_handle", composite_inertial(handle, 0.05), handle,
                      tint(handle, "metal"), material="metal",
                      comment="Vertical bar; frame at the bar's centre."))
    front_face = -d / 2 - front_t
    front_mid = (-side_t + front_top - DRAWER_FLOOR) / 2
    joints.append(Joint("drawer_handle_mount", "fixed", "drawer", "drawer_handle",
                        (front_face - HANDLE_STANDOFF, 0, front_mid)))
    links.append(Link("drawer_handle_grasp", comment="Grasp pose of ee_link on the handle."))
    joints.append(Joint("drawer_handle_grasp_joint", "fixed", "drawer_handle",
                        "drawer_handle_grasp", (0, 0, 0), GRASP_RPY_FORWARD))
    return robot_xml("chest", "A chest with one drawer on a slider.", links, joints)


# Light bulb and ceiling socket
BULB_SCREW = (0.014, 0.020)    # E14-like screw base: width, length
BULB_NECK = (0.016, 0.012)
BULB_GLASS_RADIUS = 0.014
BULB_GLASS_CENTRE = BULB_SCREW[1] + BULB_NECK[1] + BULB_GLASS_RADIUS  # 0.046
SOCKET_SEAT_DEPTH = 0.022      # ceiling mount -> seat (down)
SOCKET_CANOPY = (0.09, 0.02)
# The bore fits the screw with 0.5 mm a side (the screw is a 14 mm square, the bore a 15 mm one);
# the contact at its top is where the screw's tip ends: the seat is a physical stop.
SOCKET_BORE_HALF, SOCKET_SLEEVE_HALF = 0.0075, 0.02
SOCKET_CONTACT = (0.020, 0.022)  # z range below the mount: the centre contact
SOCKET_BORE = (0.020, 0.032)     # the sleeve around the bore
# Below the bore a chamfered mouth (a funnel) guides a screw that arrives off the axis into the
# bore: its walls lean SOCKET_FUNNEL_ANGLE from the feed axis, steep enough for the screw to slide
# up them against friction 0.8 (tan 28° = 0.53 < 1/0.8) and wide enough at the mouth to catch a
# screw up to ~1 cm off the axis. It ends 6 mm above the fingertips of a hand holding a seated bulb
# (the fingertips reach 12 mm past the grasp frame: 0.056 below the mount).
SOCKET_FUNNEL = (0.032, 0.050)   # z range below the mount
SOCKET_FUNNEL_ANGLE = math.radians(28.0)
SOCKET_FUNNEL_WALL = 0.003       # wall thickness


def make_bulb():
    screw = Box((BULB_SCREW[0], BULB_SCREW[0], BULB_SCREW[1]), (0, 0, BULB_SCREW[1] / 2),
                mass=0.008, name="screw")
    neck = Box((BULB_NECK[0], BULB_NECK[0], BULB_NECK[1]),
               (0, 0, BULB_SCREW[1] + BULB_NECK[1] / 2), mass=0.004, name="neck")
    glass = Sphere(BULB_GLASS_RADIUS, (0, 0, BULB_GLASS_CENTRE), mass=0.018, name="glass")
    parts = [screw, neck, glass]
    visuals = [with_material(Cylinder(BULB_SCREW[0] / 2, BULB_SCREW[1], screw.xyz), "metal"),
               with_material(Cylinder(BULB_NECK[0] / 2, BULB_NECK[1], neck.xyz), "white"),
               with_material(Sphere(BULB_GLASS_RADIUS, glass.xyz), "glass")]
    links = [Link("bulb", composite_inertial(parts, 0.03), parts, visuals, material="glass",
                  comment="Frame at the tip of the screw base, +z along the bulb towards the "
                          "glass.")]
    links.append(Link("bulb_grasp", comment="Grasp pose of ee_link: around the glass, "
                                            "approaching from the glass end."))
    joints = [Joint("bulb_grasp_joint", "fixed", "bulb", "bulb_grasp",
                    (0, 0, BULB_GLASS_CENTRE), (0, PI, 0))]
    return robot_xml("bulb", "A small E14-like light bulb (6 cm long).", links, joints)


def make_socket():
    canopy = Box((SOCKET_CANOPY[0], SOCKET_CANOPY[0], SOCKET_CANOPY[1]),
                 (0, 0, -SOCKET_CANOPY[1] / 2), mass=0.122, name="canopy")
    a, b = SOCKET_BORE_HALF, SOCKET_SLEEVE_HALF
    contact = span_box((-a, a), (-a, a), (-SOCKET_CONTACT[1], -SOCKET_CONTACT[0]), mass=0.002,
                       name="contact")
    zr = (-SOCKET_BORE[1], -SOCKET_BORE[0])
    sleeve = [span_box((a, b), (-b, b), zr, mass=0.006, name="sleeve_px"),
              span_box((-b, -a), (-b, b), zr, mass=0.006, name="sleeve_nx"),
              span_box((-a, a), (a, b), zr, mass=0.003, name="sleeve_py"),
              span_box((-a, a), (-b, -a), zr, mass=0.003, name="sleeve_ny")]
    # Funnel walls: boxes whose inner face runs from the bore's edge at the top of the funnel to
    # the mouth, leaning SOCKET_FUNNEL_ANGLE outwards; each is as wide as the mouth plus the wall,
    # so neighbouring walls overlap at the corners (outside the opening).
    top, bottom = -SOCKET_FUNNEL[0], -SOCKET_FUNNEL[1]
    th, t = SOCKET_FUNNEL_ANGLE, SOCKET_FUNNEL_WALL
    mouth = a + (top - bottom) * math.tan(th)
    length = (top - bottom) / math.cos(th)
    width = 2.0 * (mouth + t)
    r_inner = (a + mouth) / 2.0  # inner face's middle, off the axis
    r_centre = r_inner + 0.5 * t * math.cos(th)
    z_centre = (top + bottom) / 2.0 + 0.5 * t * math.sin(th)
    funnel = [Box((t, width, length), (r_centre, 0, z_centre), (0, -th, 0), mass=0.002,
                  name="funnel_px"),
              Box((t, width, length), (-r_centre, 0, z_centre), (0, th, 0), mass=0.002,
                  name="funnel_nx"),
              Box((width, t, length), (0, r_centre, z_centre), (th, 0, 0), mass=0.002,
                  name="funnel_py"),
              Box((width, t, length), (0, -r_centre, z_centre), (-th, 0, 0), mass=0.002,
                  name="funnel_ny")]
    parts = [canopy, contact] + sleeve + funnel
    visuals = [with_material(Cylinder(SOCKET_CANOPY[0] / 2, SOCKET_CANOPY[1], canopy.xyz),
                             "white")] + tint([contact] + sleeve + funnel, "dark")
    links = [Link("socket", composite_inertial(parts, 0.15), parts, visuals, material="white",
                  comment="Frame at the ceiling mount (top of the canopy), z up; the socket "
                          "hangs below: a square bore that fits the bulb's screw, its contact "
                          "at the seat, and a chamfered mouth.")]
    links.append(Link("socket_seat", comment="Where the bulb's root frame ends when screwed in: "
                                             "its tip on the contact."))
    joints = [Joint("socket_seat_mount", "fixed", "socket", "socket_seat",
                    (0, 0, -SOCKET_SEAT_DEPTH), (PI, 0, 0))]
    return robot_xml("socket", "A ceiling lamp socket; the bulb is fed straight up into it.",
                     links, joints)


# Table and toy
TABLE_TOP = (0.80, 0.60, 0.03)
TABLE_HEIGHT = 0.72
TABLE_LEG = 0.04
TOY_SIZE = (0.06, 0.025, 0.06)
TOY_GRASP_X = -0.01


def make_table():
    top = Box(TABLE_TOP, (0, 0, TABLE_HEIGHT - TABLE_TOP[2] / 2), mass=6.0, name="top")
    leg_h = TABLE_HEIGHT - TABLE_TOP[2]
    legs = []
    for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
        legs.append(Box((TABLE_LEG, TABLE_LEG, leg_h),
                        (sx * (TABLE_TOP[0] / 2 - 0.04), sy * (TABLE_TOP[1] / 2 - 0.04), leg_h / 2),
                        mass=0.5, name="leg_%s%s" % ("p" if sx > 0 else "n",
                                                     "p" if sy > 0 else "n")))
    parts = [top] + legs
    links = [Link("table", composite_inertial(parts, 8.0), parts, tint(parts, "wood"),
                  material="wood", comment="Frame at floor level, centre of the footprint.")]
    return robot_xml("table", "A table with a flat top 0.72 m above the floor.", links, [])


def make_toy():
    block = Box(TOY_SIZE, name="block")
    links = [Link("toy", composite_inertial([block], 0.05), [block], tint([block], "red"),
                  material="red", comment="A toy block; frame at its centre.")]
    links.append(Link("toy_grasp", comment="Grasp pose of ee_link: approach along +x, fingers "
                                           "across the 25 mm width."))
    joints = [Joint("toy_grasp_joint", "fixed", "toy", "toy_grasp", (TOY_GRASP_X, 0, 0),
                    GRASP_RPY_FORWARD)]
    return robot_xml("toy", "A 6 cm toy block.", links, joints)


MODELS = {
    "uam.urdf": make_uam,
    "objects/cabinet.urdf": make_cabinet,
    "objects/chest.urdf": make_chest,
    "objects/bulb.urdf": make_bulb,
    "objects/socket.urdf": make_socket,
    "objects/table.urdf": make_table,
    "objects/toy.urdf": make_toy,
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--check", action="store_true",
                        help="compare with the checked-in files instead of writing them")
    parser.add_argument("--out", default=HERE, help="models folder (default: this script's)")
    args = parser.parse_args()
    stale = []
    for path, make in MODELS.items():
        text = make()
        full = os.path.join(args.out, path)
        if args.check:
            try:
                with open(full, encoding="utf-8") as f:
                    if f.read() != text:
                        stale.append(path)
            except OSError:
                stale.append(path)
        else:
            os.makedirs(os.path.dirname(full), exist_ok=True)
            with open(full, "w", encoding="utf-8") as f:
                f.write(text)
    if stale:
        print("out of date (run python3 models/generate.py): " + ", ".join(stale),
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
