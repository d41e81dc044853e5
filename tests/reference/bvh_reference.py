#!/usr/bin/env python3
"""Independent pure-Python reference for BVH input: forward kinematics and the
five interpolation schemes in their BVH forms.

Written from /work/shared/docs/MOCAP.md ("BVH input", "Rotations",
"Keyframes", "The schemes", "Keyframes that are not uniform in time") only;
the scheme math (control points, slerps, SQUAD, the non-uniform-key rules) is
imported from reference_interp.py, the ASF/AMC reference written from the same
spec.  Standard library only, doubles.

Usage:
    bvh_reference.py positions IN.bvh [--unit cm|m|mm|in]
    bvh_reference.py interpolate IN.bvh SCHEME (--n N | --keyframes K0,K1,...) [--unit U]
SCHEME: linear-euler, bezier-euler, slerp, bezier-slerp, squad.

Output (stdout, one JSON object; numbers are Python doubles, repr-exact):
  positions:   {"points": [names], "frames": [[[x, y, z], ...], ...]}
               every joint in file order, each followed (when it has one) by
               its End Site, named "JOINT/end"; world positions, centimetres
               (file lengths are in --unit, default cm: m x100, mm x0.1,
               in x2.54).
  interpolate: {"joints": [names], "channels": [[every channel value in file
               order] per frame], "rotations": [[[w, x, y, z] per joint] per
               frame], "positions": [as "frames" above]}.

Reading rules (MOCAP.md "BVH input"): HIERARCHY, one ROOT, JOINT, End Site
(at most one per joint, OFFSET only); a joint name is the rest of its line (it
may hold ':' or spaces); OFFSET x y z; CHANNELS n c1..cn, any subset and order
of X/Y/Zposition and X/Y/Zrotation (case-insensitive, no repeats); MOTION,
"Frames: F", "Frame Time: s" (any spaces or tabs), then exactly F non-blank
lines of exactly (total channels) numbers each; blank lines are skipped; CRLF
and a UTF-8 BOM are accepted.  Malformed input: "bvh_reference.py: FILE:LINE:
what" on stderr and exit status 2 (usage errors also exit 2).  Duplicate joint
names, a second ROOT, a hierarchy with no channels, non-finite numbers and
trailing data are errors.

Kinematics: R_j = R_a1 . R_a2 . R_a3 over the joint's rotation channels in the
listed order (degrees, column vectors, intrinsic); t_j = OFFSET with the
joint's position channels replacing the matching components; W_j = W_parent .
R_j, p_j = p_parent + W_parent . t_j (root: W_parent = I, p_parent = 0); End
Site e at p_j + W_j . e.

Schemes (BVH forms):
  * linear-euler / bezier-euler: every channel value (positions and angles)
    interpolated as a number in the file's own layout; "rotations" and
    "positions" are computed from the interpolated channels.
  * slerp / bezier-slerp / squad: each joint's R_j (as a unit quaternion)
    interpolated; position channels (root and any other joint) follow the
    scheme's translation rule: slerp -> linear, bezier-slerp and squad ->
    Bezier Euler.  "rotations" is the authoritative result and "positions"
    are computed from it.
Keyframes: --n N gives keys 0, N+1, 2(N+1), ... <= F-1 with MOCAP.md's uniform
formulas; --keyframes gives explicit 0-based, strictly increasing keys inside
the motion with reference_interp.py's interval-aware rules (identical numbers
on uniform keys).  Key frames, frames before the first key and after the last
are copied verbatim from the input (channels exactly, rotations computed from
those channels); fewer than two keys copy everything.

"rotations": unit quaternion [w, x, y, z] of R_j, sign fixed so that w >= 0
(q and -q are the same rotation); joints without rotation channels give
[1, 0, 0, 0].

"channels" of an interpolated frame under a quaternion scheme: position
channels are the interpolated numbers; a joint's rotation channels are Euler
angles in its own channel order recovered from the interpolated rotation:
  * 3 rotation channels (axes a1 a2 a3): the valid triples are the principal
    decomposition (b = middle angle in [-90, 90]) and its flip
    (a1+180, 180-b, a3+180), each angle shifted by a multiple of 360; of the
    two, after shifting every angle to the multiple of 360 nearest the INPUT
    FILE'S value of that channel on the same frame, the one with the smaller
    sum of squared differences (in degrees) to those input values is written
    (the principal one on a tie; "nearest multiple" is x + 360 round((ref -
    x)/360), Python's round, ties to even).  At gimbal lock (cos b <= 16 eps,
    b = atan2(s R[a1][a3], hypot(R[a1][a1], R[a1][a2])), s = +1 for the
    cyclic orders XYZ YZX ZXY, -1 otherwise) only a1 + c.a3 is determined
    (c = +-1): the pair is split evenly around the input's values, which is
    the closest triple of that whole family, and b is shifted as above.
  * 1 rotation channel: the angle about that axis, shifted by 360s to the
    nearest of the input's value.
  * 2 rotation channels (a1 a2): the 3-axis decomposition with the missing
    axis appended as a3, the candidate whose a3 is nearer 0 (mod 360), a3
    dropped, a1 and a2 shifted to the nearest of the input's values.  Exact
    whenever the interpolated rotation is representable as R_a1 . R_a2
    (always on keys); in general it is not, and "rotations" is what counts.
"""

