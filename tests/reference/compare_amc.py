#!/usr/bin/env python3
"""Compare two AMC motions on one ASF skeleton, as rotations.

Usage:
    python3 compare_amc.py <skeleton.asf> <a.amc> <b.amc>

Each AMC may or may not carry :FORCE-ALL-JOINTS-BE-3DOF (under it, every bone
with dofs has 3 values: its own dofs in ASF order, then the missing ones in the
order rx, ry, rz; without it, exactly its ASF dofs).  Missing dofs are 0.
Any of the three files may be gzip-compressed: a file that starts with the
gzip magic bytes 1f 8b is decompressed with the gzip module, whatever its name.

For every frame and every bone with dofs (root included) the rotation
M = Rz(rz) Ry(ry) Rx(rx) of each file is turned into a unit quaternion and the
geodesic angle between the two rotations is taken:
    angle = 2 * theta4,  theta4 = 2 * atan2(|q1 - s q2|, |q1 + s q2|),  s = sign(q1.q2)
(theta4 is the 4D angle between the quaternions, with q == -q; the rotation
that takes one to the other turns by twice it).  Also the largest absolute
difference of any root translation channel.

Prints one line of JSON:
    {"frames": L, "max_rotation_deg": ..., "worst": {"frame": f, "bone": name},
     "max_translation": ...}
with f 0-based.  Exit 0 whenever both files parse and have the same frame
count; 1 with a message on stderr when a file does not parse; 3 when the frame
counts differ; 2 on bad usage.
"""

import gzip
import json
import locale
import math
import sys
import zlib

AXES = ("rx", "ry", "rz")
ROOT_CHANNELS = ("tx", "ty", "tz", "rx", "ry", "rz")
GZIP_MAGIC = b"\x1f\x8b"


class ParseError(Exception):
    pass


