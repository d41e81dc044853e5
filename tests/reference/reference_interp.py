#!/usr/bin/env python3
"""Independent pure-Python reference for the five mocap interpolation schemes.

Usage:
    python3 reference_interp.py <skeleton.asf> <motion.amc> <l|b> <e|q> <N> <out.amc>
    python3 reference_interp.py <skeleton.asf> <motion.amc> <scheme-name> <N> <out.amc>
    python3 reference_interp.py <skeleton.asf> <motion.amc> <scheme-name> --keyframes K0,K1,...,Km <out.amc>

    l e  linear Euler          b e  Bezier Euler
    l q  SLERP quaternion      b q  Bezier SLERP quaternion (Shoemake)

    scheme-name: linear-euler (= l e), bezier-euler (= b e), slerp (= l q),
                 bezier-slerp (= b q), squad (scheme 5; no l/b e/q flags).

Input ASF/AMC files may be gzip-compressed: a file whose first two bytes are
1f 8b is decompressed with the gzip module (whatever its name); any other file
is read as plain text.

Follows docs/MOCAP.md literally (standard library only, doubles):
  * rotation of a bone: M = Rz(rz) . Ry(ry) . Rx(rx), column vectors, degrees,
    missing dofs are 0;
  * keyframes 0, N+1, 2(N+1), ... <= L-1; frames strictly between two keys get
    t = j/(N+1); frames after the last key are copied; keyframes are copied
    verbatim from the input (so they are reproduced exactly); a motion with a
    single keyframe is copied whole;
  * Bezier Euler / Bezier SLERP control points per MOCAP.md (first/last rules,
    two keys -> straight line / plain slerp), shorter-arc slerps everywhere;
  * SQUAD (scheme 5, Shoemake 1987): each bone's key quaternions are made
    sign-consistent as in scheme 4 (negate q_{n+1} when q_n.q_{n+1} < 0); inner
    points s_0 = q_0, s_m = q_m and, for 0 < n < m,
        s_n = q_n . exp(-(log(q_n^-1 q_{n+1}) + log(q_n^-1 q_{n-1})) / 4),
    log(w, v) = v/|v| . atan2(|v|, w) (0 when |v| = 0),
    exp(u) = (cos|u|, u/|u| . sin|u|)  ((1, 0) when |u| = 0);
    on segment n at t
        Squad = Slerp(Slerp(q_n, q_{n+1}, t), Slerp(s_n, s_{n+1}, t), 2t(1-t))
    with all three slerps PLAIN (no sign flip, angle in [0, pi]).  With two keys
    s_0 = q_0 and s_1 = q_1, so squad is the slerp of the two keys.  Root
    translation: Bezier Euler (scheme 2);
  * quaternion -> matrix -> Euler with the MOCAP.md formula (cy > 16*eps).
  * explicit keyframes (--keyframes, scheme names only): K are 0-based frame
    indices, strictly increasing, within the motion; frames before K0 and after
    Km are copied, keys are copied verbatim, a single key copies everything; on
    segment n (keys k_n < k_{n+1}, h_n = k_{n+1} - k_n) frame f gets
    t = (f - k_n)/h_n.  Linear Euler and SLERP use only t.  The Bezier Euler,
    Bezier SLERP and SQUAD control points take the interval lengths into
    account (see "Explicit keyframes" below; the Bezier end keys use the
    interval ratios h_0/h_1 and h_{m-1}/h_{m-2} capped at 1); on uniform keys
    they are exactly the MOCAP.md formulas.  The uniform forms above do not go
    through this code.
Output AMC: :FULLY-SPECIFIED, :DEGREES, :FORCE-ALL-JOINTS-BE-3DOF; every bone
with dofs is written with 3 values: its own dofs in ASF order, then the missing
ones in the order rx, ry, rz.  Numbers are written with repr().
"""

import gzip
import locale
import math
import sys
import zlib

AXES = ("rx", "ry", "rz")
ROOT_CHANNELS = ("tx", "ty", "tz", "rx", "ry", "rz")
EPS = sys.float_info.epsilon  # DBL_EPSILON: "use double precision throughout"
NLERP_THETA = 1e-6            # 4D angle (rad) below which slerp -> normalized lerp
GZIP_MAGIC = b"\x1f\x8b"

# Scheme names of the second command-line form -> (kind, rep) of interpolate().
# kind "s" (SQUAD) exists only as a scheme name: it has no course-driver flags.
SCHEMES = {
    "linear-euler": ("l", "e"),
    "bezier-euler": ("b", "e"),
    "slerp": ("l", "q"),
    "bezier-slerp": ("b", "q"),
    "squad": ("s", "q"),
}