import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference_interp as RI  # noqa: E402

PROG = "bvh_reference.py"
EPS = sys.float_info.epsilon
UNITS = {"cm": 1.0, "m": 100.0, "mm": 0.1, "in": 2.54}
SCHEMES = ("linear-euler", "bezier-euler", "slerp", "bezier-slerp", "squad")
CHANNEL_NAMES = {
    "xposition": ("pos", 0), "yposition": ("pos", 1), "zposition": ("pos", 2),
    "xrotation": ("rot", 0), "yrotation": ("rot", 1), "zrotation": ("rot", 2),
}
CHANNEL_TEXT = {("pos", 0): "Xposition", ("pos", 1): "Yposition", ("pos", 2): "Zposition",
                ("rot", 0): "Xrotation", ("rot", 1): "Yrotation", ("rot", 2): "Zrotation"}
_NUM_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\Z")
_INT_RE = re.compile(r"\d+\Z")


class BvhError(Exception):
    def __init__(self, path, line, what):
        super().__init__("%s:%d: %s" % (path, line, what))


# --------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------

class Joint:
    def __init__(self, name, parent, line):
        self.name = name
        self.parent = parent          # index into Motion.joints, -1 for the root
        self.line = line
        self.offset = None            # [x, y, z] in file units
        self.channels = []            # [(kind, axis)], kind "pos" or "rot", axis 0..2
        self.first = 0                # index of its first channel in a frame
        self.end_site = None          # [x, y, z] or None
        self.children = []

    @property
    def rot_axes(self):
        return [a for k, a in self.channels if k == "rot"]


class Motion:
    def __init__(self, path, joints, frames, frame_time):
        self.path = path
        self.joints = joints          # file (pre-)order
        self.frames = frames          # list of lists of floats
        self.frame_time = frame_time
        self.width = sum(len(j.channels) for j in joints)


def _number(tok, path, line, what="number"):
    if not _NUM_RE.match(tok):
        raise BvhError(path, line, "expected a %s, got %r" % (what, tok))
    v = float(tok)
    if not math.isfinite(v):
        raise BvhError(path, line, "number out of range: %r" % tok)
    return v


def read_bvh(path):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise BvhError(path, 0, "cannot read: %s" % (e.strerror or e))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise BvhError(path, data[:e.start].count(b"\n") + 1, "not UTF-8 text")
    if text.startswith("\ufeff"):
        text = text[1:]
    return parse_bvh(text, path)


