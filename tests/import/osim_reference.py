#!/usr/bin/env python3
"""Independent reference for the OpenSim import: ligament path lengths at the default pose.

Reads an OpenSim 4 model with xml.etree, poses every body at the coordinates' default values
(CustomJoint SpatialTransforms: three rotations about their axes applied in order, each about
the frame the previous ones produced, then three translations along axes of the parent offset
frame; PhysicalOffsetFrames rotate by a body-fixed X-Y-Z sequence), and prints one line per
Blankevoort1991Ligament: name, path length in m (the polyline through its path points, as a
path with no wrap contact has), slack length in m, and the path length with its wrap contact in m
(each segment whose straight line enters one of the path's wrap objects replaced by the shortest
path around the object: a polyline relaxed by repeated midpoint averaging with the points that
fall inside pushed back onto the surface). With --wraps it also names the wrap objects a
straight segment crosses at that pose.

With --segments it prints instead, for the composed foot (talus_r, calcn_r, toes_r, in the talus
frame) and head-arms-trunk (the pelvis and every body above it but the legs, in the pelvis frame
moved to the right hip centre): "name mass_kg com_x com_y com_z Ixx Iyy Izz" (m, kg m^2 about the
composite's COM).

Usage: osim_reference.py MODEL.osim [--wraps | --segments]
"""
import sys
import xml.etree.ElementTree as ET

import numpy as np


def rotation(axis, angle):
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def xyz_body_fixed(angles):
    return rotation([1, 0, 0], angles[0]) @ rotation([0, 1, 0], angles[1]) @ rotation(
        [0, 0, 1], angles[2])


def numbers(text):
    return np.array([float(v) for v in text.split()])


def evaluate(function, x):
    tag = function.tag
    if tag == "Constant":
        return float(function.findtext("value"))
    if tag == "LinearFunction":
        c = numbers(function.findtext("coefficients"))
        return c[0] * x + c[1]
    if tag == "PolynomialFunction":
        c = numbers(function.findtext("coefficients"))  # highest power first
        return float(np.polyval(c, x))
    raise ValueError("function %s is not evaluated by the reference" % tag)