class ParseError(Exception):
    pass


def read_lines(path, what):
    """Lines of a text file, gunzipped first when it starts with the gzip magic 1f 8b.

    Detection is by content, not by name.  Plain files are decoded as a
    text-mode open() would (the locale's preferred encoding), so they behave
    as before."""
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


# --------------------------------------------------------------------------
# ASF
# --------------------------------------------------------------------------

class Skeleton:
    """What the interpolator needs from an ASF file."""

    def __init__(self, root_order, bones):
        self.root_order = root_order  # list like ['tx','ty','tz','rx','ry','rz']
        self.bones = bones            # list of (name, [dofs]) in ASF order (all bones)
        self.dof_bones = [(n, d) for (n, d) in bones if d]
        self.dof_of = {n: d for (n, d) in bones}

    @staticmethod
    def amc_order(dofs):
        """Value order of a bone line under :FORCE-ALL-JOINTS-BE-3DOF."""
        return list(dofs) + [a for a in AXES if a not in dofs]


def parse_asf(path):
    lines = read_lines(path, "ASF")
    section = None
    root_order = None
    bones = []
    cur = None  # dict while inside begin/end
    for lineno, raw in enumerate(lines, 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if line.startswith(":"):
            section = line.split()[0].lower()
            continue
        tok = line.split()
        key = tok[0].lower()
        if section == ":root":
            if key == "order":
                root_order = [t.lower() for t in tok[1:]]
                for t in root_order:
                    if t not in ROOT_CHANNELS:
                        raise ParseError("%s:%d: unknown root channel %r" % (path, lineno, t))
        elif section == ":bonedata":
            if key == "begin":
                cur = {"name": None, "dof": []}
            elif key == "end":
                if cur is None or cur["name"] is None:
                    raise ParseError("%s:%d: bone block without a name" % (path, lineno))
                bones.append((cur["name"], cur["dof"]))
                cur = None
            elif cur is not None:
                if key == "name":
                    if len(tok) < 2:
                        raise ParseError("%s:%d: empty bone name" % (path, lineno))
                    cur["name"] = tok[1]
                elif key == "dof":
                    dofs = [t.lower() for t in tok[1:]]
                    for d in dofs:
                        if d not in AXES:
                            raise ParseError("%s:%d: unsupported dof %r (only rx ry rz)"
                                             % (path, lineno, d))
                    if len(set(dofs)) != len(dofs):
                        raise ParseError("%s:%d: repeated dof" % (path, lineno))
                    cur["dof"] = dofs
    if root_order is None:
        raise ParseError("%s: no ':root' 'order' line" % path)
    if not bones:
        raise ParseError("%s: no bones in :bonedata" % path)
    names = [n for n, _ in bones]
    if "root" in names or len(set(names)) != len(names):
        raise ParseError("%s: duplicate bone names (or a bone called root)" % path)
    return Skeleton(root_order, bones)


# --------------------------------------------------------------------------
# AMC -> frames.  A frame is a flat list of channels:
#   [tx, ty, tz, root rx, root ry, root rz, then (rx, ry, rz) per dof bone in ASF order]
# --------------------------------------------------------------------------

def parse_amc(path, skel):
    lines = read_lines(path, "AMC")
    force3 = False
    slot = {}
    for i, (name, _d) in enumerate(skel.dof_bones):
        slot[name] = 6 + 3 * i
    width = 6 + 3 * len(skel.dof_bones)
    frames = []
    numbers = []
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
            cur = [0.0] * width
            frames.append(cur)
            numbers.append(int(tok[0]))
            continue
        if cur is None:
            raise ParseError("%s:%d: bone line before the first frame number" % (path, lineno))
        name = tok[0]
        try:
            vals = [float(v) for v in tok[1:]]
        except ValueError:
            raise ParseError("%s:%d: bad number in %r" % (path, lineno, line))
        for v in vals:
            if not math.isfinite(v):
                raise ParseError("%s:%d: non-finite value" % (path, lineno))
        if name == "root":
            if len(vals) != len(skel.root_order):
                raise ParseError("%s:%d: root has %d values, order line has %d"
                                 % (path, lineno, len(vals), len(skel.root_order)))
            for ch, v in zip(skel.root_order, vals):
                cur[ROOT_CHANNELS.index(ch)] = v
            continue
        if name not in skel.dof_of:
            raise ParseError("%s:%d: bone %r not in the ASF" % (path, lineno, name))
        dofs = skel.dof_of[name]
        if not dofs:
            raise ParseError("%s:%d: bone %r has no dofs in the ASF" % (path, lineno, name))
        order = Skeleton.amc_order(dofs) if force3 else list(dofs)
        if len(vals) != len(order):
            raise ParseError("%s:%d: bone %r has %d values, expected %d (%s)%s"
                             % (path, lineno, name, len(vals), len(order), " ".join(order),
                                " under :FORCE-ALL-JOINTS-BE-3DOF" if force3 else ""))
        base = slot[name]
        for ax, v in zip(order, vals):
            cur[base + AXES.index(ax)] = v
    if not frames:
        raise ParseError("%s: no frames" % path)
    if numbers != list(range(1, len(frames) + 1)):
        sys.stderr.write("warning: %s: frame numbers are not 1..%d in order\n"
                         % (path, len(frames)))
    return frames


def write_amc(path, skel, frames):
    out = [":FULLY-SPECIFIED", ":DEGREES", ":FORCE-ALL-JOINTS-BE-3DOF"]
    r = repr
    for fi, fr in enumerate(frames):
        out.append(str(fi + 1))
        # root values in the ASF order line's sequence (TX TY TZ RX RY RZ in CMU files)
        out.append("root " + " ".join(r(fr[ROOT_CHANNELS.index(ch)]) for ch in skel.root_order))
        for i, (name, dofs) in enumerate(skel.dof_bones):
            base = 6 + 3 * i
            out.append(name + " " + " ".join(r(fr[base + AXES.index(a)])
                                             for a in Skeleton.amc_order(dofs)))
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


# --------------------------------------------------------------------------
# Quaternions (w, x, y, z), Hamilton product, v' = q v q*
# --------------------------------------------------------------------------

def qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def qdot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]


