#!/usr/bin/env python3
"""How far apart two runs moved the mandible: jaw.csv against jaw.csv, as distances in mm.

    python3 tools/jaw_csv_diff.py REFERENCE/jaw.csv OTHER/jaw.csv [--scene SCENE.json]
                                  [--tolerance-mm 0.05] [--gap-tolerance-mm 0.001]
    python3 tools/jaw_csv_diff.py --self-test

jaw.csv holds the 6-DoF joint coordinates per frame (shared/contract.md): rotations
rot_x, rot_y, rot_z and translations d in the joint frame Js, whose pose is
X_JsJm = [R_z(rot_z) R_y(rot_y) R_x(rot_x) | d] (include/jawsim/rig/jaw_joint.hpp), and
Js sits at the joint origin o (the condyle midpoint) with the axes of the skull frame S.
So a point p_M fixed in the mandible (M = S at rest) is at

    p_S = o + R (p_M - o) + d,   R = R_z(rot_z) R_y(rot_y) R_x(rot_x).

Compared: the lower incisal point (the scene's jaw.incisal_point_m, else the most
anterior vertex of its lower_teeth OBJ, as jawsim picks it; about 93 mm from the hinge,
where a rotation shows most) and the two condyle centres o +- 50 mm along X (where a
translation shows alone). For every frame time in both files, the distance of each
point between the two runs; printed per point: the largest over frames and when. The
teeth_gap_m columns are compared too: their largest difference, and each run's smallest
gap (negative = interpenetration).

Exit status 0 when every point stays within --tolerance-mm (default 0.05) and OTHER's
smallest gap is not more than --gap-tolerance-mm below REFERENCE's (the teeth do not
interpenetrate more), 1 otherwise, 2 on unreadable input. --self-test checks the
geometry against rotations and shifts whose displacement is known in closed form.
"""

import argparse
import csv
import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_LOWER_TEETH = os.path.join(ROOT, "assets", "meshes", "lower_teeth.obj")
CONDYLE_HALF_WIDTH_M = 0.050  # assets/meshes/README.md: condyle centres at (+-0.050, 0, 0)
COLUMNS = ["t", "rot_x_rad", "rot_y_rad", "rot_z_rad", "trans_x_m", "trans_y_m", "trans_z_m",
           "teeth_gap_m"]


def fail(message):
    print(f"jaw_csv_diff: {message}", file=sys.stderr)
    sys.exit(2)


def read_jaw_csv(path):
    """Rows of a jaw.csv as {t: {column: float}}."""
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
            if missing:
                fail(f"{path}: no column {missing[0]} (not a jaw.csv)")
            return {float(r["t"]): {c: float(r[c]) for c in COLUMNS} for r in reader}
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    except ValueError as e:
        fail(f"{path}: {e}")


def most_anterior_vertex(obj_path):
    best = None
    with open(obj_path) as f:
        for line in f:
            if line.startswith("v "):
                p = tuple(float(x) for x in line.split()[1:4])
                if best is None or p[2] > best[2]:
                    best = p
    if best is None:
        fail(f"{obj_path}: no vertices")
    return best


def scene_points(scene_path):
    """Joint origin and the incisal point in M (= S at rest) of a scene, m."""
    origin, incisal, teeth = (0.0, 0.0, 0.0), None, DEFAULT_LOWER_TEETH
    if scene_path is not None:
        try:
            jaw = json.load(open(scene_path)).get("jaw", {})
        except (OSError, ValueError) as e:
            fail(f"{scene_path}: {e}")
        origin = tuple(jaw.get("joint", {}).get("origin_m", origin))
        incisal = jaw.get("incisal_point_m")
        mesh = jaw.get("meshes", {}).get("lower_teeth")
        if mesh is not None:
            teeth = os.path.join(os.path.dirname(os.path.abspath(scene_path)), mesh)
    if incisal is None:
        if not teeth.endswith(".obj"):
            fail(f"{teeth}: give the scene's jaw.incisal_point_m (only OBJ teeth are read here)")
        incisal = most_anterior_vertex(teeth)
    return origin, tuple(incisal)


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, 0, s], [0, 1, 0], [-s, 0, c]]


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def point_in_skull(q, origin, p_M):
    """p_S = o + R (p_M - o) + d for joint coordinates q (a jaw.csv row)."""
    R = matmul(rot_z(q["rot_z_rad"]), matmul(rot_y(q["rot_y_rad"]), rot_x(q["rot_x_rad"])))
    r = [p_M[i] - origin[i] for i in range(3)]
    d = (q["trans_x_m"], q["trans_y_m"], q["trans_z_m"])
    return [origin[i] + sum(R[i][k] * r[k] for k in range(3)) + d[i] for i in range(3)]


def named_points(origin, incisal):
    ox, oy, oz = origin
    return [("incisal point", incisal),
            ("left condyle", (ox + CONDYLE_HALF_WIDTH_M, oy, oz)),
            ("right condyle", (ox - CONDYLE_HALF_WIDTH_M, oy, oz))]