class Model:
    def __init__(self, path):
        self.model = ET.parse(path).getroot().find("Model")
        self.coordinates = {}
        for c in self.model.iter("Coordinate"):
            self.coordinates[c.get("name")] = float(c.findtext("default_value"))
        # Frames: name -> (parent frame name, R, p) of the frame in its parent.
        self.frames = {"ground": None}
        for body in self.model.find("BodySet/objects"):
            self.frames[body.get("name")] = "body"
            for f in body.findall("components/PhysicalOffsetFrame"):
                self.add_offset(f, body.get("name"))
        self.joint_of = {}
        for joint in self.model.find("JointSet/objects"):
            for f in joint.findall("frames/PhysicalOffsetFrame"):
                self.add_offset(f, None, joint.get("name"))
            child = self.resolve(joint.findtext("socket_child_frame"), joint.get("name"))
            parent = self.resolve(joint.findtext("socket_parent_frame"), joint.get("name"))
            self.joint_of[self.body_of(child)] = (joint, parent, child)
        self.cache = {}

    def add_offset(self, f, owner_body, joint=None):
        parent = f.findtext("socket_parent")
        if parent == "..":
            parent = owner_body
        parent = parent.split("/")[-1]
        name = f.get("name") if joint is None else joint + "/" + f.get("name")
        self.frames[name] = (parent, xyz_body_fixed(numbers(f.findtext("orientation"))),
                             numbers(f.findtext("translation")))

    def resolve(self, name, joint):
        if joint + "/" + name in self.frames:
            return joint + "/" + name
        return name.split("/")[-1]

    def body_of(self, frame):
        while isinstance(self.frames[frame], tuple):
            frame = self.frames[frame][0]
        return frame

    def frame_in_body(self, frame):
        R, p = np.eye(3), np.zeros(3)
        while isinstance(self.frames[frame], tuple):
            parent, R_pf, p_pf = self.frames[frame]
            R, p = R_pf @ R, R_pf @ p + p_pf
            frame = parent
        return R, p

    def joint_transform(self, joint):
        R, p = np.eye(3), np.zeros(3)
        axes = joint.findall("SpatialTransform/TransformAxis")
        for i, axis in enumerate(axes):
            names = (axis.findtext("coordinates") or "").split()
            x = self.coordinates[names[0]] if names else 0.0
            function = [e for e in axis if e.tag not in ("coordinates", "axis")][0]
            value = evaluate(function, x)
            direction = numbers(axis.findtext("axis"))
            if i < 3:
                R = R @ rotation(direction, value)
            else:
                p = p + value * direction / np.linalg.norm(direction)
        return R, p

    def pose(self, body):
        """R, p of a body in ground."""
        if body == "ground":
            return np.eye(3), np.zeros(3)
        if body in self.cache:
            return self.cache[body]
        joint, parent, child = self.joint_of[body]
        R_gp, p_gp = self.pose(self.body_of(parent))
        R_pf, p_pf = self.frame_in_body(parent)
        R_cm, p_cm = self.frame_in_body(child)
        R_fm, p_fm = self.joint_transform(joint)
        R_gf, p_gf = R_gp @ R_pf, R_gp @ p_pf + p_gp
        R_gm, p_gm = R_gf @ R_fm, R_gf @ p_fm + p_gf
        # The child's frame M sits at R_cm, p_cm in the child body.
        R_gb = R_gm @ R_cm.T
        p_gb = p_gm - R_gb @ p_cm
        self.cache[body] = (R_gb, p_gb)
        return R_gb, p_gb

    def point(self, frame, location):
        body = self.body_of(frame.split("/")[-1])
        R_bf, p_bf = self.frame_in_body(frame.split("/")[-1])
        R, p = self.pose(body)
        return R @ (R_bf @ location + p_bf) + p

    def wrap_objects(self):
        out = {}
        for body in self.model.find("BodySet/objects"):
            for w in body.findall("WrapObjectSet/objects/*"):
                out[w.get("name")] = (body.get("name"), w)
        return out


def crosses(model, body, w, a, b):
    """True if the straight segment a-b (ground) enters the wrap object's volume."""
    R, p = wrap_frame(model, body, w)
    s = np.linspace(0.0, 1.0, 2001)
    pts = (R.T @ ((a[None, :] + s[:, None] * (b - a)[None, :]) - p).T).T
    if w.tag == "WrapEllipsoid":
        d = numbers(w.findtext("dimensions"))
        return bool(np.any(np.sum((pts / d) ** 2, axis=1) < 1.0))
    if w.tag == "WrapCylinder":
        r = float(w.findtext("radius"))
        half = 0.5 * float(w.findtext("length"))
        inside = (pts[:, 0] ** 2 + pts[:, 1] ** 2 < r * r) & (np.abs(pts[:, 2]) < half)
        return bool(np.any(inside))
    return None


def wrap_frame(model, body, w):
    R_gb, p_gb = model.pose(body)
    R_bw = xyz_body_fixed(numbers(w.findtext("xyz_body_rotation")))
    return R_gb @ R_bw, R_gb @ numbers(w.findtext("translation")) + p_gb


def around(model, body, w, a, b, n=60, iterations=3000):
    """Length of the shortest path a-b (ground) outside the wrap object (cylinders infinite)."""
    R, p = wrap_frame(model, body, w)
    pa, pb = R.T @ (a - p), R.T @ (b - p)
    if w.tag == "WrapEllipsoid":
        scale, planar = numbers(w.findtext("dimensions")), False
    else:
        scale, planar = np.full(3, float(w.findtext("radius"))), w.tag == "WrapCylinder"
    pts = pa + np.linspace(0.0, 1.0, n + 2)[:, None] * (pb - pa)
    for _ in range(iterations):
        # Gauss-Seidel in two colours: even points, then odd points.
        for start in (1, 2):
            idx = np.arange(start, n + 1, 2)
            pts[idx] = 0.5 * (pts[idx - 1] + pts[idx + 1])
            u = pts[idx] / scale
            if planar:
                u[:, 2] = 0.0
            r = np.linalg.norm(u, axis=1)
            inside = (r < 1.0) & (r > 0.0)
            if planar:
                pts[idx[inside], :2] /= r[inside, None]
            else:
                pts[idx[inside]] /= r[inside, None]
    return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