def qneg(a):
    return (-a[0], -a[1], -a[2], -a[3])


def qnorm(a):
    return math.sqrt(qdot(a, a))


def qnormalize(a):
    n = qnorm(a)
    if n == 0.0:
        raise ArithmeticError("zero quaternion")
    return (a[0] / n, a[1] / n, a[2] / n, a[3] / n)


def euler_to_quat(rx, ry, rz):
    """Degrees -> unit quaternion of M = Rz(rz) Ry(ry) Rx(rx)."""
    hx = math.radians(rx) * 0.5
    hy = math.radians(ry) * 0.5
    hz = math.radians(rz) * 0.5
    qx = (math.cos(hx), math.sin(hx), 0.0, 0.0)
    qy = (math.cos(hy), 0.0, math.sin(hy), 0.0)
    qz = (math.cos(hz), 0.0, 0.0, math.sin(hz))
    return qmul(qz, qmul(qy, qx))


def quat_to_matrix(q):
    w, x, y, z = qnormalize(q)
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))


def matrix_to_euler(R):
    """MOCAP.md formula, M = Rz Ry Rx, 0-based (row, col); returns degrees."""
    cy = math.sqrt(R[0][0] * R[0][0] + R[1][0] * R[1][0])
    if cy > 16.0 * EPS:
        rx = math.atan2(R[2][1], R[2][2])
        ry = math.atan2(-R[2][0], cy)
        rz = math.atan2(R[1][0], R[0][0])
    else:
        rx = math.atan2(-R[1][2], R[1][1])
        ry = math.atan2(-R[2][0], cy)
        rz = 0.0
    return [math.degrees(rx), math.degrees(ry), math.degrees(rz)]


def quat_to_euler(q):
    return matrix_to_euler(quat_to_matrix(q))


def slerp(q1, q2, u):
    """Shorter-arc slerp; u may lie outside [0, 1] (b_n uses u = -1/3)."""
    if qdot(q1, q2) < 0.0:
        q2 = qneg(q2)
    d = math.sqrt(sum((a - b) ** 2 for a, b in zip(q1, q2)))
    s = math.sqrt(sum((a + b) ** 2 for a, b in zip(q1, q2)))
    theta = 2.0 * math.atan2(d, s)  # robust 4D angle, cos(theta) = q1.q2, in [0, pi/2]
    if theta < NLERP_THETA:
        w1, w2 = 1.0 - u, u
    else:
        st = math.sin(theta)
        w1 = math.sin((1.0 - u) * theta) / st
        w2 = math.sin(u * theta) / st
    return qnormalize(tuple(w1 * a + w2 * b for a, b in zip(q1, q2)))


def double(p, q):
    """Double(p, q) = 2 (p.q) q - p  (reflection of p through q)."""
    k = 2.0 * qdot(p, q)
    return tuple(k * b - a for a, b in zip(p, q))


def bisect(p, q):
    """(p + q')/|p + q'| with q' = +-q chosen so that p.q' >= 0."""
    if qdot(p, q) < 0.0:
        q = qneg(q)
    return qnormalize(tuple(a + b for a, b in zip(p, q)))


