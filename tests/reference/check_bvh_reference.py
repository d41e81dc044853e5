#!/usr/bin/env python3
"""Self-check of bvh_reference.py and make_bvh_variants.py.

Usage: check_bvh_reference.py [--keep DIR] [--frames F]

Builds its inputs itself: two hand-written BVH hierarchies (mixed rotation
orders, 1- and 2-axis joints, position channels on non-root joints, a joint
with no channels, an End Site on an inner joint, names with ':' and spaces,
angles far outside (-180, 180], a frame at gimbal lock), and, when numpy is
there, the CMU dance (data/131-dance.asf.gz, data/131_04-dance.amc.gz, first
F frames, default 400) exported to BVH by MOCAP.md's "BVH export" rule with
asf_fk.py's ASF/AMC reader.  Then checks:
  1. the dance BVH's joint positions against asf_fk.py's ASF forward
     kinematics (bone ends), 1e-9 cm;
  2. every make_bvh_variants.py variant gives the original's positions within
     1e-9 cm (all through the command lines);
  3. bvhio (tests/reference/bvh_positions.py) agrees with the positions on
     the original and four variants within 1e-4 (skipped, with a note, when
     bvhio is missing);
  4. schemes: keys and copied frames reproduced exactly (all schemes, --n and
     --keyframes), N=0 reproduces the input, a channel linear in time and a
     rotation at constant angular velocity reproduced (uniform keys: every
     segment; uneven keys: interior segments), Bezier schemes C1 at interior
     keys (finite differences of the curves), recovered Euler channels give
     the "rotations";
  5. the conjugation property (MOCAP.md): on the dance export, slerp,
     bezier-slerp and squad give reference_interp.py + asf_fk.py's ASF/AMC
     positions (1e-6 cm);
  6. malformed inputs exit 2 naming the line.
Prints one line per check and the worst numbers; exits 1 on any failure.
"""

import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import bvh_reference as B  # noqa: E402
import reference_interp as RI  # noqa: E402

REF = os.path.join(HERE, "bvh_reference.py")
VAR = os.path.join(HERE, "make_bvh_variants.py")
BVHIO = os.path.join(HERE, "bvh_positions.py")
SCHEMES = B.SCHEMES
FAILURES = []