def parse_bvh(text, path="<bvh>"):
    lines = text.splitlines()
    motion_at = None
    tokens = []                       # (token, line number)
    for ln, raw in enumerate(lines, 1):
        s = raw.strip()
        if s.upper() == "MOTION":
            motion_at = ln
            break
        for tok in re.findall(r"[{}]|[^\s{}]+", s):
            tokens.append((tok, ln))
    last_line = len(lines)
    if motion_at is None:
        raise BvhError(path, last_line, "no MOTION line")
    pos = [0]

    def peek():
        return tokens[pos[0]] if pos[0] < len(tokens) else (None, motion_at)

    def take():
        t = peek()
        if t[0] is None:
            raise BvhError(path, motion_at, "hierarchy ends early (MOTION reached)")
        pos[0] += 1
        return t

    def expect(word):
        tok, ln = take()
        if tok != word:
            raise BvhError(path, ln, "expected %r, got %r" % (word, tok))
        return ln

    def name_after(ln_kw, kw):
        parts = []
        while True:
            tok, ln = peek()
            if tok is None or ln != ln_kw or tok in "{}":
                break
            parts.append(tok)
            pos[0] += 1
        if not parts:
            raise BvhError(path, ln_kw, "%s without a name" % kw)
        return " ".join(parts)

    joints = []
    names = {}

    def read_three(ln_kw, what):
        vals = []
        for _ in range(3):
            tok, ln = take()
            vals.append(_number(tok, path, ln, what))
        return vals

    def body(j):
        """Reads a joint's block after its '{' up to and including its '}'."""
        while True:
            tok, ln = take()
            key = tok.upper()
            if tok == "}":
                if j.offset is None:
                    raise BvhError(path, ln, "joint %r has no OFFSET" % j.name)
                return
            if key == "OFFSET":
                if j.offset is not None:
                    raise BvhError(path, ln, "second OFFSET in joint %r" % j.name)
                j.offset = read_three(ln, "OFFSET value")
            elif key == "CHANNELS":
                if j.channels or getattr(j, "_had_channels", False):
                    raise BvhError(path, ln, "second CHANNELS in joint %r" % j.name)
                j._had_channels = True
                ntok, nln = take()
                if not _INT_RE.match(ntok):
                    raise BvhError(path, nln, "CHANNELS count must be an integer, got %r" % ntok)
                n = int(ntok)
                if n > 6:
                    raise BvhError(path, nln, "CHANNELS count %d > 6" % n)
                for _ in range(n):
                    ctok, cln = take()
                    c = CHANNEL_NAMES.get(ctok.lower())
                    if c is None:
                        raise BvhError(path, cln, "unknown channel %r (CHANNELS %d)" % (ctok, n))
                    if c in j.channels:
                        raise BvhError(path, cln, "channel %r repeated" % ctok)
                    j.channels.append(c)
            elif key in ("JOINT", "ROOT"):
                if key == "ROOT":
                    raise BvhError(path, ln, "ROOT inside a joint")
                joint(ln, j)
            elif key == "END":
                stok, sln = take()
                if stok.upper() != "SITE":
                    raise BvhError(path, sln, "expected 'Site' after 'End', got %r" % stok)
                if j.end_site is not None:
                    raise BvhError(path, sln, "second End Site in joint %r" % j.name)
                expect("{")
                otok, oln = take()
                if otok.upper() != "OFFSET":
                    raise BvhError(path, oln, "End Site holds only an OFFSET, got %r" % otok)
                j.end_site = read_three(oln, "End Site OFFSET value")
                expect("}")
            else:
                raise BvhError(path, ln, "unexpected %r in joint %r" % (tok, j.name))

    def joint(ln_kw, parent):
        kw = "ROOT" if parent is None else "JOINT"
        name = name_after(ln_kw, kw)
        if name in names:
            raise BvhError(path, ln_kw, "duplicate joint name %r (first at line %d)"
                           % (name, joints[names[name]].line))
        j = Joint(name, -1 if parent is None else names[parent.name], ln_kw)
        names[name] = len(joints)
        joints.append(j)
        if parent is not None:
            parent.children.append(len(joints) - 1)
        expect("{")
        body(j)

    tok, ln = take()
    if tok.upper() != "HIERARCHY":
        raise BvhError(path, ln, "expected HIERARCHY, got %r" % tok)
    tok, ln = take()
    if tok.upper() != "ROOT":
        raise BvhError(path, ln, "expected ROOT, got %r" % tok)
    joint(ln, None)
    tok, ln = peek()
    if tok is not None:
        if tok.upper() == "ROOT":
            raise BvhError(path, ln, "a second ROOT (only one hierarchy is supported)")
        raise BvhError(path, ln, "unexpected %r after the ROOT block" % tok)
    first = 0
    for j in joints:
        j.first = first
        first += len(j.channels)
    width = first
    if width == 0:
        raise BvhError(path, motion_at, "the hierarchy has no CHANNELS")

    # MOTION section
    rest = [(ln, lines[ln - 1].strip()) for ln in range(motion_at + 1, last_line + 1)]
    rest = [(ln, s) for ln, s in rest if s]
    if not rest:
        raise BvhError(path, last_line, "no 'Frames:' line after MOTION")
    ln, s = rest[0]
    m = re.match(r"Frames\s*:\s*(\S+)\Z", s, re.I)
    if not m:
        raise BvhError(path, ln, "expected 'Frames: F', got %r" % s)
    if not _INT_RE.match(m.group(1)):
        raise BvhError(path, ln, "frame count must be a non-negative integer, got %r" % m.group(1))
    nframes = int(m.group(1))
    if len(rest) < 2:
        raise BvhError(path, ln, "no 'Frame Time:' line")
    ln, s = rest[1]
    m = re.match(r"Frame\s+Time\s*:\s*(\S+)\Z", s, re.I)
    if not m:
        raise BvhError(path, ln, "expected 'Frame Time: s', got %r" % s)
    frame_time = _number(m.group(1), path, ln, "frame time")
    if frame_time <= 0.0:
        raise BvhError(path, ln, "frame time must be positive, got %r" % m.group(1))
    data = rest[2:]
    frames = []
    for ln, s in data:
        if len(frames) == nframes:
            raise BvhError(path, ln, "data after the %d frames that 'Frames:' announces" % nframes)
        toks = s.split()
        if len(toks) != width:
            raise BvhError(path, ln, "frame %d has %d values, the hierarchy has %d channels"
                           % (len(frames), len(toks), width))
        frames.append([_number(t, path, ln, "channel value") for t in toks])
    if len(frames) < nframes:
        raise BvhError(path, last_line, "file ends after %d of the %d frames that 'Frames:' "
                       "announces" % (len(frames), nframes))
    return Motion(path, joints, frames, frame_time)