# --------------------------------------------------------------------------
# Scalar Bezier (Euler channels, root translation)
# --------------------------------------------------------------------------

def bezier_controls_scalar(p):
    """Control points (a_n, b_n) for keys p_0..p_m per MOCAP.md.  a[m] and b[0] unused.

    MOCAP.md's uniform rule is keyed_controls_scalar with every interval 1:
    there sigma+-_n = 1 and the end ratios are 1, so R_0 = 2 p_1 - p_2 and
    R_m = 2 p_{m-1} - p_{m-2}, and every number is the same bit for bit."""
    return keyed_controls_scalar(p, [1] * (len(p) - 1))


def de_casteljau_scalar(p0, p1, p2, p3, t):
    q0 = p0 + (p1 - p0) * t
    q1 = p1 + (p2 - p1) * t
    q2 = p2 + (p3 - p2) * t
    r0 = q0 + (q1 - q0) * t
    r1 = q1 + (q2 - q1) * t
    return r0 + (r1 - r0) * t


def lerp(a, b, t):
    return a + (b - a) * t


# --------------------------------------------------------------------------
# Quaternion Bezier controls (Shoemake)
# --------------------------------------------------------------------------

def bezier_controls_quat(q):
    """Bezier SLERP control points for sign-consistent keys q_0..q_m on
    uniform keys: keyed_controls_quat with every interval 1 (sigma+-_n = 1,
    the end ratios 1 so R is the Double itself; the same numbers bit for bit)."""
    return keyed_controls_quat(q, [1] * (len(q) - 1))


def de_casteljau_quat(p0, p1, p2, p3, t):
    q0 = slerp(p0, p1, t)
    q1 = slerp(p1, p2, t)
    q2 = slerp(p2, p3, t)
    r0 = slerp(q0, q1, t)
    r1 = slerp(q1, q2, t)
    return slerp(r0, r1, t)


# --------------------------------------------------------------------------
# SQUAD (scheme 5)
# --------------------------------------------------------------------------

# How many plain slerps met a (near-)antipodal pair, where the arc is undefined.
ANTIPODAL_SLERPS = [0]


def qconj(a):
    """Conjugate = inverse of a unit quaternion."""
    return (a[0], -a[1], -a[2], -a[3])


def qlog(q):
    """log(w, v) = v/|v| . atan2(|v|, w), 0 when |v| = 0 (a pure 3-vector)."""
    w, x, y, z = q
    n = math.hypot(x, y, z)
    if n == 0.0:
        return (0.0, 0.0, 0.0)
    k = math.atan2(n, w) / n
    return (k * x, k * y, k * z)


def qexp(u):
    """exp(u) = (cos|u|, u/|u| . sin|u|), (1, 0, 0, 0) when |u| = 0."""
    n = math.hypot(u[0], u[1], u[2])
    if n == 0.0:
        return (1.0, 0.0, 0.0, 0.0)
    k = math.sin(n) / n
    return (math.cos(n), k * u[0], k * u[1], k * u[2])


def slerp_plain(q1, q2, u):
    """Slerp WITHOUT the sign flip: the arc from q1 to q2 itself, 4D angle in [0, pi].

    Near 0 it falls back to normalized lerp like slerp().  Within NLERP_THETA of
    pi (q2 ~ -q1) every great circle through q1 and q2 has the same length, so
    the arc is undefined; there it takes, deterministically, the circle through
    q1 and p = (-x, w, -z, y) (p.q1 = 0) and counts the event in
    ANTIPODAL_SLERPS.  SQUAD on sign-consistent keys keeps its outer slerp
    within pi/2 and its others within pi, so this is a guard, not a rule."""
    d = math.sqrt(sum((a - b) ** 2 for a, b in zip(q1, q2)))
    s = math.sqrt(sum((a + b) ** 2 for a, b in zip(q1, q2)))
    theta = 2.0 * math.atan2(d, s)  # cos(theta) = q1.q2, theta in [0, pi]
    if theta < NLERP_THETA:
        w1, w2 = 1.0 - u, u
    elif math.pi - theta < NLERP_THETA:
        ANTIPODAL_SLERPS[0] += 1
        w, x, y, z = q1
        perp = (-x, w, -z, y)
        c, sn = math.cos(u * math.pi), math.sin(u * math.pi)
        return qnormalize(tuple(c * a + sn * b for a, b in zip(q1, perp)))
    else:
        st = math.sin(theta)
        w1 = math.sin((1.0 - u) * theta) / st
        w2 = math.sin(u * theta) / st
    return qnormalize(tuple(w1 * a + w2 * b for a, b in zip(q1, q2)))