def report(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        FAILURES.append(what)


def run_json(args):
    r = subprocess.run([sys.executable] + args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (" ".join(args), r.returncode, r.stderr))
    return json.loads(r.stdout)


def maxdiff_pts(a, b):
    if len(a) != len(b):
        return math.inf
    w = 0.0
    for fa, fb in zip(a, b):
        if len(fa) != len(fb):
            return math.inf
        for pa, pb in zip(fa, fb):
            for x, y in zip(pa, pb):
                w = max(w, abs(x - y))
    return w


# --------------------------------------------------------------------------
# inputs
# --------------------------------------------------------------------------

HAND_HIERARCHY = """HIERARCHY
ROOT mixamorig:Hips
{
\tOFFSET 1.5 90.0 -2.0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT mixamorig:Spine
\t{
\t\tOFFSET 0.0 10.0 0.5
\t\tCHANNELS 3 Xrotation Yrotation Zrotation
\t\tJOINT Left Arm
\t\t{
\t\t\tOFFSET 15.0 20.0 0.0
\t\t\tCHANNELS 5 Xposition Yrotation Zrotation Xrotation Yposition
\t\t\tJOINT lower:arm
\t\t\t{
\t\t\t\tOFFSET 25.0 0.0 0.0
\t\t\t\tCHANNELS 1 Zrotation
\t\t\t\tEnd Site
\t\t\t\t{
\t\t\t\t\tOFFSET 20.0 0.0 1.0
\t\t\t\t}
\t\t\t}
\t\t}
\t\tJOINT neck
\t\t{
\t\t\tOFFSET 0.0 25.0 0.0
\t\t\tCHANNELS 2 Yrotation Xrotation
\t\t\tEnd Site
\t\t\t{
\t\t\t\tOFFSET 0.0 3.0 0.0
\t\t\t}
\t\t\tJOINT head
\t\t\t{
\t\t\t\tOFFSET 0.0 8.0 2.0
\t\t\t\tEnd Site
\t\t\t\t{
\t\t\t\t\tOFFSET 0.0 12.0 0.0
\t\t\t\t}
\t\t\t}
\t\t}
\t}
\tJOINT RightUpLeg
\t{
\t\tOFFSET -9.0 -5.0 0.0
\t\tCHANNELS 3 Yrotation Zrotation Xrotation
\t\tJOINT RightLeg
\t\t{
\t\t\tOFFSET 0.0 -42.0 0.0
\t\t\tCHANNELS 4 Zposition Zrotation Xrotation Yrotation
\t\t\tEnd Site
\t\t\t{
\t\t\t\tOFFSET 0.0 -40.0 3.0
\t\t\t}
\t\t}
\t}
}
"""


def hand_frames(F):
    """Smooth, large, multi-turn motion for HAND_HIERARCHY (24 channels)."""
    rows = []
    for f in range(F):
        s = f / 10.0
        row = [3 * math.sin(s), 90 + 2 * math.cos(0.7 * s), 5 * s,          # root pos
               40 * s + 200, 30 * math.sin(s), 370 * math.cos(0.3 * s),     # root Z X Y
               20 * math.sin(1.3 * s), -700 + 15 * s, 10 * math.cos(s),     # spine X Y Z
               15 + math.sin(s), 80 * math.sin(0.5 * s), 95 * math.cos(s), 400 - 60 * s,
               20 + 2 * math.cos(s),                                         # Left Arm
               -987 + 50 * math.sin(0.9 * s),                                # lower:arm Z
               35 * math.sin(s), -50 * math.cos(1.1 * s),                    # neck Y X
               10 * math.sin(0.4 * s), 45 * math.cos(s), -20 * s,            # RightUpLeg Y Z X
               0.5 * math.sin(s), 60 * math.sin(0.8 * s), 1251 * math.cos(0.05 * s),
               5 * math.sin(s)]                                              # RightLeg
        if f == 3:
            row[4] = 90.0          # root gimbal lock (Zrotation Xrotation Yrotation)
            row[7] = -90.0         # spine gimbal lock
        rows.append(row)
    return rows


def bvh_text(hierarchy, rows, frame_time=1.0 / 120.0):
    lines = [hierarchy.rstrip("\n"), "MOTION", "Frames: %d" % len(rows),
             "Frame Time:\t%r" % frame_time]
    lines += [" ".join(repr(v) for v in r) for r in rows]
    return "\n".join(lines) + "\n"


LINEAR_HIERARCHY = """HIERARCHY
ROOT root
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT a
  {
    OFFSET 0 10 0
    CHANNELS 3 Yrotation Xrotation Zrotation
    JOINT b
    {
      OFFSET 0 20 0
      CHANNELS 2 Xposition Zrotation
      JOINT c
      {
        OFFSET 5 5 0
        CHANNELS 4 Xrotation Zposition Yrotation Zrotation
        End Site
        {
          OFFSET 0 7 0
        }
      }
    }
  }
}
"""


def rot_about(axis, deg):
    """Unit quaternion of a rotation by deg about a unit axis."""
    h = math.radians(deg) / 2.0
    s = math.sin(h)
    return (math.cos(h), axis[0] * s, axis[1] * s, axis[2] * s)


def linear_rows(F, angular):
    """Root translation, b's Xposition and c's Zposition linear in time.  With
    angular=True root, a and c rotate at constant angular velocity (a fixed
    base rotation times a rotation about a fixed axis at a constant rate),
    their channels recovered by decomposition; b's Zrotation is linear.  With
    angular=False every channel is linear in time."""
    motion = B.parse_bvh(bvh_text(LINEAR_HIERARCHY, [[0.0] * 15]))
    axes = [j.rot_axes for j in motion.joints]
    n = [(0.48, 0.6, 0.64), (0.0, 0.6, 0.8), (1 / math.sqrt(3),) * 3]
    base = [rot_about((0.0, 0.0, 1.0), 30), rot_about((1.0, 0.0, 0.0), -50),
            rot_about((0.6, 0.0, 0.8), 110)]
    rate = [3.0, -5.0, 7.0]   # degrees per frame: 15-frame segments stay under 180
    rows = []
    prev = None
    for f in range(F):
        lin = [1.5 * f + 2, -0.25 * f, 3.0 - 0.5 * f]
        if not angular:
            row = lin + [10 + 3 * f, -20 + 2.5 * f, 5 - 4 * f,
                         1 + 1.5 * f, 2 - 2 * f, 3 + 7 * f,
                         4 + 0.1 * f, -30 + 6 * f,
                         -1 + 0.2 * f, 2 - 3 * f, 50 + 5 * f, 7 - f]
            rows.append(row)
            continue
        angs = []
        for k, ji in enumerate((0, 1, 3)):
            q = RI.qmul(base[k], rot_about(n[k], rate[k] * f))
            ref = prev[k] if prev else [0.0, 0.0, 0.0]
            angs.append(B.matrix_to_angles(RI.quat_to_matrix(q), axes[ji], ref))
        prev = angs
        c = angs[2]
        row = lin + angs[0] + angs[1] + [4 + 0.1 * f, -30 + 6 * f] + [c[0], 2 - 3 * f, c[1], c[2]]
        rows.append(row)
    return rows


def dance_bvh(frames):
    """MOCAP.md "BVH export" of the dance's first `frames` frames, plus the ASF
    bone end points (cm) from asf_fk.py, or None without numpy."""
    try:
        import numpy as np  # noqa: F401
        import asf_fk
    except ImportError as e:
        print("note: no numpy (%s): the dance checks are skipped" % e)
        return None
    skel = asf_fk.parse_asf(os.path.join(ROOT, "data", "131-dance.asf.gz"))
    F, root, rot = asf_fk.parse_amc(os.path.join(ROOT, "data", "131_04-dance.amc.gz"), skel)
    F = min(F, frames)
    root, rot = root[:F], {k: v[:F] for k, v in rot.items()}
    end = asf_fk.forward_kinematics(skel, F, root, rot)
    scale = 2.54 / skel["unit_len"]
    bones = skel["bones"]
    children = {"root": []}
    for b in bones:
        children.setdefault(b.name, [])
    for b in bones:
        children[b.parent].append(b.name)
    by = skel["by_name"]

    def vec(name):
        b = by[name]
        return [float(x) * b.length * scale for x in b.direction]

    order = []
    lines = ["HIERARCHY"]

    def emit(name, depth):
        order.append(name)
        pad = "  " * depth
        if name == "root":
            lines.append("ROOT root")
            lines.append("{")
            lines.append("  OFFSET 0 0 0")
            lines.append("  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation")
        else:
            par = by[name].parent
            off = [0.0, 0.0, 0.0] if par == "root" else vec(par)
            lines.append(pad + "JOINT " + name)
            lines.append(pad + "{")
            lines.append(pad + "  OFFSET " + " ".join(repr(x) for x in off))
            lines.append(pad + "  CHANNELS 3 Zrotation Yrotation Xrotation")
            if not children[name]:
                lines.append(pad + "  End Site")
                lines.append(pad + "  {")
                lines.append(pad + "    OFFSET " + " ".join(repr(x) for x in vec(name)))
                lines.append(pad + "  }")
        for c in children[name]:
            emit(c, depth + 1)
        lines.append(pad + "}")

    emit("root", 0)

    def axisC(ax):
        return B.euler_matrix((2, 1, 0), (ax[2], ax[1], ax[0]))

    def T(M):
        return tuple(tuple(M[c][r] for c in range(3)) for r in range(3))

    Cs = {"root": axisC(skel["root_orient"])}
    for b in bones:
        Cs[b.name] = axisC(b.axis)
    rows = []
    prev = {}
    for f in range(F):
        row = [float(root[f, 0]) * scale, float(root[f, 1]) * scale, float(root[f, 2]) * scale]
        for name in order:
            if name == "root":
                rx, ry, rz = (float(x) for x in root[f, 3:6])
            else:
                rx, ry, rz = (float(x) for x in rot[name][f])
            M = B.euler_matrix((2, 1, 0), (rz, ry, rx))
            C = Cs[name]
            R = B.mat_mul(B.mat_mul(C, M), T(C))
            ref = prev.get(name, [rz, ry, rx])
            ang = B.matrix_to_angles(R, [2, 1, 0], ref)
            prev[name] = ang
            row += ang
        rows.append(row)
    lines += ["MOTION", "Frames: %d" % F, "Frame Time: %r" % (1.0 / 120.0)]
    lines += [" ".join(repr(v) for v in r) for r in rows]
    text = "\n".join(lines) + "\n"
    # expected points in our output order: each joint at its bone's start
    # (the parent's end, or the root point), each End Site at its bone's end
    expect_names = []
    expect = []
    for name in order:
        start = "root" if name == "root" else by[name].parent
        expect_names.append((name, start))
        if name != "root" and not children[name]:
            expect_names.append((name + "/end", name))
    for f in range(F):
        expect.append([[float(x) * scale for x in end[src][f]] for _, src in expect_names])
    return text, [n for n, _ in expect_names], expect, skel, root, rot


# --------------------------------------------------------------------------
# checks
# --------------------------------------------------------------------------

def check_variants(label, path, tmp, bvhio_ok):
    base = run_json([REF, "positions", path])
    vdir = os.path.join(tmp, label + "-variants")
    r = subprocess.run([sys.executable, VAR, path, vdir], capture_output=True, text=True)
    report(r.returncode == 0, "%s: make_bvh_variants.py ran (%s)" % (label, r.stderr.strip()))
    files = r.stdout.split()
    worst = 0.0
    for vf in files:
        got = run_json([REF, "positions", vf])
        if got["points"] != base["points"]:
            report(False, "%s: %s names differ" % (label, os.path.basename(vf)))
            continue
        worst = max(worst, maxdiff_pts(base["frames"], got["frames"]))
    report(len(files) == 9 and worst <= 1e-9,
           "%s: %d variants give the same positions, worst %.3g cm" % (label, len(files), worst))
    if not bvhio_ok:
        return
    # bvhio wants a CHANNELS line in every joint: CHANNELS 0 where there is none
    orig = os.path.join(tmp, label + "-channels0.bvh")
    m = B.read_bvh(path)
    for j in m.joints:
        j.channels = list(j.channels)
    with open(orig, "w") as fh:
        fh.write(B.format_bvh(m.joints, m.frames, m.frame_time))
    picks = [orig] + [os.path.join(vdir, n) for n in
                      ("order-XYZ.bvh", "mixed-orders.bvh", "positions-everywhere.bvh",
                       "crlf-tabs.bvh")]
    for p in picks:
        ours = run_json([REF, "positions", p])
        r = subprocess.run([sys.executable, BVHIO, p], capture_output=True, text=True)
        if r.returncode != 0:
            report(False, "%s: bvhio on %s: %s" % (label, os.path.basename(p), r.stderr[-300:]))
            continue
        lines = r.stdout.splitlines()
        names = lines[0].split()[1:]
        theirs = []
        for ln in lines[1:]:
            v = [float(x) for x in ln.split()]
            theirs.append([v[i:i + 3] for i in range(0, len(v), 3)])
        # bvhio_positions.py names an End Site only after a leaf joint
        m = B.read_bvh(p)
        keep = []
        for j in m.joints:
            keep.append(True)
            if j.end_site is not None:
                keep.append(not j.children)
        mine = [[pt for pt, k in zip(fr, keep) if k] for fr in ours["frames"]]
        d = maxdiff_pts(mine, theirs)
        report(d <= 1e-4, "%s: bvhio on %s: worst %.3g cm over %d points x %d frames"
               % (label, os.path.basename(p), d, len(names), len(theirs)))


def quat_close(a, b):
    return 1.0 - abs(RI.qdot(a, b))


def quat_angle(a, b):
    """Angle (rad) of the rotation between unit quaternions a and b (either sign)."""
    if RI.qdot(a, b) < 0.0:
        b = RI.qneg(b)
    d = math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))
    s = math.sqrt(sum((x + y) ** 2 for x, y in zip(a, b)))
    return 4.0 * math.atan2(d, s)