def read_lines(path, what):
    """Lines of a text file, gunzipped first when it starts with 1f 8b (by content,
    not by name); plain files are decoded as a text-mode open() would."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise ParseError("cannot read %s %s: %s" % (what, path, e))
    if data[:2] == GZIP_MAGIC:
        try:
            data = gzip.decompress(data)
        except (OSError, EOFError, zlib.error) as e:
            raise ParseError("cannot decompress gzip %s %s: %s" % (what, path, e))
    try:
        text = data.decode(locale.getpreferredencoding(False))
    except (UnicodeDecodeError, LookupError) as e:
        raise ParseError("cannot decode %s %s: %s" % (what, path, e))
    return text.splitlines()


def parse_asf(path):
    lines = read_lines(path, "ASF")
    section = None
    root_order = None
    bones = []  # (name, dofs) in ASF order
    cur = None
    for lineno, raw in enumerate(lines, 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if line.startswith(":"):
            section = line.split()[0].lower()
            continue
        tok = line.split()
        key = tok[0].lower()
        if section == ":root" and key == "order":
            root_order = [t.lower() for t in tok[1:]]
            bad = [t for t in root_order if t not in ROOT_CHANNELS]
            if bad:
                raise ParseError("%s:%d: unknown root channel(s) %s" % (path, lineno, bad))
        elif section == ":bonedata":
            if key == "begin":
                cur = [None, []]
            elif key == "end":
                if cur is None or cur[0] is None:
                    raise ParseError("%s:%d: bone block without a name" % (path, lineno))
                bones.append((cur[0], cur[1]))
                cur = None
            elif cur is not None and key == "name" and len(tok) >= 2:
                cur[0] = tok[1]
            elif cur is not None and key == "dof":
                dofs = [t.lower() for t in tok[1:]]
                bad = [d for d in dofs if d not in AXES]
                if bad:
                    raise ParseError("%s:%d: unsupported dof(s) %s" % (path, lineno, bad))
                cur[1] = dofs
    if root_order is None:
        raise ParseError("%s: no ':root' 'order' line" % path)
    return root_order, bones


def parse_amc(path, root_order, bones):
    """Returns a list of frames; each frame: {'root': [tx,ty,tz,rx,ry,rz], bone: [rx,ry,rz]}."""
    lines = read_lines(path, "AMC")
    dof_of = dict(bones)
    dof_bones = [n for n, d in bones if d]
    force3 = False
    frames = []
    cur = None
    for lineno, raw in enumerate(lines, 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith(":"):
            if line.split()[0].upper() == ":FORCE-ALL-JOINTS-BE-3DOF":
                force3 = True
            continue
        tok = line.split()
        if len(tok) == 1 and tok[0].isdigit():
            cur = {"root": [0.0] * 6}
            for n in dof_bones:
                cur[n] = [0.0, 0.0, 0.0]
            frames.append(cur)
            continue
        if cur is None:
            raise ParseError("%s:%d: bone line before the first frame number" % (path, lineno))
        name = tok[0]
        try:
            vals = [float(v) for v in tok[1:]]
        except ValueError:
            raise ParseError("%s:%d: bad number in %r" % (path, lineno, line))
        if any(not math.isfinite(v) for v in vals):
            raise ParseError("%s:%d: non-finite value in %r" % (path, lineno, line))
        if name == "root":
            if len(vals) != len(root_order):
                raise ParseError("%s:%d: root has %d values, expected %d"
                                 % (path, lineno, len(vals), len(root_order)))
            for ch, v in zip(root_order, vals):
                cur["root"][ROOT_CHANNELS.index(ch)] = v
            continue
        if name not in dof_of:
            raise ParseError("%s:%d: bone %r is not in the ASF" % (path, lineno, name))
        dofs = dof_of[name]
        if not dofs:
            raise ParseError("%s:%d: bone %r has no dofs in the ASF" % (path, lineno, name))
        order = list(dofs) + ([a for a in AXES if a not in dofs] if force3 else [])
        if len(vals) != len(order):
            raise ParseError("%s:%d: bone %r has %d values, expected %d (%s)"
                             % (path, lineno, name, len(vals), len(order), " ".join(order)))
        for ax, v in zip(order, vals):
            cur[name][AXES.index(ax)] = v
    if not frames:
        raise ParseError("%s: no frames" % path)
    return frames


def qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def euler_to_quat(rx, ry, rz):
    """Degrees -> unit quaternion (w,x,y,z) of Rz(rz) Ry(ry) Rx(rx)."""
    hx, hy, hz = (math.radians(v) * 0.5 for v in (rx, ry, rz))
    qx = (math.cos(hx), math.sin(hx), 0.0, 0.0)
    qy = (math.cos(hy), 0.0, math.sin(hy), 0.0)
    qz = (math.cos(hz), 0.0, 0.0, math.sin(hz))
    return qmul(qz, qmul(qy, qx))


def rotation_angle_deg(e1, e2):
    q1 = euler_to_quat(*e1)
    q2 = euler_to_quat(*e2)
    s = 1.0 if sum(a * b for a, b in zip(q1, q2)) >= 0.0 else -1.0
    d = math.sqrt(sum((a - s * b) ** 2 for a, b in zip(q1, q2)))
    p = math.sqrt(sum((a + s * b) ** 2 for a, b in zip(q1, q2)))
    return math.degrees(4.0 * math.atan2(d, p))


def main(argv):
    if len(argv) != 4:
        sys.stderr.write("usage: %s <skeleton.asf> <a.amc> <b.amc>\n" % argv[0])
        return 2
    asf, pa, pb = argv[1:]
    try:
        root_order, bones = parse_asf(asf)
        fa = parse_amc(pa, root_order, bones)
        fb = parse_amc(pb, root_order, bones)
    except ParseError as e:
        sys.stderr.write("error: %s\n" % e)
        return 1
    if len(fa) != len(fb):
        sys.stderr.write("error: frame counts differ: %s has %d, %s has %d\n"
                         % (pa, len(fa), pb, len(fb)))
        return 3
    names = ["root"] + [n for n, d in bones if d]
    max_rot = 0.0
    worst = {"frame": 0, "bone": "root"}
    max_tr = 0.0
    for fi, (x, y) in enumerate(zip(fa, fb)):
        for c in range(3):
            dt = abs(x["root"][c] - y["root"][c])
            if dt > max_tr:
                max_tr = dt
        for n in names:
            ex = x[n][3:6] if n == "root" else x[n]
            ey = y[n][3:6] if n == "root" else y[n]
            ang = rotation_angle_deg(ex, ey)
            if ang > max_rot:
                max_rot = ang
                worst = {"frame": fi, "bone": n}
    print(json.dumps({"frames": len(fa), "max_rotation_deg": max_rot,
                      "worst": worst, "max_translation": max_tr}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