def squad_controls(q):
    """Inner points s_0..s_m of sign-consistent keys q_0..q_m (MOCAP.md scheme 5)."""
    m = len(q) - 1
    s = [None] * (m + 1)
    s[0] = q[0]
    s[m] = q[m]
    for n in range(1, m):
        inv = qconj(q[n])
        l1 = qlog(qmul(inv, q[n + 1]))
        l2 = qlog(qmul(inv, q[n - 1]))
        e = qexp(tuple(-(a + b) / 4.0 for a, b in zip(l1, l2)))
        s[n] = qnormalize(qmul(q[n], e))
    return s


def squad_eval(qa, qb, sa, sb, t):
    """Squad(q_n, q_{n+1}, s_n, s_{n+1}; t), all three slerps plain."""
    return slerp_plain(slerp_plain(qa, qb, t), slerp_plain(sa, sb, t), 2.0 * t * (1.0 - t))


# --------------------------------------------------------------------------
# Explicit (non-uniform) keyframes: interval-aware control points
#
# h_n = k_{n+1} - k_n (frames), m = last key index, keys p_0..p_m per channel,
# q_0..q_m per bone.  For an interior key 0 < n < m:
#     sigma+_n = 2 h_n / (h_{n-1} + h_n),   sigma-_n = 2 h_{n-1} / (h_{n-1} + h_n)
# (both 1 on uniform keys).  For the end keys of the Bezier schemes the ratios
#     r_0 = min(h_0/h_1, 1),   r_m = min(h_{m-1}/h_{m-2}, 1)
# are capped at 1 (1 on uniform keys), so a long end interval next to a short
# one does not extrapolate far past the keys; SQUAD's ends are s_0 = q_0, s_m = q_m.
# --------------------------------------------------------------------------

def keyed_controls_scalar(p, h):
    """Bezier Euler control points (a_n, b_n) for keys p_0..p_m with intervals
    h_0..h_{m-1}.  a[m] and b[0] unused.

    interior: abar_n = ((2 p_n - p_{n-1}) + p_{n+1}) / 2,
              a_n = p_n + (abar_n - p_n) sigma+_n / 3,
              b_n = p_n - (abar_n - p_n) sigma-_n / 3
              (= p_n +- v_n h / 3 with v_n = (p_{n+1} - p_{n-1}) / (h_{n-1} + h_n));
    ends (m >= 2): with the end ratios capped at 1,
                       r_0 = min(h_0/h_1, 1),  r_m = min(h_{m-1}/h_{m-2}, 1),
                   R_0 = p_1 + (p_1 - p_2) r_0,  a_0 = p_0 + (R_0 - p_0)/3,
                   R_m = p_{m-1} + (p_{m-1} - p_{m-2}) r_m,
                   b_m = p_m + (R_m - p_m)/3
                   (the cap: a long end interval next to a short one must not
                   extrapolate the short interval's slope far past the keys);
    two keys: the straight line (a_0 at 1/3, b_1 at 2/3).
    When an end ratio is 1 (h_0 >= h_1, resp. h_{m-1} >= h_{m-2}), R is
    MOCAP.md's 2 p_1 - p_2 (resp. 2 p_{m-1} - p_{m-2}) itself, so uniform keys
    give the uniform numbers."""
    m = len(p) - 1
    a = [None] * (m + 1)
    b = [None] * (m + 1)
    if m == 1:
        a[0] = p[0] + (p[1] - p[0]) / 3.0
        b[1] = p[0] + 2.0 * (p[1] - p[0]) / 3.0
        return a, b
    for n in range(1, m):
        hsum = float(h[n - 1] + h[n])
        sig_p = 2.0 * h[n] / hsum
        sig_m = 2.0 * h[n - 1] / hsum
        abar = ((2.0 * p[n] - p[n - 1]) + p[n + 1]) / 2.0
        a[n] = p[n] + (abar - p[n]) * sig_p / 3.0
        b[n] = p[n] - (abar - p[n]) * sig_m / 3.0
    if h[0] >= h[1]:                       # r_0 = min(h_0/h_1, 1) = 1
        r0 = 2.0 * p[1] - p[2]
    else:
        r0 = p[1] + (p[1] - p[2]) * (h[0] / float(h[1]))
    a[0] = p[0] + (r0 - p[0]) / 3.0
    if h[m - 1] >= h[m - 2]:               # r_m = min(h_{m-1}/h_{m-2}, 1) = 1
        rm = 2.0 * p[m - 1] - p[m - 2]
    else:
        rm = p[m - 1] + (p[m - 1] - p[m - 2]) * (h[m - 1] / float(h[m - 2]))
    b[m] = p[m] + (rm - p[m]) / 3.0
    return a, b