def check_schemes(label, path, tmp, keysets):
    motion = B.read_bvh(path)
    L = len(motion.frames)
    inq = [B.local_quats(motion, f) for f in motion.frames]
    for scheme in SCHEMES:
        for how in keysets:
            args = [REF, "interpolate", path, scheme] + how
            out = run_json(args)
            if how[0] == "--n":
                keys = B.uniform_keys(L, int(how[1]))
            else:
                keys = [int(k) for k in how[1].split(",")]
            copied = set(range(L)) if len(keys) < 2 else \
                set(keys) | set(range(keys[-1] + 1, L)) | set(range(0, keys[0]))
            ok = all(out["channels"][f] == motion.frames[f] for f in copied)
            okq = all(quat_close(out["rotations"][f][j], inq[f][j]) < 1e-15
                      for f in copied for j in range(len(motion.joints)))
            # recovered channels reproduce the rotations
            wq = 0.0
            for f in range(L):
                qs = B.local_quats(motion, out["channels"][f])
                for j, jt in enumerate(motion.joints):
                    if len(jt.rot_axes) != 2:
                        wq = max(wq, quat_angle(qs[j], out["rotations"][f][j]))
            okn = all(abs(sum(c * c for c in q) - 1.0) < 1e-14 and q[0] >= 0
                      for fr in out["rotations"] for q in fr)
            report(ok and okq and okn and wq < 1e-12,
                   "%s %s %s: keys/copied frames exact, unit rotations, channels give "
                   "rotations (worst %.2g rad)" % (label, scheme, " ".join(how), wq))
            if how == ["--n", "0"]:
                report(all(out["channels"][f] == motion.frames[f] for f in range(L)),
                       "%s %s --n 0 reproduces the input" % (label, scheme))