# --------------------------------------------------------------------------
# Rotations
# --------------------------------------------------------------------------

def axis_quat(axis, deg):
    h = math.radians(deg) * 0.5
    q = [math.cos(h), 0.0, 0.0, 0.0]
    q[1 + axis] = math.sin(h)
    return tuple(q)


def axis_matrix(axis, deg):
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)
    if axis == 0:
        return ((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c))
    if axis == 1:
        return ((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c))
    return ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))


IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def mat_mul(A, B):
    return tuple(tuple(A[r][0] * B[0][c] + A[r][1] * B[1][c] + A[r][2] * B[2][c]
                       for c in range(3)) for r in range(3))


def mat_vec(A, v):
    return [A[r][0] * v[0] + A[r][1] * v[1] + A[r][2] * v[2] for r in range(3)]


def euler_matrix(axes, angles):
    """R = R_a1(angle1) . R_a2(angle2) ... (degrees)."""
    R = IDENTITY
    for a, d in zip(axes, angles):
        R = mat_mul(R, axis_matrix(a, d))
    return R


def euler_quat(axes, angles):
    q = (1.0, 0.0, 0.0, 0.0)
    for a, d in zip(axes, angles):
        q = RI.qmul(q, axis_quat(a, d))
    return q


def canonical(q):
    return tuple(-c for c in q) if q[0] < 0.0 else tuple(q)


