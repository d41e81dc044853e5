#!/usr/bin/env python3
"""Independent ASF/AMC reader and forward kinematics (a test reference).

Written from docs/MOCAP.md alone (the spec of record), without reading the
implementation it checks.  numpy + standard library only.

Usage:  python3 asf_fk.py <skeleton.asf[.gz]> <motion.amc[.gz]>

Output (stdout, CSV):  header ``frame,bone,x,y,z``, then for every frame
(0-based, in file order) one row for ``root`` (the AMC root translation) and
one row per ASF bone in :bonedata order (the bone's end point), in
centimetres (one ASF/AMC length unit = 2.54 / (:units length) cm), 9 decimals.

Conventions (MOCAP.md):
  * local rotation of a bone from its AMC angles: M = Rz(rz) Ry(ry) Rx(rx),
    degrees, missing dofs 0; axis frame C = Rz(az) Ry(ay) Rx(ax);
  * G_root = C_root M_root C_root^-1,  G_b = G_p C_b M_b C_b^-1;
  * a bone starts at its parent's end (the root's children at the root
    translation) and ends at start + G_b (direction_b * length_b).
The reader follows the ASF dofs: a bone line supplies exactly len(dof)
values in the ASF dof order; extra values on the line are ignored (but must
still be numbers); the root line follows the root's `order` line.

Errors print ``asf_fk.py: <file>:<line>: <what>`` to stderr and exit 1
(line 0 when the problem is not tied to a line, e.g. a missing file).
"""

import gzip
import re
import sys

import numpy as np

PROG = "asf_fk.py"

_NUM_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\Z")
_INT_RE = re.compile(r"\d+\Z")


class InputError(Exception):
    def __init__(self, path, line, what):
        super().__init__(f"{path}:{line}: {what}")
        self.path, self.line, self.what = path, line, what