def keyed_controls_quat(q, h):
    """Bezier SLERP control points for sign-consistent keys q_0..q_m.

    interior: abar_n = Bisect(Double(q_{n-1}, q_n), q_{n+1}),
              a_n = Slerp(q_n, abar_n, sigma+_n/3),  b_n = Slerp(q_n, abar_n, -sigma-_n/3);
    ends (m >= 2): with r_0 = min(h_0/h_1, 1), r_m = min(h_{m-1}/h_{m-2}, 1)
                   (the end ratios capped at 1, as for Bezier Euler),
                   R_0 = Slerp(q_1, Double(q_2, q_1), r_0), a_0 = Slerp(q_0, R_0, 1/3),
                   R_m = Slerp(q_{m-1}, Double(q_{m-2}, q_{m-1}), r_m),
                   b_m = Slerp(q_m, R_m, 1/3);
                   R is the Double itself when the (capped) ratio is 1;
    two keys: controls at 1/3 and 2/3 of the arc (the curve is the slerp).
    All slerps are the shorter-arc slerp(); a u outside [0, 1] extrapolates
    along the same great circle."""
    m = len(q) - 1
    a = [None] * (m + 1)
    b = [None] * (m + 1)
    if m == 1:
        # Not spelled out for quaternions in MOCAP.md; the analogue of the Euler
        # straight-line rule: controls at 1/3 and 2/3 of the arc (curve == slerp).
        a[0] = slerp(q[0], q[1], 1.0 / 3.0)
        b[1] = slerp(q[0], q[1], 2.0 / 3.0)
        return a, b
    for n in range(1, m):
        hsum = float(h[n - 1] + h[n])
        sig_p = 2.0 * h[n] / hsum
        sig_m = 2.0 * h[n - 1] / hsum
        abar = bisect(double(q[n - 1], q[n]), q[n + 1])
        a[n] = slerp(q[n], abar, sig_p / 3.0)
        b[n] = slerp(q[n], abar, -sig_m / 3.0)
    d0 = double(q[2], q[1])
    # r_0 = min(h_0/h_1, 1), r_m = min(h_{m-1}/h_{m-2}, 1); ratio 1 -> the Double.
    r0 = d0 if h[0] >= h[1] else slerp(q[1], d0, h[0] / float(h[1]))
    a[0] = slerp(q[0], r0, 1.0 / 3.0)
    dm = double(q[m - 2], q[m - 1])
    rm = dm if h[m - 1] >= h[m - 2] else slerp(q[m - 1], dm, h[m - 1] / float(h[m - 2]))
    b[m] = slerp(q[m], rm, 1.0 / 3.0)
    return a, b


def keyed_squad_controls(q, h):
    """SQUAD inner points for sign-consistent keys q_0..q_m: s_0 = q_0, s_m = q_m,
    for 0 < n < m, with L+ = log(q_n^-1 q_{n+1}), L- = log(q_n^-1 q_{n-1}):
        s_n = q_n . exp(-(h_{n-1} L+ + h_n L-) / (2 (h_{n-1} + h_n))),
    computed as -(w+ L+ + w- L-)/2 with w+ = h_{n-1}/(h_{n-1}+h_n),
    w- = h_n/(h_{n-1}+h_n) (the same number; on uniform keys w+- = 1/2 exactly,
    which gives MOCAP.md's -(L+ + L-)/4 bit for bit)."""
    m = len(q) - 1
    s = [None] * (m + 1)
    s[0] = q[0]
    s[m] = q[m]
    for n in range(1, m):
        hsum = float(h[n - 1] + h[n])
        w_p = h[n - 1] / hsum
        w_m = h[n] / hsum
        inv = qconj(q[n])
        l_p = qlog(qmul(inv, q[n + 1]))
        l_m = qlog(qmul(inv, q[n - 1]))
        e = qexp(tuple(-(w_p * x + w_m * y) / 2.0 for x, y in zip(l_p, l_m)))
        s[n] = qnormalize(qmul(q[n], e))
    return s