def nearest(x, ref):
    """x shifted by a multiple of 360 to lie nearest ref."""
    return x + 360.0 * round((ref - x) / 360.0)


def wrap180(x):
    return x - 360.0 * round(x / 360.0)


def _decompose3(R, order):
    """Principal (alpha, beta, gamma) in degrees with R = R_i(alpha) R_j(beta)
    R_k(gamma), (i, j, k) = order, all distinct; plus the gimbal data
    (None, or (phi, c): only alpha + c.gamma = phi is determined)."""
    i, j, k = order
    s = 1.0 if (j - i) % 3 == 1 else -1.0
    sb = s * R[i][k]
    cb = math.hypot(R[i][i], R[i][j])
    beta = math.degrees(math.atan2(sb, cb))
    if cb > 16.0 * EPS:
        alpha = math.degrees(math.atan2(-s * R[j][k], R[k][k]))
        gamma = math.degrees(math.atan2(-s * R[i][j], R[i][i]))
        return (alpha, beta, gamma), None
    phi = math.degrees(math.atan2(s * R[k][j], R[j][j]))
    c = s * (1.0 if sb > 0.0 else -1.0)
    return (phi, beta, 0.0), (phi, c)


def matrix_to_angles(R, axes, ref):
    """Angles for the channel axes (1, 2 or 3 distinct axes) giving R, chosen
    nearest ref (the input's values); see the module docstring."""
    n = len(axes)
    if n == 1:
        a = axes[0]
        b, c = (a + 1) % 3, (a + 2) % 3
        return [nearest(math.degrees(math.atan2(R[c][b], R[b][b])), ref[0])]
    if n == 2:
        missing = [x for x in (0, 1, 2) if x not in axes][0]
        (al, be, ga), gim = _decompose3(R, list(axes) + [missing])
        if gim is not None:
            return [nearest(gim[0], ref[0]), nearest(be, ref[1])]
        flip = (al + 180.0, 180.0 - be, ga + 180.0)
        if abs(wrap180(flip[2])) < abs(wrap180(ga)):
            al, be = flip[0], flip[1]
        return [nearest(al, ref[0]), nearest(be, ref[1])]
    (al, be, ga), gim = _decompose3(R, axes)
    if gim is not None:
        phi, c = gim
        delta = wrap180(phi - (ref[0] + c * ref[2]))
        return [ref[0] + delta / 2.0, nearest(be, ref[1]), ref[2] + c * delta / 2.0]
    best = None
    for cand in ((al, be, ga), (al + 180.0, 180.0 - be, ga + 180.0)):
        shifted = [nearest(x, r) for x, r in zip(cand, ref)]
        d = sum((x - r) ** 2 for x, r in zip(shifted, ref))
        if best is None or d < best[0]:
            best = (d, shifted)
    return best[1]


# --------------------------------------------------------------------------
# Forward kinematics
# --------------------------------------------------------------------------

def point_names(motion):
    out = []
    for j in motion.joints:
        out.append(j.name)
        if j.end_site is not None:
            out.append(j.name + "/end")
    return out


def translations(motion, frame):
    """t_j per joint: OFFSET with the position channels applied (file units)."""
    out = []
    for j in motion.joints:
        t = list(j.offset)
        for c, (kind, axis) in enumerate(j.channels):
            if kind == "pos":
                t[axis] = frame[j.first + c]
        out.append(t)
    return out


def rotation_channels(joint, frame):
    """A joint's rotation channels in file order: (axes, angles in degrees)."""
    axes, angles = [], []
    for c, (kind, axis) in enumerate(joint.channels):
        if kind == "rot":
            axes.append(axis)
            angles.append(frame[joint.first + c])
    return axes, angles