def check_linear(tmp):
    F = 41
    for angular in (False, True):
        p = os.path.join(tmp, "linear-%s.bvh" % ("angular" if angular else "channels"))
        with open(p, "w") as f:
            f.write(bvh_text(LINEAR_HIERARCHY, linear_rows(F, angular)))
        motion = B.read_bvh(p)
        inq = [B.local_quats(motion, fr) for fr in motion.frames]
        for scheme in SCHEMES:
            euler = scheme in ("linear-euler", "bezier-euler")
            if angular and euler:
                # only the numbers that are linear: translations and b's Zrotation
                chans = [0, 1, 2, 9, 10, 12]
            elif not angular and not euler:
                chans = [0, 1, 2, 9, 10, 12]        # translations + single-axis joint
            else:
                chans = list(range(len(motion.frames[0])))
            # MOCAP.md's end-key rules (a_0 from 2 p_1 - p_2) do not keep a line
            # straight, so the Bezier schemes are checked on interior segments.
            ends = scheme in ("linear-euler", "slerp")
            for how, interior in ((["--n", "4"], not ends), (["--n", "3"], not ends),
                                  (["--keyframes", "0,3,4,11,19,20,33,40"], True),
                                  (["--keyframes", "2,9,10,25,31,38"], True)):
                out = run_json([REF, "interpolate", p, scheme] + how)
                keys = (B.uniform_keys(F, int(how[1])) if how[0] == "--n"
                        else [int(k) for k in how[1].split(",")])
                segs = range(len(keys) - 1)
                if interior:
                    segs = range(1, len(keys) - 2)
                frames = [f for s in segs for f in range(keys[s] + 1, keys[s + 1])]
                wc = max(abs(out["channels"][f][c] - motion.frames[f][c])
                         for f in frames for c in chans)
                wr = 0.0
                if angular and not euler:
                    wr = max(quat_angle(out["rotations"][f][j], inq[f][j])
                             for f in frames for j in range(len(motion.joints)))
                wp = 0.0
                if angular != euler:                # the whole pose is reproduced
                    pin = B.positions(motion, 1.0)
                    wp = max(abs(a - b) for f in frames
                             for pa, pb in zip(out["positions"][f], pin[f])
                             for a, b in zip(pa, pb))
                report(wc < 1e-9 and wr < 1e-9 and wp < 1e-9,
                       "linear-%s %s %s: %s reproduced (channels %.2g, rot %.2g rad, pos %.2g cm)"
                       % ("angular" if angular else "channels", scheme, " ".join(how),
                          "interior segments" if interior else "all segments", wc, wr, wp))


