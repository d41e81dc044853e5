#!/usr/bin/env python3
"""Every joint's world position on every frame of a BVH file, as bvhio reads it.

An independent check of the project's BVH export: bvhio (from pip, a BVH
reader written by others) parses the file and poses its joint hierarchy; this
script only asks it for positions. Usage: bvh_positions.py FILE.bvh

Output, on stdout: a line `joints NAME ...` naming the points in file order
(each joint, and after a leaf joint `NAME/end`, its End Site), then one line
per frame with x y z of every point, in the file's units.

Exits with status 3 when bvhio is not installed.
"""
import sys

try:
    import bvhio
    import glm
except ImportError as error:
    print(
        f"bvh_positions.py: {error}; scripts/install-deps installs it "
        "(python3 -m pip install bvhio)",
        file=sys.stderr,
    )
    sys.exit(3)


def points_of(container):
    """The named points to report: (name, hierarchy joint, tip or None)."""
    hierarchy = bvhio.convertBvhToHierarchy(container.Root).loadRestPose(recursive=True)
    parsed = [joint for joint, _, _ in container.Root.layout()]
    posed = [joint for joint, _, _ in hierarchy.layout()]
    points = []
    for parsed_joint, joint in zip(parsed, posed, strict=True):
        if parsed_joint.Name != joint.Name:
            raise SystemExit(f"bvhio's two trees differ: {parsed_joint.Name} vs {joint.Name}")
        points.append((joint.Name, joint, None))
        if not parsed_joint.Children:
            # The End Site's offset is in the BVH joint's frame; bvhio's
            # hierarchy turns each joint's frame by the bone's rest rotation
            # (BvhJoint.getRotation, see convertBvhToHierarchy), so the offset
            # is turned back by it into the hierarchy joint's frame.
            rest = parsed_joint.getRotation()
            tip = glm.inverse(rest) * parsed_joint.EndSite
            points.append((joint.Name + "/end", joint, tip))
    return hierarchy, points


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: bvh_positions.py FILE.bvh")
    container = bvhio.readAsBvh(sys.argv[1])
    hierarchy, points = points_of(container)
    lines = ["joints " + " ".join(name for name, _, _ in points)]
    for frame in range(container.FrameCount):
        hierarchy.loadPose(frame, recursive=True)
        values = []
        for _, joint, tip in points:
            position = joint.PositionWorld if tip is None else joint.pointToWorld(tip)
            values.extend((repr(position.x), repr(position.y), repr(position.z)))
        lines.append(" ".join(values))
    sys.stdout.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