class KeyedCurves:
    """The curves of one scheme through explicit keys, evaluable at any t.

    channel(c, n, t): value of Euler channel c (root translation, and every
    angle under rep 'e') on segment n at t; quat(base, n, t): the quaternion of
    the bone whose angles sit at frame[base:base+3] (rep 'q' only)."""

    def __init__(self, frames, n_bones, kind, rep, keys):
        if kind == "s" and rep != "q":
            raise ValueError("SQUAD is a quaternion scheme (rep must be 'q')")
        self.kind = kind
        self.keys = list(keys)
        self.h = [self.keys[n + 1] - self.keys[n] for n in range(len(self.keys) - 1)]
        width = len(frames[0])
        if rep == "e":
            self.euler_channels = list(range(width))   # root translation included
            self.quat_bones = []
        else:
            self.euler_channels = [0, 1, 2]            # root translation only
            self.quat_bones = [3 + 3 * i for i in range(n_bones + 1)]
        # SQUAD's and Bezier SLERP's root translation: Bezier Euler (scheme 2).
        self.ekind = "b" if kind == "s" else kind
        self.ep = {}
        self.ectl = {}
        for c in self.euler_channels:
            p = [frames[k][c] for k in self.keys]
            self.ep[c] = p
            if self.ekind == "b":
                self.ectl[c] = keyed_controls_scalar(p, self.h)
        self.qk = {}
        self.qctl = {}
        m = len(self.keys) - 1
        for base in self.quat_bones:
            q = [euler_to_quat(*frames[k][base:base + 3]) for k in self.keys]
            if kind in ("b", "s"):
                for n in range(m):          # sign-consistent keys (schemes 4, 5)
                    if qdot(q[n], q[n + 1]) < 0.0:
                        q[n + 1] = qneg(q[n + 1])
                if kind == "b":
                    self.qctl[base] = keyed_controls_quat(q, self.h)
                else:
                    self.qctl[base] = keyed_squad_controls(q, self.h)
            self.qk[base] = q

    def channel(self, c, n, t):
        p = self.ep[c]
        if self.ekind == "l":
            return lerp(p[n], p[n + 1], t)
        a, b = self.ectl[c]
        return de_casteljau_scalar(p[n], a[n], b[n + 1], p[n + 1], t)

    def quat(self, base, n, t):
        q = self.qk[base]
        if self.kind == "l":
            return slerp(q[n], q[n + 1], t)
        if self.kind == "s":
            s = self.qctl[base]
            return squad_eval(q[n], q[n + 1], s[n], s[n + 1], t)
        a, b = self.qctl[base]
        return de_casteljau_quat(q[n], a[n], b[n + 1], q[n + 1], t)


def interpolate_keys(frames, n_bones, kind, rep, keys):
    """Like interpolate() but through explicit keys (0-based, strictly increasing,
    within the motion).  Frames before keys[0] and after keys[-1] and the keys
    themselves are copied verbatim; a single key copies everything."""
    out = [list(f) for f in frames]
    keys = list(keys)
    if len(keys) < 2:
        return out
    cur = KeyedCurves(frames, n_bones, kind, rep, keys)
    for n in range(len(keys) - 1):
        k0, k1 = keys[n], keys[n + 1]
        hn = float(k1 - k0)
        for f in range(k0 + 1, k1):
            t = (f - k0) / hn
            row = out[f]
            for c in cur.euler_channels:
                row[c] = cur.channel(c, n, t)
            for base in cur.quat_bones:
                row[base:base + 3] = quat_to_euler(cur.quat(base, n, t))
    return out


def parse_keyframes(text):
    """'K0,K1,...' -> list of ints, strictly increasing, >= 0.  Raises ValueError."""
    parts = text.split(",")
    keys = []
    for part in parts:
        s = part.strip()
        if not s or not (s.isdigit() and s.isascii()):
            raise ValueError("keyframe %r is not a non-negative integer" % part)
        keys.append(int(s))
    for i in range(len(keys) - 1):
        if keys[i + 1] <= keys[i]:
            raise ValueError("keyframes must be strictly increasing (%d then %d)"
                             % (keys[i], keys[i + 1]))
    return keys


# --------------------------------------------------------------------------
# Driver
# --------------------------------------------------------------------------