def check_c1(path, tmp):
    motion = B.read_bvh(path)
    L = len(motion.frames)
    for scheme in ("bezier-euler", "bezier-slerp", "squad", "linear-euler", "slerp"):
        smooth = scheme not in ("linear-euler", "slerp")
        for keys, uniform in ((B.uniform_keys(L, 5), True),
                              ([0, 4, 6, 15, 17, 30, 31, 39], False)):
            keys = [k for k in keys if k < L]
            cur = B.Curves(motion, scheme, keys, uniform)
            d = 1e-6
            worst = 0.0
            scale = 1e-9
            for n in range(1, len(keys) - 1):
                hl, hr = keys[n] - keys[n - 1], keys[n + 1] - keys[n]
                for c in cur.num_channels:
                    p = cur.p[c][n]
                    left = (p - cur.number(c, n - 1, 1.0 - d)) / (d * hl)
                    right = (cur.number(c, n, d) - p) / (d * hr)
                    worst = max(worst, abs(left - right))
                    scale = max(scale, abs(left), abs(right))
                for j in cur.quat_joints:
                    q = cur.q[j][n]
                    ql = RI.qnormalize(cur.quat(j, n - 1, 1.0 - d))
                    qr = RI.qnormalize(cur.quat(j, n, d))
                    inv = RI.qconj(q)
                    wl = RI.qlog(RI.qmul(RI.qconj(ql), q))
                    wr = RI.qlog(RI.qmul(inv, qr))
                    if RI.qmul(RI.qconj(ql), q)[0] < 0:
                        wl = RI.qlog(RI.qneg(RI.qmul(RI.qconj(ql), q)))
                    if RI.qmul(inv, qr)[0] < 0:
                        wr = RI.qlog(RI.qneg(RI.qmul(inv, qr)))
                    # body angular velocities (rad per frame) on each side
                    vl = [2 * x / (d * hl) for x in wl]
                    vr = [2 * x / (d * hr) for x in wr]
                    worst = max(worst, max(abs(a - b) for a, b in zip(vl, vr)))
                    scale = max(scale, max(abs(a) for a in vl + vr))
            rel = worst / scale
            if smooth:
                report(rel < 1e-4, "C1 %s %s keys: worst slope jump %.2g of the largest slope"
                       % (scheme, "uniform" if uniform else "uneven", rel))
            else:
                report(rel > 1e-3, "C1 control: %s %s keys has slope jumps (%.2g), as expected"
                       % (scheme, "uniform" if uniform else "uneven", rel))