def local_matrices(motion, frame):
    return [euler_matrix(*rotation_channels(j, frame)) for j in motion.joints]


def local_quats(motion, frame):
    return [local_quats_joint(j, frame) for j in motion.joints]


def fk(motion, rots, trans, scale):
    """World points (cm) from local rotation matrices and translations."""
    W = [None] * len(motion.joints)
    P = [None] * len(motion.joints)
    pts = []
    for n, j in enumerate(motion.joints):
        t = [x * scale for x in trans[n]]
        if j.parent < 0:
            W[n] = rots[n]
            P[n] = t
        else:
            Wp, Pp = W[j.parent], P[j.parent]
            w = mat_vec(Wp, t)
            P[n] = [Pp[0] + w[0], Pp[1] + w[1], Pp[2] + w[2]]
            W[n] = mat_mul(Wp, rots[n])
        pts.append(list(P[n]))
        if j.end_site is not None:
            e = mat_vec(W[n], [x * scale for x in j.end_site])
            pts.append([P[n][0] + e[0], P[n][1] + e[1], P[n][2] + e[2]])
    return pts


def positions(motion, scale):
    return [fk(motion, local_matrices(motion, f), translations(motion, f), scale)
            for f in motion.frames]


# --------------------------------------------------------------------------
# Interpolation
# --------------------------------------------------------------------------

class Curves:
    """The curves of one scheme through the keys; at(n, t) evaluates segment n
    (keys[n] .. keys[n+1]) at t in [0, 1] (or beyond, for derivative checks).

    uniform=True uses MOCAP.md's uniform formulas (the --n form), False the
    interval-aware ones of reference_interp.py (the --keyframes form)."""

    def __init__(self, motion, scheme, keys, uniform):
        if scheme not in SCHEMES:
            raise ValueError("unknown scheme %r" % scheme)
        self.motion = motion
        self.scheme = scheme
        self.keys = list(keys)
        self.h = [self.keys[n + 1] - self.keys[n] for n in range(len(self.keys) - 1)]
        frames = motion.frames
        m = len(self.keys) - 1
        euler = scheme in ("linear-euler", "bezier-euler")
        # which channels are numbers, and with which rule
        self.num_channels = []
        for j in motion.joints:
            for c, (kind, _axis) in enumerate(j.channels):
                if euler or kind == "pos":
                    self.num_channels.append(j.first + c)
        self.bezier_numbers = scheme in ("bezier-euler", "bezier-slerp", "squad")
        self.p = {}
        self.ctl = {}
        for c in self.num_channels:
            p = [frames[k][c] for k in self.keys]
            self.p[c] = p
            if self.bezier_numbers:
                self.ctl[c] = (RI.bezier_controls_scalar(p) if uniform
                               else RI.keyed_controls_scalar(p, self.h))
        # quaternion joints
        self.quat_joints = []
        self.q = {}
        self.qctl = {}
        if not euler:
            for n, j in enumerate(motion.joints):
                if not j.rot_axes:
                    continue
                self.quat_joints.append(n)
                q = [local_quats_joint(j, frames[k]) for k in self.keys]
                if scheme in ("bezier-slerp", "squad"):
                    for s in range(m):       # sign-consistent keys (schemes 4, 5)
                        if RI.qdot(q[s], q[s + 1]) < 0.0:
                            q[s + 1] = RI.qneg(q[s + 1])
                    if scheme == "bezier-slerp":
                        self.qctl[n] = (RI.bezier_controls_quat(q) if uniform
                                        else RI.keyed_controls_quat(q, self.h))
                    else:
                        self.qctl[n] = (RI.squad_controls(q) if uniform
                                        else RI.keyed_squad_controls(q, self.h))
                self.q[n] = q

    def number(self, c, n, t):
        p = self.p[c]
        if not self.bezier_numbers:
            return RI.lerp(p[n], p[n + 1], t)
        a, b = self.ctl[c]
        return RI.de_casteljau_scalar(p[n], a[n], b[n + 1], p[n + 1], t)

    def quat(self, j, n, t):
        q = self.q[j]
        if self.scheme == "slerp":
            return RI.slerp(q[n], q[n + 1], t)
        if self.scheme == "squad":
            s = self.qctl[j]
            return RI.squad_eval(q[n], q[n + 1], s[n], s[n + 1], t)
        a, b = self.qctl[j]
        return RI.de_casteljau_quat(q[n], a[n], b[n + 1], q[n + 1], t)