def read_text(path):
    """File contents as a list of lines; gzip detected by the magic bytes."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise InputError(path, 0, f"cannot read file: {e.strerror or e}")
    if data[:2] == b"\x1f\x8b":
        try:
            data = gzip.decompress(data)
        except (OSError, EOFError) as e:
            raise InputError(path, 0, f"bad gzip data: {e}")
    return data.decode("latin-1").splitlines()


def num(tok, path, line):
    if not _NUM_RE.match(tok):
        raise InputError(path, line, f"not a number: {tok!r}")
    return float(tok)


def strip_comment(s):
    i = s.find("#")
    return s if i < 0 else s[:i]


# ----------------------------------------------------------------------------
# rotations
# ----------------------------------------------------------------------------

def rot_axis(axis, deg):
    """Batched rotation about a principal axis; deg has shape (F,)."""
    a = np.radians(np.asarray(deg, dtype=float))
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    if axis == "x":
        m = [[o, z, z], [z, c, -s], [z, s, c]]
    elif axis == "y":
        m = [[c, z, s], [z, o, z], [-s, z, c]]
    else:
        m = [[c, -s, z], [s, c, z], [z, z, o]]
    return np.moveaxis(np.array(m), (0, 1), (-2, -1))  # (F,3,3)


def euler_zyx(rx, ry, rz):
    """M = Rz(rz) . Ry(ry) . Rx(rx), batched; angles in degrees, shape (F,)."""
    return rot_axis("z", rz) @ rot_axis("y", ry) @ rot_axis("x", rx)


# ----------------------------------------------------------------------------
# ASF
# ----------------------------------------------------------------------------

class Bone:
    __slots__ = ("name", "direction", "length", "axis", "dof", "parent",
                 "line")

    def __init__(self, line):
        self.name = None
        self.direction = None
        self.length = None
        self.axis = None       # (ax, ay, az) degrees
        self.dof = []          # e.g. ["rx", "rz"]
        self.parent = None
        self.line = line


def parse_asf(path):
    lines = read_text(path)
    unit_len = 1.0
    root_order = None          # list like ["tx","ty","tz","rx","ry","rz"]
    root_orient = (0.0, 0.0, 0.0)
    bones = []
    by_name = {}
    section = None
    cur = None                 # Bone being read
    in_hier = False
    hier_seen = set()
    in_limits = False
    for ln, raw in enumerate(lines, 1):
        s = strip_comment(raw).strip()
        if not s:
            continue
        tok = s.split()
        key = tok[0]
        if key.startswith(":"):
            if cur is not None:
                raise InputError(path, ln, f"section {key} inside a bone block")
            section = key.lower()
            in_hier = False
            in_limits = False
            # a value may follow on the same line (":version 1.10", ":name X")
            continue
        if section == ":units":
            if key.lower() == "length":
                if len(tok) < 2:
                    raise InputError(path, ln, "units length without a value")
                unit_len = num(tok[1], path, ln)
                if unit_len <= 0:
                    raise InputError(path, ln, "units length must be positive")
            # mass / angle: ignored (angles are degrees, as in the CMU files)
        elif section == ":root":
            k = key.lower()
            if k == "order":
                root_order = [t.lower() for t in tok[1:]]
                for t in root_order:
                    if t not in ("tx", "ty", "tz", "rx", "ry", "rz"):
                        raise InputError(path, ln, f"unknown root order channel {t!r}")
                if len(set(root_order)) != len(root_order):
                    raise InputError(path, ln, "repeated root order channel")
            elif k == "axis":
                if len(tok) != 2 or tok[1].upper() != "XYZ":
                    raise InputError(path, ln, "unsupported root axis order (only XYZ)")
            elif k == "orientation":
                if len(tok) != 4:
                    raise InputError(path, ln, "root orientation needs 3 values")
                root_orient = tuple(num(t, path, ln) for t in tok[1:4])
            elif k == "position":
                if len(tok) != 4:
                    raise InputError(path, ln, "root position needs 3 values")
                for t in tok[1:4]:
                    num(t, path, ln)
                # MOCAP.md: the root sits at the AMC root translation
                # (the ASF position is 0 0 0 in every file of record).
        elif section == ":bonedata":
            k = key.lower()
            if cur is None:
                if k != "begin":
                    raise InputError(path, ln, f"expected 'begin', got {key!r}")
                cur = Bone(ln)
                in_limits = False
                continue
            if k == "end":
                if cur.name is None:
                    raise InputError(path, cur.line, "bone without a name")
                if cur.direction is None:
                    raise InputError(path, cur.line, f"bone {cur.name}: no direction")
                if cur.length is None:
                    raise InputError(path, cur.line, f"bone {cur.name}: no length")
                if cur.axis is None:
                    cur.axis = (0.0, 0.0, 0.0)
                bones.append(cur)
                by_name[cur.name] = cur
                cur = None
                continue
            if k == "name":
                if len(tok) != 2:
                    raise InputError(path, ln, "name needs one value")
                if tok[1] == "root" or tok[1] in by_name:
                    raise InputError(path, ln, f"duplicate bone name {tok[1]!r}")
                cur.name = tok[1]
                in_limits = False
            elif k == "id":
                in_limits = False
            elif k == "direction":
                if len(tok) != 4:
                    raise InputError(path, ln, "direction needs 3 values")
                cur.direction = np.array([num(t, path, ln) for t in tok[1:4]])
                in_limits = False
            elif k == "length":
                if len(tok) != 2:
                    raise InputError(path, ln, "length needs one value")
                cur.length = num(tok[1], path, ln)
                in_limits = False
            elif k == "axis":
                if len(tok) != 5:
                    raise InputError(path, ln, "axis needs 3 values and an order")
                if tok[4].upper() != "XYZ":
                    raise InputError(path, ln, f"unsupported axis order {tok[4]!r} (only XYZ)")
                cur.axis = tuple(num(t, path, ln) for t in tok[1:4])
                in_limits = False
            elif k == "dof":
                d = [t.lower() for t in tok[1:]]
                for t in d:
                    if t not in ("rx", "ry", "rz"):
                        raise InputError(path, ln, f"unsupported dof {t!r}")
                if len(set(d)) != len(d):
                    raise InputError(path, ln, "repeated dof")
                cur.dof = d
                in_limits = False
            elif k == "limits":
                in_limits = True
            elif key.startswith("(") and in_limits:
                pass  # continuation of a limits list
            elif k in ("bodymass", "cofmass"):
                in_limits = False
            else:
                raise InputError(path, ln, f"unexpected bone field {key!r}")
        elif section == ":hierarchy":
            k = key.lower()
            if k == "begin":
                in_hier = True
                continue
            if k == "end":
                in_hier = False
                continue
            if not in_hier:
                raise InputError(path, ln, f"hierarchy line outside begin/end: {key!r}")
            parent = tok[0]
            if parent != "root" and parent not in by_name:
                raise InputError(path, ln, f"unknown bone {parent!r} in hierarchy")
            for child in tok[1:]:
                if child not in by_name:
                    raise InputError(path, ln, f"unknown bone {child!r} in hierarchy")
                if child in hier_seen:
                    raise InputError(path, ln, f"bone {child!r} has two parents")
                hier_seen.add(child)
                by_name[child].parent = parent
        else:
            pass  # :version, :name, :documentation text, ... ignored
    if cur is not None:
        raise InputError(path, len(lines), "unterminated bone block")
    if root_order is None:
        raise InputError(path, 0, "no root order line")
    for b in bones:
        if b.parent is None:
            raise InputError(path, b.line, f"bone {b.name!r} is not in the hierarchy")
    # topological order, detecting cycles
    order = []
    state = {}

    def visit(name):
        st = state.get(name)
        if st == 2:
            return
        if st == 1:
            raise InputError(path, by_name[name].line, f"hierarchy cycle at {name!r}")
        state[name] = 1
        p = by_name[name].parent
        if p != "root":
            visit(p)
        state[name] = 2
        order.append(name)

    for b in bones:
        visit(b.name)
    return {
        "unit_len": unit_len,
        "root_order": root_order,
        "root_orient": root_orient,
        "bones": bones,
        "by_name": by_name,
        "topo": order,
    }


# ----------------------------------------------------------------------------
# AMC
# ----------------------------------------------------------------------------

def parse_amc(path, skel):
    """Returns (F, root_values (F,6) as tx ty tz rx ry rz, {bone: (F,3) rx ry rz})."""
    lines = read_text(path)
    by_name = skel["by_name"]
    root_order = skel["root_order"]
    chan_index = {"tx": 0, "ty": 1, "tz": 2, "rx": 3, "ry": 4, "rz": 5}
    root_idx = [chan_index[c] for c in root_order]
    rxyz = {"rx": 0, "ry": 1, "rz": 2}
    bone_idx = {b.name: [rxyz[d] for d in b.dof] for b in skel["bones"]}
    frames = []                # list of dict name -> list of floats
    cur = None
    for ln, raw in enumerate(lines, 1):
        s = strip_comment(raw).strip()
        if not s or s.startswith(":"):
            continue
        tok = s.split()
        if len(tok) == 1 and _INT_RE.match(tok[0]):
            cur = {}
            frames.append(cur)
            continue
        name = tok[0]
        if name == "root":
            need = len(root_order)
        elif name in by_name:
            need = len(bone_idx[name])
        else:
            raise InputError(path, ln, f"unknown bone {name!r}")
        if cur is None:
            raise InputError(path, ln, "bone line before the first frame number")
        vals = [num(t, path, ln) for t in tok[1:]]
        if len(vals) < need:
            raise InputError(path, ln, f"{name}: expected {need} values, got {len(vals)}")
        cur[name] = vals[:need]
    F = len(frames)
    root = np.zeros((F, 6))
    rot = {b.name: np.zeros((F, 3)) for b in skel["bones"]}
    for f, fr in enumerate(frames):
        for name, vals in fr.items():
            if name == "root":
                root[f, root_idx] = vals
            else:
                idx = bone_idx[name]
                if idx:
                    rot[name][f, idx] = vals
    return F, root, rot


# ----------------------------------------------------------------------------
# forward kinematics
# ----------------------------------------------------------------------------

def forward_kinematics(skel, F, root, rot):
    """End points (ASF units) of every bone, plus the root point: dict name -> (F,3)."""
    def axis_frame(ax):
        C = euler_zyx([ax[0]], [ax[1]], [ax[2]])[0]
        return C, C.T

    Cr, Cri = axis_frame(skel["root_orient"])
    Mr = euler_zyx(root[:, 3], root[:, 4], root[:, 5])
    G = {"root": Cr @ Mr @ Cri}
    end = {"root": root[:, 0:3].copy()}
    by_name = skel["by_name"]
    for name in skel["topo"]:
        b = by_name[name]
        C, Ci = axis_frame(b.axis)
        r = rot[name]
        M = euler_zyx(r[:, 0], r[:, 1], r[:, 2])
        Gb = G[b.parent] @ (C @ M @ Ci)
        G[name] = Gb
        v = b.direction * b.length
        end[name] = end[b.parent] + Gb @ v
    return end


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(f"usage: {PROG} <skeleton.asf[.gz]> <motion.amc[.gz]>\n")
        return 2
    try:
        skel = parse_asf(argv[1])
        F, root, rot = parse_amc(argv[2], skel)
    except InputError as e:
        sys.stderr.write(f"{PROG}: {e.path}:{e.line}: {e.what}\n")
        return 1
    end = forward_kinematics(skel, F, root, rot)
    scale = 2.54 / skel["unit_len"]
    names = ["root"] + [b.name for b in skel["bones"]]
    P = np.stack([end[n] for n in names], axis=1) * scale   # (F, B, 3)
    out = ["frame,bone,x,y,z\n"]
    neg0 = "-0.000000000"
    for f in range(F):
        pf = P[f]
        for j, n in enumerate(names):
            x, y, z = ("%.9f" % c for c in pf[j])
            if x == neg0:
                x = x[1:]
            if y == neg0:
                y = y[1:]
            if z == neg0:
                z = z[1:]
            out.append(f"{f},{n},{x},{y},{z}\n")
    sys.stdout.write("".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