def check_conjugation(tmp, dance, path):
    text, names, expect, skel, root, rot = dance
    import asf_fk
    asf = os.path.join(ROOT, "data", "131-dance.asf.gz")
    amc = os.path.join(tmp, "dance-part.amc")
    F = len(expect)
    # truncated AMC with the same values (repr: exact)
    bones = skel["bones"]
    out = [":FULLY-SPECIFIED", ":DEGREES"]
    for f in range(F):
        out.append(str(f + 1))
        out.append("root " + " ".join(repr(float(x)) for x in root[f]))
        for b in bones:
            if b.dof:
                idx = {"rx": 0, "ry": 1, "rz": 2}
                out.append(b.name + " " + " ".join(repr(float(rot[b.name][f][idx[d]]))
                                                   for d in b.dof))
    with open(amc, "w") as fh:
        fh.write("\n".join(out) + "\n")
    sk = asf_fk.parse_asf(asf)
    scale = 2.54 / sk["unit_len"]

    def read_3dof(path):
        # reference_interp.py writes all three angles of a bone (its dofs, then
        # the others): read them all, since the BVH joint has three channels
        idx = {"rx": 0, "ry": 1, "rz": 2}
        order = {b.name: b.dof + [a for a in ("rx", "ry", "rz") if a not in b.dof]
                 for b in sk["bones"]}
        rt, rb = [], []
        with open(path) as fh:
            for line in fh:
                t = line.split()
                if not t or t[0].startswith(":"):
                    continue
                if len(t) == 1:
                    rt.append([0.0] * 6)
                    rb.append({b.name: [0.0, 0.0, 0.0] for b in sk["bones"]})
                elif t[0] == "root":
                    rt[-1] = [float(x) for x in t[1:7]]
                else:
                    for a, v in zip(order[t[0]], t[1:]):
                        rb[-1][t[0]][idx[a]] = float(v)
        import numpy as np
        return (len(rt), np.array(rt),
                {b.name: np.array([fr[b.name] for fr in rb]) for b in sk["bones"]})
    for scheme in ("slerp", "bezier-slerp", "squad"):
        for how in (["--n", "20"], ["--keyframes", "0,7,30,33,90,150,151,260,399"]):
            res = os.path.join(tmp, "ri-%s.amc" % scheme)
            args = [sys.executable, os.path.join(HERE, "reference_interp.py"), asf, amc, scheme]
            args += ([how[1]] if how[0] == "--n" else how) + [res]
            r = subprocess.run(args, capture_output=True, text=True)
            if r.returncode != 0:
                report(False, "reference_interp %s: %s" % (scheme, r.stderr))
                continue
            F2, root2, rot2 = read_3dof(res)
            end = asf_fk.forward_kinematics(sk, F2, root2, rot2)
            ours = run_json([REF, "interpolate", path, scheme] + how)
            srcs = [("root" if n == "root" else
                     (n[:-4] if n.endswith("/end") else sk["by_name"][n].parent))
                    for n in names]
            w = 0.0
            for f in range(F2):
                for pt, s in zip(ours["positions"][f], srcs):
                    w = max(w, max(abs(a - float(b) * scale) for a, b in zip(pt, end[s][f])))
            report(w < 1e-6, "conjugation %s %s: BVH vs ASF/AMC reference worst %.3g cm"
                   % (scheme, " ".join(how), w))