def local_quats_joint(j, frame):
    return euler_quat(*rotation_channels(j, frame))


def interpolate(motion, scheme, keys, uniform, scale=1.0):
    """Returns (channels, rotations, positions) per frame."""
    frames = motion.frames
    chans = [list(f) for f in frames]
    quats = [[canonical(q) for q in local_quats(motion, f)] for f in frames]
    mats = [local_matrices(motion, f) for f in frames]
    quat_scheme = scheme not in ("linear-euler", "bezier-euler")
    if len(keys) >= 2:
        cur = Curves(motion, scheme, keys, uniform)
        for n in range(len(keys) - 1):
            k0, k1 = keys[n], keys[n + 1]
            hn = float(k1 - k0)
            for f in range(k0 + 1, k1):
                t = (f - k0) / hn
                row = chans[f]
                for c in cur.num_channels:
                    row[c] = cur.number(c, n, t)
                if not quat_scheme:
                    quats[f] = [canonical(q) for q in local_quats(motion, row)]
                    mats[f] = local_matrices(motion, row)
                    continue
                for ji in cur.quat_joints:
                    j = motion.joints[ji]
                    q = RI.qnormalize(cur.quat(ji, n, t))
                    quats[f][ji] = canonical(q)
                    R = RI.quat_to_matrix(q)
                    mats[f][ji] = R
                    slots = [j.first + c for c, (kind, _a) in enumerate(j.channels)
                             if kind == "rot"]
                    ref = [frames[f][s] for s in slots]
                    for s, v in zip(slots, matrix_to_angles(R, j.rot_axes, ref)):
                        row[s] = v
    pos = [fk(motion, mats[f], translations(motion, chans[f]), scale)
           for f in range(len(frames))]
    return chans, quats, pos


def uniform_keys(L, N):
    if N <= 0:
        return []
    return list(range(0, L, N + 1))


# --------------------------------------------------------------------------
# Writing (used by make_bvh_variants.py)
# --------------------------------------------------------------------------

def format_bvh(joints, frames, frame_time, newline="\n", indent="  ", sep=" "):
    """BVH text for joints (objects with name, offset, channels, end_site,
    children as in Joint; joints[0] the root) and frames (lists of floats)."""
    out = ["HIERARCHY"]
    r = repr

    def emit(n, depth):
        j = joints[n]
        pad = indent * depth
        out.append(pad + ("ROOT " if depth == 0 else "JOINT ") + j.name)
        out.append(pad + "{")
        out.append(pad + indent + "OFFSET" + sep + sep.join(r(float(x)) for x in j.offset))
        # always a CHANNELS line (CHANNELS 0 when none): bvhio requires one
        out.append(pad + indent + "CHANNELS" + sep + str(len(j.channels)) +
                   "".join(sep + CHANNEL_TEXT[c] for c in j.channels))
        if j.end_site is not None:
            out.append(pad + indent + "End Site")
            out.append(pad + indent + "{")
            out.append(pad + indent * 2 + "OFFSET" + sep +
                       sep.join(r(float(x)) for x in j.end_site))
            out.append(pad + indent + "}")
        for c in j.children:
            emit(c, depth + 1)
        out.append(pad + "}")

    emit(0, 0)
    out.append("MOTION")
    out.append("Frames:" + sep + str(len(frames)))
    out.append("Frame Time:" + sep + r(float(frame_time)))
    for f in frames:
        out.append(sep.join(r(float(v)) for v in f))
    return newline.join(out) + newline