def composite(model, names, R_gf, p_gf):
    """Mass, COM and inertia (about the COM) of bodies, in the frame (R_gf, p_gf) of ground."""
    mass, first = 0.0, np.zeros(3)
    parts = []
    for body in model.model.find("BodySet/objects"):
        if body.get("name") not in names:
            continue
        m = float(body.findtext("mass"))
        c = numbers(body.findtext("mass_center"))
        i = numbers(body.findtext("inertia"))
        I = np.array([[i[0], i[3], i[4]], [i[3], i[1], i[5]], [i[4], i[5], i[2]]])
        R_gb, p_gb = model.pose(body.get("name"))
        R = R_gf.T @ R_gb
        parts.append((m, R_gf.T @ (R_gb @ c + p_gb - p_gf), R @ I @ R.T))
        mass += m
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = sum(I + m * (np.dot(c - com, c - com) * np.eye(3) - np.outer(c - com, c - com))
                  for m, c, I in parts)
    return mass, com, inertia


def print_segments(model):
    R_t, p_t = model.pose("talus_r")
    foot = composite(model, {"talus_r", "calcn_r", "toes_r"}, R_t, p_t)
    hip = model.joint_of["femur_r"]
    R_p, p_p = model.pose("pelvis")
    R_hf, p_hf = model.frame_in_body(hip[1])  # the hip's frame on the pelvis
    legs = {"femur_r", "tibia_r", "patella_r", "talus_r", "calcn_r", "toes_r",
            "femur_l", "tibia_l", "patella_l", "talus_l", "calcn_l", "toes_l"}
    hat_names = {b.get("name") for b in model.model.find("BodySet/objects")} - legs
    hat = composite(model, hat_names, R_p @ R_hf, R_p @ p_hf + p_p)
    for name, (m, c, I) in (("foot", foot), ("hat", hat)):
        print("%s %.12f %.12f %.12f %.12f %.12f %.12f %.12f" % (name, m, *c, *np.diag(I)))


def main():
    model = Model(sys.argv[1])
    if "--segments" in sys.argv[2:]:
        print_segments(model)
        return
    show_wraps = "--wraps" in sys.argv[2:]
    all_wraps = model.wrap_objects()
    wraps = all_wraps
    for lig in model.model.iter("Blankevoort1991Ligament"):
        pts = [model.point(p.findtext("socket_parent_frame"), numbers(p.findtext("location")))
               for p in lig.findall("GeometryPath/PathPointSet/objects/PathPoint")]
        segments = [np.linalg.norm(pts[i + 1] - pts[i]) for i in range(len(pts) - 1)]
        length = sum(segments)
        for pw in lig.findall("GeometryPath/PathWrapSet/objects/PathWrap"):
            body, w = all_wraps[pw.findtext("wrap_object")]
            for i in range(len(pts) - 1):
                if crosses(model, body, w, pts[i], pts[i + 1]):
                    segments[i] = max(segments[i], around(model, body, w, pts[i], pts[i + 1]))
        line = "%s %.12f %.12f %.12f" % (lig.get("name"), length,
                                          float(lig.findtext("slack_length")), sum(segments))
        if show_wraps:
            hit = []
            for pw in lig.findall("GeometryPath/PathWrapSet/objects/PathWrap"):
                name = pw.findtext("wrap_object")
                body, w = wraps[name]
                if any(crosses(model, body, w, pts[i], pts[i + 1]) for i in range(len(pts) - 1)):
                    hit.append(name)
            line += " " + (",".join(hit) if hit else "-")
        print(line)


if __name__ == "__main__":
    main()