def check_decomposition():
    """matrix_to_angles gives back the triple it was made from when that triple
    is the reference (every order; gimbal lock included; 1 and 2 axes)."""
    import itertools
    import random
    rnd = random.Random(5)
    worst_r, worst_a = 0.0, 0.0
    for axes in list(itertools.permutations((0, 1, 2))) + [(0,), (2,), (1, 0), (2, 1)]:
        for trial in range(300):
            ang = [rnd.uniform(-900, 900) for _ in axes]
            if len(axes) == 3 and trial % 5 == 0:
                ang[1] = rnd.choice((90.0, -90.0, 270.0, -450.0))
            R = B.euler_matrix(axes, ang)
            got = B.matrix_to_angles(R, list(axes), ang)
            R2 = B.euler_matrix(axes, got)
            worst_r = max(worst_r, max(abs(R[i][k] - R2[i][k]) for i in range(3) for k in range(3)))
            worst_a = max(worst_a, max(abs(x - y) for x, y in zip(got, ang)))
    report(worst_r < 1e-14 and worst_a < 1e-7,
           "Euler recovery: rotation error %.2g, distance to the reference triple %.2g deg "
           "(all orders, gimbal lock, 1 and 2 axes)" % (worst_r, worst_a))


def check_errors(tmp):
    good = bvh_text(LINEAR_HIERARCHY, linear_rows(3, False))
    lines = good.split("\n")
    last = len(lines) - 1                    # the last data line (1-based)

    def at(word):
        return [i for i, ln in enumerate(lines, 1) if word in ln][0]
    short = lines[:-2] + [" ".join(lines[-2].split()[:-1]), ""]
    nan = lines[:-2] + [" ".join(["nan"] + lines[-2].split()[1:]), ""]
    cases = {
        "bad channel": (good.replace("Zposition", "Wposition"), at("Zposition")),
        "short frame": ("\n".join(short), last),
        "missing frame": ("\n".join(lines[:-2] + [""]), last - 1),
        "bad frame count": (good.replace("Frames: 3", "Frames: x3"), at("Frames:")),
        "no brace": (good.replace("  JOINT a\n  {", "  JOINT a\n"), at("JOINT a") + 2),
        "nan": ("\n".join(nan), last),
        "extra frame": (good + lines[-2] + "\n", last + 1),
        "repeated channel": (good.replace("Xposition Zrotation", "Zrotation Zrotation"),
                             at("Xposition Zrotation")),
        "duplicate name": (good.replace("JOINT c", "JOINT a"), at("JOINT c")),
        "no MOTION": (good.split("MOTION")[0], at("MOTION") - 1),
    }
    for what, (text, line) in cases.items():
        p = os.path.join(tmp, "bad.bvh")
        with open(p, "w") as f:
            f.write(text)
        r = subprocess.run([sys.executable, REF, "positions", p], capture_output=True, text=True)
        report(r.returncode == 2 and (":%d:" % line) in r.stderr,
               "malformed (%s): exit %d, %s" % (what, r.returncode, r.stderr.strip()))