# --------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------

USAGE = ("usage: %s positions IN.bvh [--unit cm|m|mm|in]\n"
         "       %s interpolate IN.bvh SCHEME (--n N | --keyframes K0,K1,...) [--unit U]\n"
         "       SCHEME: %s\n" % (PROG, PROG, ", ".join(SCHEMES)))


class UsageError(Exception):
    pass


def _options(args, allowed):
    opts = {}
    rest = []
    i = 0
    while i < len(args):
        a = args[i]
        if a.startswith("--"):
            if a not in allowed:
                raise UsageError("unknown option %r" % a)
            if i + 1 >= len(args):
                raise UsageError("%s needs a value" % a)
            if a in opts:
                raise UsageError("%s given twice" % a)
            opts[a] = args[i + 1]
            i += 2
        else:
            rest.append(a)
            i += 1
    if "--unit" in opts and opts["--unit"] not in UNITS:
        raise UsageError("--unit must be one of cm, m, mm, in (got %r)" % opts["--unit"])
    return opts, rest


def _dump(obj):
    sys.stdout.write(json.dumps(obj, separators=(",", ":"), allow_nan=False,
                                ensure_ascii=False))
    sys.stdout.write("\n")


def main(argv):
    try:
        if len(argv) < 2 or argv[1] not in ("positions", "interpolate"):
            raise UsageError("expected 'positions' or 'interpolate'")
        cmd = argv[1]
        if cmd == "positions":
            opts, rest = _options(argv[2:], ("--unit",))
            if len(rest) != 1:
                raise UsageError("positions takes one BVH file")
            path = rest[0]
        else:
            opts, rest = _options(argv[2:], ("--unit", "--n", "--keyframes"))
            if len(rest) != 2:
                raise UsageError("interpolate takes a BVH file and a scheme")
            path, scheme = rest
            if scheme not in SCHEMES:
                raise UsageError("unknown scheme %r" % scheme)
            if ("--n" in opts) == ("--keyframes" in opts):
                raise UsageError("give exactly one of --n N and --keyframes K0,K1,...")
            explicit = None
            if "--n" in opts:
                if not (_INT_RE.match(opts["--n"]) and opts["--n"].isascii()):
                    raise UsageError("--n must be a non-negative integer (got %r)" % opts["--n"])
                N = int(opts["--n"])
            else:
                try:
                    explicit = RI.parse_keyframes(opts["--keyframes"])
                except ValueError as e:
                    raise UsageError("--keyframes: %s" % e)
        scale = UNITS[opts.get("--unit", "cm")]
    except UsageError as e:
        sys.stderr.write("%s: %s\n%s" % (PROG, e, USAGE))
        return 2
    try:
        motion = read_bvh(path)
    except BvhError as e:
        sys.stderr.write("%s: %s\n" % (PROG, e))
        return 2
    try:
        if cmd == "positions":
            _dump({"points": point_names(motion), "frames": positions(motion, scale)})
            return 0
        L = len(motion.frames)
        if explicit is None:
            keys, uniform = uniform_keys(L, N), True
        else:
            if explicit[-1] > L - 1:
                sys.stderr.write("%s: --keyframes: keyframe %d is outside the motion "
                                 "(frames 0..%d)\n" % (PROG, explicit[-1], L - 1))
                return 2
            keys, uniform = explicit, False
        chans, quats, pos = interpolate(motion, scheme, keys, uniform, scale)
        _dump({"joints": [j.name for j in motion.joints], "channels": chans,
               "rotations": [[list(q) for q in fr] for fr in quats], "positions": pos})
    except ValueError as e:   # non-finite result (json allow_nan=False)
        sys.stderr.write("%s: %s\n" % (PROG, e))
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