def interpolate(frames, n_bones, kind, rep, N):
    """kind: 'l' linear, 'b' Bezier, 's' SQUAD (only with rep 'q');
    rep: 'e' Euler, 'q' quaternion."""
    if kind == "s" and rep != "q":
        raise ValueError("SQUAD is a quaternion scheme (rep must be 'q')")
    L = len(frames)
    out = [list(f) for f in frames]  # keys and trailing frames copied verbatim
    if N <= 0:
        return out
    step = N + 1
    keys = list(range(0, L, step))
    if len(keys) < 2:
        return out
    width = len(frames[0])
    m = len(keys) - 1
    ts = [j / float(step) for j in range(1, step)]

    if rep == "e":
        euler_channels = range(width)        # every channel, root translation included
        quat_bones = []
    else:
        euler_channels = range(3)            # root translation only
        quat_bones = [3 + 3 * i for i in range(n_bones + 1)]  # root rot at 3, bones at 6, 9, ...

    # --- per-channel (Euler / root translation) ---
    # SQUAD's root translation is Bezier Euler (scheme 2).
    ekind = "b" if kind == "s" else kind
    for c in euler_channels:
        p = [frames[k][c] for k in keys]
        if ekind == "b":
            a, b = bezier_controls_scalar(p)
        for s in range(m):
            k0 = keys[s]
            for j, t in enumerate(ts, 1):
                if ekind == "l":
                    v = lerp(p[s], p[s + 1], t)
                else:
                    v = de_casteljau_scalar(p[s], a[s], b[s + 1], p[s + 1], t)
                out[k0 + j][c] = v

    # --- per-bone quaternions ---
    for base in quat_bones:
        q = [euler_to_quat(*frames[k][base:base + 3]) for k in keys]
        if kind in ("b", "s"):
            # sign-consistent keys first (MOCAP.md schemes 4 and 5)
            for n in range(m):
                if qdot(q[n], q[n + 1]) < 0.0:
                    q[n + 1] = qneg(q[n + 1])
            if kind == "b":
                a, b = bezier_controls_quat(q)
            else:
                sq = squad_controls(q)
        for s in range(m):
            k0 = keys[s]
            for j, t in enumerate(ts, 1):
                if kind == "l":
                    r = slerp(q[s], q[s + 1], t)
                elif kind == "s":
                    r = squad_eval(q[s], q[s + 1], sq[s], sq[s + 1], t)
                else:
                    r = de_casteljau_quat(q[s], a[s], b[s + 1], q[s + 1], t)
                out[k0 + j][base:base + 3] = quat_to_euler(r)
    return out


def usage(prog):
    sys.stderr.write("usage: %s <skeleton.asf> <motion.amc> <l|b> <e|q> <N> <out.amc>\n"
                     "       %s <skeleton.asf> <motion.amc> <scheme-name> <N> <out.amc>\n"
                     "       %s <skeleton.asf> <motion.amc> <scheme-name> --keyframes K0,K1,...,Km"
                     " <out.amc>\n"
                     "       scheme-name: %s\n" % (prog, prog, prog, ", ".join(SCHEMES)))


def scheme_codes(scheme):
    """(kind, rep) of a scheme's name; None, said on stderr, for an unknown name."""
    if scheme not in SCHEMES:
        sys.stderr.write("error: unknown scheme %r (one of %s)\n"
                         % (scheme, ", ".join(SCHEMES)))
        return None
    return SCHEMES[scheme]


def main(argv):
    keys = None
    if len(argv) == 7 and argv[4] == "--keyframes":
        asf, amc, scheme, _flag, k_str, out_path = argv[1:]
        codes = scheme_codes(scheme)
        if codes is None:
            return 2
        kind, rep = codes
        try:
            keys = parse_keyframes(k_str)
        except ValueError as e:
            sys.stderr.write("error: --keyframes: %s\n" % e)
            return 2
        n_str = "0"
    elif len(argv) == 7:
        asf, amc, kind, rep, n_str, out_path = argv[1:]
        if kind not in ("l", "b") or rep not in ("e", "q"):
            sys.stderr.write("error: interpolation type must be l|b and representation e|q\n")
            return 2
    elif len(argv) == 6:
        asf, amc, scheme, n_str, out_path = argv[1:]
        codes = scheme_codes(scheme)
        if codes is None:
            return 2
        kind, rep = codes
    else:
        usage(argv[0])
        return 2
    try:
        N = int(n_str)
    except ValueError:
        N = -1
    if N < 0:
        sys.stderr.write("error: N must be a non-negative integer, got %r\n" % n_str)
        return 2
    try:
        skel = parse_asf(asf)
        frames = parse_amc(amc, skel)
    except ParseError as e:
        sys.stderr.write("error: %s\n" % e)
        return 1
    if keys is None:
        result = interpolate(frames, len(skel.dof_bones), kind, rep, N)
    else:
        if keys[-1] > len(frames) - 1:
            sys.stderr.write("error: --keyframes: keyframe %d is outside the motion "
                             "(frames 0..%d)\n" % (keys[-1], len(frames) - 1))
            return 2
        result = interpolate_keys(frames, len(skel.dof_bones), kind, rep, keys)
    if ANTIPODAL_SLERPS[0]:
        sys.stderr.write("warning: %d plain slerp(s) met a near-antipodal pair; "
                         "the arc there is arbitrary\n" % ANTIPODAL_SLERPS[0])
    for fi, fr in enumerate(result):
        for v in fr:
            if not math.isfinite(v):
                sys.stderr.write("error: non-finite value produced at frame %d\n" % fi)
                return 3
    try:
        write_amc(out_path, skel, result)
    except OSError as e:
        sys.stderr.write("error: cannot write %s: %s\n" % (out_path, e))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