def main(argv):
    keep = None
    frames = 400
    if "--keep" in argv:
        keep = argv[argv.index("--keep") + 1]
    if "--frames" in argv:
        frames = int(argv[argv.index("--frames") + 1])
    tmp = keep or tempfile.mkdtemp(prefix="bvhref-")
    os.makedirs(tmp, exist_ok=True)
    r = subprocess.run([sys.executable, "-c", "import bvhio, glm"], capture_output=True)
    bvhio_ok = r.returncode == 0
    if not bvhio_ok:
        print("note: bvhio is not installed (python3 -m pip install bvhio): no bvhio comparison")

    hand = os.path.join(tmp, "hand.bvh")
    with open(hand, "w") as f:
        f.write(bvh_text(HAND_HIERARCHY, hand_frames(40)))
    check_variants("hand", hand, tmp, bvhio_ok)

    dance = dance_bvh(frames)
    dpath = os.path.join(tmp, "dance.bvh")
    if dance is not None:
        with open(dpath, "w") as f:
            f.write(dance[0])
        got = run_json([REF, "positions", dpath])
        w = maxdiff_pts(got["frames"], dance[2])
        report(got["points"] == dance[1] and w < 1e-9,
               "dance export: BVH positions vs asf_fk.py bone ends, worst %.3g cm "
               "(%d points x %d frames)" % (w, len(dance[1]), len(dance[2])))
        check_variants("dance", dpath, tmp, bvhio_ok)

    check_schemes("hand", hand, tmp, (["--n", "0"], ["--n", "4"], ["--n", "6"], ["--n", "60"],
                                       ["--keyframes", "2,5,6,13,30,37"], ["--keyframes", "7"],
                                       ["--keyframes", "0,39"]))
    if dance is not None:
        check_schemes("dance", dpath, tmp, (["--n", "20"], ["--keyframes", "0,3,50,52,399"]))
    check_linear(tmp)
    check_c1(hand, tmp)
    if dance is not None:
        check_c1(dpath, tmp)
        check_conjugation(tmp, dance, dpath)
    check_decomposition()
    check_errors(tmp)
    # --unit
    a = run_json([REF, "positions", hand])
    b = run_json([REF, "positions", hand, "--unit", "in"])
    w = max(abs(x * 2.54 - y) for fa, fb in zip(a["frames"], b["frames"])
            for pa, pb in zip(fa, fb) for x, y in zip(pa, pb))
    report(w < 1e-9, "--unit in scales positions by 2.54 (worst %.2g)" % w)
    if keep is None:
        import shutil
        shutil.rmtree(tmp, ignore_errors=True)
        print("%d failure(s)" % len(FAILURES))
    else:
        print("%d failure(s); files in %s" % (len(FAILURES), tmp))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