def compare(ref, other, points, origin):
    """Per point (largest distance in mm, at t); the gaps' largest difference in mm; each
    run's smallest gap in mm; the number of frame times the two files share."""
    times = sorted(set(ref) & set(other))
    worst = {name: (0.0, None) for name, _ in points}
    gap_diff = 0.0
    for t in times:
        for name, p_M in points:
            a = point_in_skull(ref[t], origin, p_M)
            b = point_in_skull(other[t], origin, p_M)
            dist_mm = math.dist(a, b) * 1e3
            if dist_mm > worst[name][0]:
                worst[name] = (dist_mm, t)
        ga, gb = ref[t]["teeth_gap_m"], other[t]["teeth_gap_m"]
        if math.isfinite(ga) and math.isfinite(gb):
            gap_diff = max(gap_diff, abs(ga - gb) * 1e3)
    min_gap = [min(rows[t]["teeth_gap_m"] for t in times) * 1e3 for rows in (ref, other)]
    return worst, gap_diff, min_gap, len(times)


def self_test():
    """Closed-form displacements: a rotation by a about an axis through o moves a point at
    distance r from the axis by 2 r sin(a/2); a shift d moves every point by |d|."""
    origin = (0.0, 0.01, -0.002)
    incisal = (-0.0025, -0.04125, 0.083612)
    points = named_points(origin, incisal)
    zero = {c: 0.0 for c in COLUMNS}

    def row(**kw):
        r = dict(zero)
        r.update(kw)
        return r

    checks = []
    a = 0.2
    ref, other = {0.0: row()}, {0.0: row(rot_x_rad=a)}
    worst, _, _, _ = compare(ref, other, points, origin)
    r_x = math.hypot(incisal[1] - origin[1], incisal[2] - origin[2])
    checks.append(("rot_x moves the incisal point by 2 r sin(a/2)",
                   worst["incisal point"][0], 2 * r_x * math.sin(a / 2) * 1e3))
    checks.append(("rot_x leaves the condyles (on the hinge) in place", worst["left condyle"][0], 0.0))
    other = {0.0: row(rot_y_rad=a)}
    worst, _, _, _ = compare(ref, other, points, origin)
    checks.append(("rot_y moves a condyle by 2 * 50 mm * sin(a/2)", worst["right condyle"][0],
                   2 * CONDYLE_HALF_WIDTH_M * math.sin(a / 2) * 1e3))
    d = (0.0003, -0.0004, 0.0012)
    other = {0.0: row(trans_x_m=d[0], trans_y_m=d[1], trans_z_m=d[2])}
    worst, _, _, _ = compare(ref, other, points, origin)
    for name, _ in points:
        checks.append((f"a shift moves the {name} by |d|", worst[name][0], math.hypot(*d) * 1e3))
    # Opening first, then the lateral turn about the skull's Y (extrinsic order): the
    # incisal point of an opened jaw turned about Y stays at its height above the hinge.
    other = {0.0: row(rot_x_rad=a, rot_y_rad=0.1)}
    p_open = point_in_skull(row(rot_x_rad=a), origin, incisal)
    p_both = point_in_skull(other[0.0], origin, incisal)
    checks.append(("the lateral turn is about the skull's Y after the opening", p_both[1], p_open[1]))
    ok = True
    for what, got, want in checks:
        good = abs(got - want) <= 1e-9 * max(1.0, abs(want))
        ok &= good
        print(f"{'ok  ' if good else 'FAIL'} {what}: {got:.12g} (expected {want:.12g})")
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reference", nargs="?")
    ap.add_argument("other", nargs="?")
    ap.add_argument("--scene", help="scene of the runs (joint origin, incisal point)")
    ap.add_argument("--tolerance-mm", type=float, default=0.05)
    ap.add_argument("--gap-tolerance-mm", type=float, default=0.001)
    ap.add_argument("--self-test", action="store_true")
    args = ap.parse_args()
    if args.self_test:
        return self_test()
    if args.reference is None or args.other is None:
        ap.error("give REFERENCE and OTHER jaw.csv files (or --self-test)")
    ref, other = read_jaw_csv(args.reference), read_jaw_csv(args.other)
    origin, incisal = scene_points(args.scene)
    worst, gap_diff, min_gap, n = compare(ref, other, named_points(origin, incisal), origin)
    if n == 0:
        fail("the two files share no frame time")
    print(f"{n} frames compared ({len(ref)} and {len(other)} in the files)")
    within = True
    for name, (dist, t) in worst.items():
        within &= dist <= args.tolerance_mm
        at = f" at t = {t:.4f} s" if t is not None else ""
        print(f"{name}: largest distance {dist:.4f} mm{at}")
    gap_ok = min_gap[1] >= min_gap[0] - args.gap_tolerance_mm
    print(f"teeth_gap_m: largest difference {gap_diff:.4f} mm; smallest gap "
          f"{min_gap[0]:.4f} mm (reference), {min_gap[1]:.4f} mm (other)")
    verdict = "within" if within and gap_ok else "NOT within"
    print(f"{verdict} {args.tolerance_mm} mm (points) and {args.gap_tolerance_mm} mm "
          "(deeper interpenetration)")
    return 0 if within and gap_ok else 1


if __name__ == "__main__":
    sys.exit(main())
