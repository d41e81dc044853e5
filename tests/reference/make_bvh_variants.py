#!/usr/bin/env python3
"""Re-express a BVH motion in other channel layouts with the same world poses.

Usage: make_bvh_variants.py IN.bvh OUTDIR

Writes into OUTDIR (created if missing) and lists the files on stdout:
  order-XYZ.bvh ... order-ZYX.bvh  every joint that has rotation channels gets
                      exactly three, in that order (Xrotation Yrotation
                      Zrotation for XYZ, meaning R = Rx.Ry.Rz), after its
                      position channels (kept as they are);
  mixed-orders.bvh    joint number i (file order) gets order ORDERS[i % 6]
                      (XYZ, XZY, YXZ, YZX, ZXY, ZYX); joints with an odd
                      number list their rotation channels before their
                      position channels, and the root's position channels
                      are written Z, X, Y;
  positions-everywhere.bvh  every joint gets Xposition Yposition Zposition
                      first (values: the joint's own position channel where
                      it had one, else its OFFSET component), then its
                      rotation channels unchanged;
  crlf-tabs.bvh       the input's layout, CRLF line endings, tab indentation
                      and tabs between all fields and values.
Angles are recovered from each joint's rotation R_j (bvh_reference.py's
decomposition) nearest the previous frame's written angles (frame 0: nearest
the input's own values where the axis is the same, else 0), so curves stay
continuous; numbers are written with repr() (exact doubles).  Every variant
gives the input's joint and End Site positions (bvh_reference.py positions)
to rounding (about 1e-13 cm on human-sized skeletons).  Standard library only.
"""

import itertools
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bvh_reference as B  # noqa: E402

ORDERS = list(itertools.permutations((0, 1, 2)))      # XYZ XZY YXZ YZX ZXY ZYX
ORDER_NAMES = ["".join("XYZ"[a] for a in o) for o in ORDERS]


class OutJoint:
    def __init__(self, src):
        self.name = src.name
        self.offset = list(src.offset)
        self.end_site = src.end_site
        self.children = list(src.children)
        self.channels = []


def relayout(motion, layout_of):
    """layout_of(joint index, joint) -> new channel list for that joint.
    Position channels missing from the input take the OFFSET value; rotation
    channels are re-derived from R_j."""
    joints = motion.joints
    out = [OutJoint(j) for j in joints]
    for n, j in enumerate(joints):
        out[n].channels = list(layout_of(n, j))
    frames = []
    prev = None
    for f in motion.frames:
        trans = B.translations(motion, f)
        mats = B.local_matrices(motion, f)
        row = []
        new_prev = []
        for n, j in enumerate(joints):
            chans = out[n].channels
            rot_axes = [a for k, a in chans if k == "rot"]
            if rot_axes:
                if prev is None:
                    own = {a: f[j.first + c] for c, (k, a) in enumerate(j.channels) if k == "rot"}
                    ref = [own.get(a, 0.0) for a in rot_axes]
                else:
                    ref = prev[n]
                angles = B.matrix_to_angles(mats[n], rot_axes, ref)
            else:
                angles = []
            new_prev.append(angles)
            it = iter(angles)
            for kind, axis in chans:
                row.append(trans[n][axis] if kind == "pos" else next(it))
        prev = new_prev
        frames.append(row)
    return out, frames


def variants(motion):
    """[(file name, text)]."""
    res = []

    def pos_of(j):
        return [c for c in j.channels if c[0] == "pos"]

    for name, order in zip(ORDER_NAMES, ORDERS):
        def lay(n, j, order=order):
            if not j.rot_axes:
                return list(j.channels)
            return pos_of(j) + [("rot", a) for a in order]
        out, frames = relayout(motion, lay)
        res.append(("order-%s.bvh" % name, B.format_bvh(out, frames, motion.frame_time)))

    def lay_mixed(n, j):
        pos = pos_of(j)
        if n == 0:
            pos = sorted(pos, key=lambda c: (2, 0, 1).index(c[1]))
        rot = [("rot", a) for a in ORDERS[n % 6]] if j.rot_axes else []
        return rot + pos if n % 2 else pos + rot
    out, frames = relayout(motion, lay_mixed)
    res.append(("mixed-orders.bvh", B.format_bvh(out, frames, motion.frame_time)))

    def lay_pos(n, j):
        return [("pos", 0), ("pos", 1), ("pos", 2)] + [c for c in j.channels if c[0] == "rot"]
    out, frames = relayout(motion, lay_pos)
    res.append(("positions-everywhere.bvh", B.format_bvh(out, frames, motion.frame_time)))

    same = [OutJoint(j) for j in motion.joints]
    for o, j in zip(same, motion.joints):
        o.channels = list(j.channels)
    res.append(("crlf-tabs.bvh", B.format_bvh(same, motion.frames, motion.frame_time,
                                              newline="\r\n", indent="\t", sep="\t")))
    return res


def main(argv):
    if len(argv) != 3:
        sys.stderr.write("usage: make_bvh_variants.py IN.bvh OUTDIR\n")
        return 2
    try:
        motion = B.read_bvh(argv[1])
    except B.BvhError as e:
        sys.stderr.write("make_bvh_variants.py: %s\n" % e)
        return 2
    os.makedirs(argv[2], exist_ok=True)
    for name, text in variants(motion):
        path = os.path.join(argv[2], name)
        with open(path, "w", newline="") as f:
            f.write(text)
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
