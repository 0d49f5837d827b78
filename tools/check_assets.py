#!/usr/bin/env python3
"""Checks the generated meshes in assets/meshes (Python 3 stdlib only).

    python3 tools/check_assets.py [--meshes assets/meshes] [--quick]

1. Regenerates every asset into a temporary folder and requires byte-identity
   with the committed files (the generator is deterministic).
2. Teeth: every tooth object is a closed (each edge in exactly two faces,
   with opposite directions), convex (all vertices on the inner side of
   every face plane, 1e-9 m), outward wound (positive signed volume) hull of
   plausible crown size.
3. Occlusion: the smallest upper-lower tooth distance with the jaw closed
   (rotation 0) lies in [0.1, 0.4] mm and is made by premolars/molars; a
   closing rotation of -2 deg about +X makes the arches interpenetrate.
   Distances are exact convex-polytope distances from GJK (Gilbert-Johnson-
   Keerthi) with a brute-force sub-simplex solver; penetration depth is the
   smallest overlap along the face normals of both hulls (separating-axis
   test without edge-edge axes: an upper bound of the true depth, exact for
   the face-to-face contacts of the flat occlusal tables).
4. Bones: closed, consistently and outward wound shells; condyle centres.
5. Face skin (when present): see check_face().
Exit status 0 when all checks pass, 1 otherwise.
"""

import argparse
import filecmp
import functools
import json
import math
import os
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
FAILURES = []
PASSES = []


def check(cond, msg):
    print(("ok    " if cond else "FAIL  ") + msg)
    (PASSES if cond else FAILURES).append(msg)
    return cond


# ---------------------------------------------------------------- geometry
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def mul(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(dot(a, a))


def rot_x(p, ang):
    """Rotation about +X by ang (right-handed): y' = y c - z s, z' = y s + z c.
    Positive ang moves a point in front of and below the axis down and back
    (opens the mouth)."""
    c, s = math.cos(ang), math.sin(ang)
    return (p[0], p[1] * c - p[2] * s, p[1] * s + p[2] * c)


# ---------------------------------------------------------------- OBJ input
def read_obj(path):
    """Returns [(name, vertices, faces)] with 0-based faces per object."""
    objects = []
    verts = []
    cur = None
    with open(path) as fh:
        for line in fh:
            parts = line.split()
            if not parts or parts[0].startswith("#"):
                continue
            if parts[0] == "o":
                cur = [parts[1], [], []]
                objects.append(cur)
            elif parts[0] == "v":
                if cur is None:
                    cur = ["", [], []]
                    objects.append(cur)
                p = tuple(float(x) for x in parts[1:4])
                verts.append(p)
                cur[1].append(len(verts) - 1)
            elif parts[0] == "f":
                if cur is None:
                    cur = ["", [], []]
                    objects.append(cur)
                cur[2].append(tuple(int(x.split("/")[0]) - 1
                                    for x in parts[1:]))
    out = []
    for name, vids, faces in objects:
        if not vids:
            out.append((name, [], []))
            continue
        base = vids[0]
        out.append((name, [verts[i] for i in vids],
                    [tuple(i - base for i in f) for f in faces]))
    return out


def read_obj_merged(path):
    verts, faces = [], []
    for _, v, f in read_obj(path):
        base = len(verts)
        verts.extend(v)
        faces.extend(tuple(i + base for i in t) for t in f)
    return verts, faces


# ------------------------------------------------------- mesh properties
def edge_counts(faces):
    directed = {}
    for f in faces:
        for i in range(3):
            e = (f[i], f[(i + 1) % 3])
            directed[e] = directed.get(e, 0) + 1
    return directed


def is_closed_oriented(faces):
    """Every undirected edge in exactly two faces, traversed once each way."""
    directed = edge_counts(faces)
    for (a, b), n in directed.items():
        if n != 1 or directed.get((b, a), 0) != 1:
            return False
    return True


def signed_volume(verts, faces):
    vol = 0.0
    for a, b, c in faces:
        vol += dot(verts[a], cross(verts[b], verts[c]))
    return vol / 6.0


def components(faces):
    """Connected face sets (via shared vertices)."""
    parent = {}

    def find(x):
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x
    for a, b, c in faces:
        ra, rb, rc = find(a), find(b), find(c)
        parent[rb] = ra
        parent[find(rc)] = ra
    groups = {}
    for f in faces:
        groups.setdefault(find(f[0]), []).append(f)
    return [groups[k] for k in sorted(groups)]


def convexity_violation(verts, faces):
    """Largest distance of a vertex outside a face plane (m)."""
    worst = 0.0
    for a, b, c in faces:
        n = cross(sub(verts[b], verts[a]), sub(verts[c], verts[a]))
        ln = norm(n)
        if ln == 0.0:
            return float("inf")
        for p in verts:
            worst = max(worst, dot(n, sub(p, verts[a])) / ln)
    return worst


# ------------------------------------------------------------------ GJK
def support(pts, d):
    best, bv = None, -float("inf")
    for p in pts:
        v = dot(p, d)
        if v > bv:
            best, bv = p, v
    return best


def solve_affine(simplex):
    """Closest point to the origin on the affine hull of simplex points, as
    barycentric weights (None if degenerate)."""
    n = len(simplex)
    if n == 1:
        return [1.0]
    p0 = simplex[0]
    es = [sub(p, p0) for p in simplex[1:]]
    m = len(es)
    # normal equations: sum_j (e_i . e_j) l_j = -(e_i . p0)
    a = [[dot(es[i], es[j]) for j in range(m)] + [-dot(es[i], p0)]
         for i in range(m)]
    for col in range(m):
        piv = max(range(col, m), key=lambda r: abs(a[r][col]))
        if abs(a[piv][col]) < 1e-30:
            return None
        a[col], a[piv] = a[piv], a[col]
        for r in range(m):
            if r != col:
                f = a[r][col] / a[col][col]
                for k in range(col, m + 1):
                    a[r][k] -= f * a[col][k]
    lam = [a[i][m] / a[i][i] for i in range(m)]
    return [1.0 - sum(lam)] + lam


def closest_on_simplex(simplex):
    """Brute force over all sub-simplices: returns (point, sub-simplex)."""
    best = None
    n = len(simplex)
    for mask in range(1, 1 << n):
        sub_s = [simplex[i] for i in range(n) if mask >> i & 1]
        w = solve_affine(sub_s)
        if w is None or min(w) < -1e-12:
            continue
        p = (sum(wi * q[0] for wi, q in zip(w, sub_s)),
             sum(wi * q[1] for wi, q in zip(w, sub_s)),
             sum(wi * q[2] for wi, q in zip(w, sub_s)))
        d = dot(p, p)
        if best is None or d < best[0] - 1e-30 or (
                abs(d - best[0]) <= 1e-30 and len(sub_s) < len(best[2])):
            best = (d, p, sub_s)
    return best[1], best[2]


def gjk_distance(pa, pb):
    """Euclidean distance between conv(pa) and conv(pb); 0 if they overlap."""
    def sup(d):
        return sub(support(pa, d), support(pb, mul(d, -1.0)))
    v = sub(pa[0], pb[0])
    simplex = []
    for _ in range(200):
        vv = dot(v, v)
        if vv < 1e-28:
            return 0.0
        w = sup(mul(v, -1.0))
        if vv - dot(v, w) <= 1e-13 * vv + 1e-30:
            return math.sqrt(vv)
        if any(dot(sub(w, q), sub(w, q)) < 1e-30 for q in simplex):
            return math.sqrt(vv)
        simplex.append(w)
        v, simplex = closest_on_simplex(simplex)
        if len(simplex) == 4:
            return 0.0
    return math.sqrt(dot(v, v))


def face_normals(verts, faces):
    out = []
    for a, b, c in faces:
        n = cross(sub(verts[b], verts[a]), sub(verts[c], verts[a]))
        ln = norm(n)
        if ln > 0:
            out.append(mul(n, 1.0 / ln))
    return out


def sat_depth(ta, tb):
    """Smallest overlap of two hulls along their face normals (m); <= 0
    means a separating face plane exists."""
    best = float("inf")
    for verts, faces in (ta, tb):
        for n in face_normals(verts, faces):
            amin = min(dot(p, n) for p in ta[0])
            amax = max(dot(p, n) for p in ta[0])
            bmin = min(dot(p, n) for p in tb[0])
            bmax = max(dot(p, n) for p in tb[0])
            best = min(best, min(amax, bmax) - max(amin, bmin))
    return best


def aabb(pts):
    return ([min(p[k] for p in pts) for k in range(3)],
            [max(p[k] for p in pts) for k in range(3)])


def aabb_gap(a, b):
    d = 0.0
    for k in range(3):
        g = max(a[0][k] - b[1][k], b[0][k] - a[1][k], 0.0)
        d += g * g
    return math.sqrt(d)


def arch_distances(upper, lower, angle, limit=0.004):
    """[(distance, upper name, lower name)] for tooth pairs whose boxes are
    within `limit`; lower teeth rotated by `angle` about +X."""
    rows = []
    low_rot = [(n, [rot_x(p, angle) for p in v], f) for n, v, f in lower]
    up_box = [aabb(v) for _, v, _ in upper]
    low_box = [aabb(v) for _, v, _ in low_rot]
    for (un, uv, uf), ub in zip(upper, up_box):
        for (ln, lv, lf), lb in zip(low_rot, low_box):
            if aabb_gap(ub, lb) > limit:
                continue
            d = gjk_distance(uv, lv)
            depth = sat_depth((uv, uf), (lv, lf)) if d == 0.0 else 0.0
            rows.append((d, -depth, un, ln))
    rows.sort()
    return rows


# ------------------------------------------------- point-to-mesh distance
def closest_on_triangle(p, a, b, c):
    """Closest point of triangle abc to p (Ericson, Real-Time Collision
    Detection, 5.1.5)."""
    ab, ac, ap = sub(b, a), sub(c, a), sub(p, a)
    d1, d2 = dot(ab, ap), dot(ac, ap)
    if d1 <= 0.0 and d2 <= 0.0:
        return a
    bp = sub(p, b)
    d3, d4 = dot(ab, bp), dot(ac, bp)
    if d3 >= 0.0 and d4 <= d3:
        return b
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        return add(a, mul(ab, d1 / (d1 - d3)))
    cp = sub(p, c)
    d5, d6 = dot(ab, cp), dot(ac, cp)
    if d6 >= 0.0 and d5 <= d6:
        return c
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        return add(a, mul(ac, d2 / (d2 - d6)))
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return add(b, mul(sub(c, b), w))
    denom = 1.0 / (va + vb + vc)
    return add(a, add(mul(ab, vb * denom), mul(ac, vc * denom)))


class TriangleGrid:
    """Uniform grid of triangles for nearest-surface queries."""

    def __init__(self, tris, cell=0.004):
        self.tris = tris
        self.cell = cell
        self.normals = []
        self.cells = {}
        for k, (a, b, c) in enumerate(tris):
            n = cross(sub(b, a), sub(c, a))
            ln = norm(n) or 1.0
            self.normals.append(mul(n, 1.0 / ln))
            lo = [int(math.floor(min(a[i], b[i], c[i]) / cell))
                  for i in range(3)]
            hi = [int(math.floor(max(a[i], b[i], c[i]) / cell))
                  for i in range(3)]
            for x in range(lo[0], hi[0] + 1):
                for y in range(lo[1], hi[1] + 1):
                    for z in range(lo[2], hi[2] + 1):
                        self.cells.setdefault((x, y, z), []).append(k)

    def nearest(self, p, max_dist=0.03):
        """(signed distance, closest point): the sign is that of the face
        normal of the nearest triangle (negative = inside a bone); among
        equally near triangles the one facing p most squarely decides."""
        c0 = [int(math.floor(p[i] / self.cell)) for i in range(3)]
        best = None
        seen = set()
        r = 0
        while True:
            for x in range(c0[0] - r, c0[0] + r + 1):
                for y in range(c0[1] - r, c0[1] + r + 1):
                    for z in range(c0[2] - r, c0[2] + r + 1):
                        if max(abs(x - c0[0]), abs(y - c0[1]),
                               abs(z - c0[2])) != r:
                            continue
                        for k in self.cells.get((x, y, z), ()):
                            if k in seen:
                                continue
                            seen.add(k)
                            q = closest_on_triangle(p, *self.tris[k])
                            d = norm(sub(p, q))
                            face = abs(dot(sub(p, q), self.normals[k])) / (
                                d or 1.0)
                            key = (round(d, 12), -face)
                            if best is None or key < best[0]:
                                side = dot(sub(p, q), self.normals[k])
                                best = (key, d, q, side)
            # every triangle closer than r * cell has been seen
            if best is not None and best[1] <= r * self.cell:
                break
            if r * self.cell > max_dist:
                break
            r += 1
        if best is None:
            return float("inf"), None
        _, d, q, side = best
        return (d if side >= 0.0 else -d), q


def triangle_angles(a, b, c):
    out = []
    for p, q, r in ((a, b, c), (b, c, a), (c, a, b)):
        u, v = sub(q, p), sub(r, p)
        lu, lv = norm(u), norm(v)
        if lu == 0.0 or lv == 0.0:
            return [0.0, 0.0, 180.0]
        out.append(math.degrees(math.acos(max(-1.0, min(1.0, dot(u, v)
                                                          / (lu * lv))))))
    return out


def boundary_loops(faces):
    """Boundary edges (in one face only) chained into loops of vertex ids."""
    directed = edge_counts(faces)
    und = {}
    for (a, b), n in directed.items():
        key = (min(a, b), max(a, b))
        und[key] = und.get(key, 0) + n
    bedges = [(a, b) for (a, b) in directed
              if und[(min(a, b), max(a, b))] == 1]
    nxt = {}
    for a, b in bedges:
        nxt.setdefault(a, []).append(b)
    loops, used = [], set()
    for a, b in sorted(bedges):
        if (a, b) in used:
            continue
        loop = [a]
        cur = (a, b)
        while cur not in used:
            used.add(cur)
            loop.append(cur[1])
            cands = [c for c in nxt.get(cur[1], []) if (cur[1], c) not in used]
            if not cands:
                break
            cur = (cur[1], cands[0])
        loops.append(loop[:-1] if loop[-1] == loop[0] else loop)
    return loops, und


def read_regions(path):
    with open(path) as fh:
        lines = fh.read().splitlines()
    header = lines[0] if lines else ""
    return header, [int(x) for x in lines[1:] if x.strip()]


# ---------------------------------------------------------------- checks
def check_determinism(meshes, extra_args):
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, os.path.join(HERE, "gen_assets.py"),
                        "--out", tmp] + extra_args, check=True)
        names = sorted(n for n in os.listdir(tmp))
        check(len(names) > 0, "generator wrote %d files" % len(names))
        for n in names:
            committed = os.path.join(meshes, n)
            same = os.path.exists(committed) and filecmp.cmp(
                committed, os.path.join(tmp, n), shallow=False)
            check(same, "byte-identical regeneration of %s" % n)


TOOTH_SIZE = {  # (min width, max width, min height, max height) in mm
    "I": (5.0, 10.0, 7.5, 11.5), "C": (6.0, 9.0, 8.0, 11.5),
    "P": (6.0, 10.0, 6.5, 10.0), "M": (8.0, 12.0, 6.0, 9.0)}


def check_teeth(path, expect_prefix):
    objs = read_obj(path)
    names = [o[0] for o in objs]
    check(len(objs) in (14, 16), "%s: %d tooth objects" % (
        os.path.basename(path), len(objs)))
    ok_names = all(n.split("_")[0] == expect_prefix
                   and n.split("_")[1] in ("R", "L")
                   and n.split("_")[2] in ("I1", "I2", "C", "P1", "P2",
                                           "M1", "M2", "M3")
                   for n in names)
    check(ok_names and len(set(names)) == len(names),
          "%s: tooth names unique and of the form %s_R|L_I1..M3" % (
              os.path.basename(path), expect_prefix))
    bad_closed, bad_convex, bad_vol, bad_size = [], [], [], []
    worst_convex = 0.0
    for name, v, f in objs:
        if not is_closed_oriented(f):
            bad_closed.append(name)
        viol = convexity_violation(v, f)
        worst_convex = max(worst_convex, viol)
        if viol > 1e-9:
            bad_convex.append(name)
        if signed_volume(v, f) <= 0.0:
            bad_vol.append(name)
        lo, hi = aabb(v)
        height = (hi[1] - lo[1]) * 1000.0
        # horizontal extent along the tooth's own widest direction
        width = max(math.hypot(p[0] - q[0], p[2] - q[2])
                    for p in v for q in v if abs(p[1] - q[1]) < 1e-12) * 1000
        kind = name.split("_")[2][0]
        wmin, wmax, hmin, hmax = TOOTH_SIZE[kind]
        if not (wmin <= width <= wmax + 3.0 and hmin <= height <= hmax):
            bad_size.append("%s (%.1f x %.1f mm)" % (name, width, height))
    base = os.path.basename(path)
    check(not bad_closed, "%s: every tooth closed and consistently wound %s"
          % (base, bad_closed or ""))
    check(not bad_convex, "%s: every tooth convex (worst %.2e m) %s"
          % (base, worst_convex, bad_convex or ""))
    check(not bad_vol, "%s: every tooth has positive signed volume %s"
          % (base, bad_vol or ""))
    check(not bad_size, "%s: crown sizes plausible %s" % (base, bad_size
                                                          or ""))
    return objs


def check_occlusion(upper, lower):
    rows = arch_distances(upper, lower, 0.0)
    dmin, _, un, ln = rows[0]
    print("      closed jaw: min upper-lower tooth distance %.4f mm (%s - %s)"
          % (dmin * 1000.0, un, ln))
    check(1e-4 <= dmin <= 4e-4, "closed-jaw tooth gap %.4f mm in [0.1, 0.4]"
          % (dmin * 1000.0))
    posterior = [r for r in rows if r[2].split("_")[2][0] in "PM"
                 and r[3].split("_")[2][0] in "PM"]
    anterior = [r for r in rows if r not in posterior]
    check(posterior and posterior[0][0] == dmin,
          "nearest contact is between premolars/molars")
    if anterior:
        print("      nearest anterior/canine pair: %.4f mm (%s - %s)"
              % (anterior[0][0] * 1000.0, anterior[0][2], anterior[0][3]))
    contacts = [r for r in posterior if r[0] <= dmin + 1e-6]
    print("      posterior pairs at the minimum gap: %d" % len(contacts))
    ang = -math.radians(2.0)
    rows2 = arch_distances(upper, lower, ang)
    inter = [r for r in rows2 if r[0] == 0.0]
    depth = max((-r[1] for r in inter), default=0.0)
    print("      closed by 2 deg more (rotation -2 deg about +X): %d "
          "interpenetrating pairs, max penetration depth %.3f mm (SAT)"
          % (len(inter), depth * 1000.0))
    check(len(inter) > 0, "rotation -2 deg makes the arches interpenetrate")
    # find the rotation at first contact by bisection
    lo, hi = ang, 0.0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if arch_distances(upper, lower, mid, 0.001)[0][0] == 0.0:
            lo = mid
        else:
            hi = mid
    first = arch_distances(upper, lower, hi, 0.001)[0]
    print("      first tooth contact when closing: rotation %.4f deg (%s - %s)"
          % (math.degrees(hi), first[2], first[3]))
    check(first[2].split("_")[2][0] in "PM" and first[3].split("_")[2][0]
          in "PM", "premolars/molars make the first contact when closing")
    # opening (+) moves the incisors down and back: sanity of the sign
    p = rot_x((0.0, -0.04, 0.09), math.radians(1.0))
    check(p[1] < -0.04 and p[2] < 0.09,
          "positive rotation about +X lowers and retracts the chin")
    return dmin, depth


def check_bone(path, condyles=False):
    v, f = read_obj_merged(path)
    base = os.path.basename(path)
    comps = components(f)
    closed = all(is_closed_oriented(c) for c in comps)
    check(closed, "%s: %d shell(s), each closed and consistently wound"
          % (base, len(comps)))
    vols = [signed_volume(v, c) for c in comps]
    check(all(x > 0 for x in vols), "%s: every shell outward (volumes %s cm^3)"
          % (base, ", ".join("%.1f" % (x * 1e6) for x in vols)))
    print("      %s: %d vertices, %d triangles" % (base, len(v), len(f)))
    if condyles:
        for sx in (-1.0, 1.0):
            # the condyle shells are UV ellipsoids: centre = mean of poles
            near = [p for p in v if abs(p[0] - sx * 0.05) < 0.0096
                    and abs(p[1]) < 0.0056 and abs(p[2]) < 0.0046]
            lo, hi = aabb(near)
            c = [(lo[k] + hi[k]) / 2 for k in range(3)]
            check(abs(c[0] - sx * 0.05) < 1e-4 and abs(c[1]) < 1e-4
                  and abs(c[2]) < 1e-4,
                  "%s: condyle centre at (%.4f, %.4f, %.4f)" % (base, *c))
    return v, f


BONE_FILES = ("skull.obj", "mandible.obj", "upper_teeth.obj",
              "lower_teeth.obj")


def bone_grid(meshes_dir):
    tris = []
    for name in BONE_FILES:
        v, f = read_obj_merged(os.path.join(meshes_dir, name))
        tris.extend((v[a], v[b], v[c]) for a, b, c in f)
    return TriangleGrid(tris)


def head_angles(p):
    """(theta, phi) in degrees of a point seen from the generator's ray
    centre (0, -0.035, 0): theta azimuth from +Z toward +X, phi elevation."""
    x, y, z = p[0], p[1] + 0.035, p[2]
    return (math.degrees(math.atan2(x, z)),
            math.degrees(math.atan2(y, math.hypot(x, z))))


def on_face(p):
    """The front of the head (the sheet before issue 15): |theta| <= 85 deg,
    from just under the jaw line to the hairline."""
    theta, phi = head_angles(p)
    bottom = -35.0 - 1e-3 + 8.0 * smoothstep(20.0, 75.0, abs(theta))
    return abs(theta) <= 85.0 + 1e-3 and bottom <= phi <= 57.0 + 1e-3


def on_bone(p):
    """Skin over bone, where the clearance check applies: not the neck
    (below the jaw line, y < -0.04 behind the chin), not the nape (below
    the hinge axis behind the ramus) and not the ears."""
    theta, phi = head_angles(p)
    if abs(abs(theta) - 101.0) < 16.0 and 0.0 < phi < 48.0:
        return False                     # the ears stand off the head
    if p[1] < -0.040 and not on_face(p):
        return False                     # the neck and under the jaw
    if p[1] < 0.0 and abs(theta) > 85.0:
        return False                     # the nape, below the occiput
    return True


# The head's cheek below the zygomatic arch, where gen_assets'
# limit_cheek_slope fills the hollow between the arch and the ramus
# (cheek_fill_weight > 0): the skin there lies over the masseter and the
# buccal fat pad, not on bone, and up to 17.4 mm from the bone (head_fine).
# anatomy.md's "about 5-15 mm over the jaw and cheeks" is the face's general
# range; this region gets its own upper bound.
MASSETER_THETA = (40.0, 100.0)  # gen_assets' CHEEK_THETA[0] on
MASSETER_PHI = (-40.0, 34.0)
MASSETER_MAX_MM = 18.0


def over_masseter(p):
    """A head vertex in the filled cheek (MASSETER_*)."""
    theta, phi = head_angles(p)
    return (MASSETER_THETA[0] < abs(theta) < MASSETER_THETA[1]
            and MASSETER_PHI[0] < phi < MASSETER_PHI[1])


def smoothstep(e0, e1, x):
    t = max(0.0, min(1.0, (x - e0) / (e1 - e0)))
    return t * t * (3.0 - 2.0 * t)


# Soft-tissue depth at craniometric landmarks, mm: adult means, sexes pooled,
# rounded to 0.5 mm, after the pooled "T-table" of Stephan and Simpson,
# "Facial soft tissue depths in craniofacial identification (part I): an
# analytical review of the published adult data", J Forensic Sci 53 (2008)
# 1257-1272 (assets/meshes/README.md).  Each landmark is found on the bundled
# bones (landmark_points); the depth is the distance from it to the nearest
# skin point, which must be within LANDMARK_TOLERANCE_MM of the table.
LANDMARK_DEPTH_MM = [("glabella", 5.5), ("nasion", 6.5),
                     ("mid-philtrum", 11.5), ("pogonion", 11.0),
                     ("menton", 7.0), ("gonion", 12.0), ("zygion", 6.5)]
LANDMARK_TOLERANCE_MM = 2.0
NASION_Y = 0.036
GLABELLA_Y = 0.048


def outermost_hit(tris, o, d):
    """Largest ray parameter of a hit of o + t d on the triangles, or None."""
    best = None
    for a, b, c in tris:
        e1, e2 = sub(b, a), sub(c, a)
        pv = cross(d, e2)
        det = dot(e1, pv)
        if abs(det) < 1e-18:
            continue
        tv = sub(o, a)
        u = dot(tv, pv) / det
        if u < 0.0 or u > 1.0:
            continue
        qv = cross(tv, e1)
        w = dot(d, qv) / det
        if w < 0.0 or u + w > 1.0:
            continue
        t = dot(e2, qv) / det
        if t > 0.0 and (best is None or t > best):
            best = t
    return best


@functools.lru_cache(maxsize=None)  # the bones' landmarks: one cast per run
def landmark_points(meshes_dir):
    """The landmarks on the bundled bones (metres).  Mid-sagittal ones from
    the anterior profile: the outermost hit of a forward ray (+Z) from
    (0, y, 0), sampled every 0.5 mm of y.  The bundled skull's profile
    slopes back monotonically from the nasal bones up (it has no nasion
    notch), so nasion is taken at y = 36 mm (6 mm above the eye centres,
    the level of the frontonasal suture) and glabella 12 mm above it, at
    y = 48 mm (the brow ridges' level); mid-philtrum: the
    maxilla's profile half way between the anterior nasal spine level
    (y = -10 mm) and the upper alveolar crest (y = -30 mm); pogonion: the
    mandible's most anterior point, y in -75..-50 mm; menton: the lowest hit
    of a downward ray at the chin (x = 0, z = 70..80 mm); gonion: the
    generator's gonion (0.0475, -0.056, 0.004) on the mandible; zygion: the
    skull's most lateral vertex on the zygomatic arch (z in 0..40 mm, y in
    -5..15 mm)."""
    def tris_of(name):
        v, f = read_obj_merged(os.path.join(meshes_dir, name))
        return [(v[a], v[b], v[c]) for a, b, c in f], v
    skull, sv = tris_of("skull.obj")
    mand, _ = tris_of("mandible.obj")
    upper, _ = tris_of("upper_teeth.obj")

    def profile(tris, y):
        t = outermost_hit(tris, (0.0, y, 0.0), (0.0, 0.0, 1.0))
        return None if t is None else (0.0, y, t)

    def best(tris, y0, y1, key):
        pts = [profile(tris, (y0 + 0.0005 * k))
               for k in range(int(round((y1 - y0) / 0.0005)) + 1)]
        pts = [p for p in pts if p is not None]
        return key(pts)
    head = skull + upper
    pts = {}
    pts["glabella"] = profile(head, GLABELLA_Y)
    pts["nasion"] = profile(head, NASION_Y)
    pts["mid-philtrum"] = profile(head, -0.020)
    pts["pogonion"] = best(mand, -0.075, -0.050,
                           lambda q: max(q, key=lambda p: p[2]))
    low = None
    for k in range(21):
        z = 0.070 + 0.0005 * k
        t = outermost_hit(mand, (0.0, -0.040, z), (0.0, -1.0, 0.0))
        if t is not None and (low is None or -0.040 - t < low[1]):
            low = (0.0, -0.040 - t, z)
    pts["menton"] = low
    pts["gonion"] = (0.0475, -0.056, 0.004)
    pts["zygion"] = max((p for p in sv if 0.0 < p[2] < 0.040
                         and -0.005 < p[1] < 0.015), key=lambda p: p[0])
    return pts


def check_landmark_depths(meshes_dir, name):
    """Depth of the skin over each landmark against LANDMARK_DEPTH_MM."""
    pts = landmark_points(meshes_dir)
    v, f = read_obj_merged(os.path.join(meshes_dir, name + ".obj"))
    skin = TriangleGrid([(v[a], v[b], v[c]) for a, b, c in f])
    print("      %s: landmark      table  measured (mm)" % name)
    for lm, table in LANDMARK_DEPTH_MM:
        p = pts[lm]
        d, _ = skin.nearest(p, max_dist=0.04)
        depth = abs(d) * 1e3
        print("      %s: %-13s %5.1f  %5.1f   at (%.1f, %.1f, %.1f)"
              % (name, lm, table, depth, p[0] * 1e3, p[1] * 1e3, p[2] * 1e3))
        check(abs(depth - table) <= LANDMARK_TOLERANCE_MM,
              "%s: soft tissue at %s %.1f mm, table %.1f mm (within %.0f mm)"
              % (name, lm, depth, table, LANDMARK_TOLERANCE_MM))


# Facial heights against the widths' table (Table 9 of Maxillofac Plast Reconstr Surg
# 2019, assets/meshes/README.md "Proportions"): (mean, SD) of its two groups of adults;
# a head passes within 2 SD of either group's mean.
FACIAL_HEIGHTS_MM = (("n-sn", (51.0, 1.9), (47.6, 3.1)),
                     ("sn-sto", (25.5, 1.3), (24.0, 2.5)),
                     ("sn-me", (76.4, 3.6), (69.5, 4.8)))


def check_facial_heights(meshes_dir, name):
    """Nasal height n-sn, upper lip height sn-sto and lower face height sn-me
    of the skin's midline, against FACIAL_HEIGHTS_MM.  Soft nasion and soft
    menton are the skin points nearest the bone landmarks of the depth table;
    subnasale the deepest point of the midline profile (forward rays from
    (0, y, 0), 0.5 mm apart) between the upper lip and the nose's tip (the
    profile's most prominent point); stomion the mean height of the mouth
    slit's boundary vertices within 3 mm of the midline."""
    pts = landmark_points(meshes_dir)
    v, f = read_obj_merged(os.path.join(meshes_dir, name + ".obj"))
    skin = TriangleGrid([(v[a], v[b], v[c]) for a, b, c in f])
    nasion = skin.nearest(pts["nasion"], max_dist=0.04)[1]
    menton = skin.nearest(pts["menton"], max_dist=0.04)[1]
    front = [(v[a], v[b], v[c]) for a, b, c in f
             if min(v[q][2] for q in (a, b, c)) > 0.02
             and min(abs(v[q][0]) for q in (a, b, c)) < 0.01
             and -0.04 < v[a][1] < 0.03]
    profile = []
    for k in range(-60, 41):
        t = outermost_hit(front, (0.0, 0.0005 * k, 0.0), (0.0, 0.0, 1.0))
        if t is not None:
            profile.append((0.0005 * k, t))
    tip = max(profile, key=lambda p: p[1])
    subnasale = min((p for p in profile if -0.025 < p[0] < tip[0]),
                    key=lambda p: p[1])[0]
    directed = edge_counts(f)
    slit = [v[a][1] for (a, b) in directed if (b, a) not in directed
            and abs(v[a][0]) < 0.003 and -0.06 < v[a][1] < 0.0]
    if not check(bool(slit), "%s: the mouth slit's midline found" % name):
        return
    stomion = sum(slit) / len(slit)
    heights = {"n-sn": nasion[1] - subnasale, "sn-sto": subnasale - stomion,
               "sn-me": subnasale - menton[1]}
    for what, (m1, s1), (m2, s2) in FACIAL_HEIGHTS_MM:
        lo, hi = min(m1 - 2 * s1, m2 - 2 * s2), max(m1 + 2 * s1, m2 + 2 * s2)
        h = heights[what] * 1e3
        check(lo <= h <= hi, "%s: facial height %s %.1f mm (published %.1f +- %.1f "
              "and %.1f +- %.1f; %.1f-%.1f)" % (name, what, h, m1, s1, m2, s2, lo, hi))


# Smooth where a face is smooth: on the side of head.obj's face (azimuth 30-85 deg from the
# generator's ray centre, elevation -30..20 deg: the cheeks and the jaw angle, clear of the
# eyes, ears, lips and nose) no vertex may be sharper than this, as estimated by the
# umbrella operator: (p - mean of its neighbours) . r / h^2, r the outward ray, h the mean
# edge length (about the mean curvature 1/R on a regular grid). Before session 14's
# smoothing a knob beside each mouth corner reached 167 1/m (R = 6 mm); now 58.
SIDE_CURVATURE_MAX = 100.0  # 1/m, head.obj


def check_side_smoothness(meshes_dir, name):
    """The sharpest convex vertex on the side of the face against
    SIDE_CURVATURE_MAX."""
    v, f = read_obj_merged(os.path.join(meshes_dir, name + ".obj"))
    neighbours = [set() for _ in v]
    for tri in f:
        for k in range(3):
            a, b = tri[k], tri[(k + 1) % 3]
            neighbours[a].add(b)
            neighbours[b].add(a)
    worst, where = 0.0, None
    for i, p in enumerate(v):
        theta, phi = head_angles(p)
        if not (30.0 <= abs(theta) <= 85.0 and -30.0 <= phi <= 20.0) or not neighbours[i]:
            continue
        nb = neighbours[i]
        mean = [sum(v[j][k] for j in nb) / len(nb) for k in range(3)]
        r = sub(p, (0.0, -0.035, 0.0))
        h = sum(norm(sub(p, v[j])) for j in nb) / len(nb)
        c = dot(sub(p, mean), r) / norm(r) / (h * h)
        if c > worst:
            worst, where = c, p
    print("      %s: sharpest convex vertex on the side of the face %.0f 1/m at "
          "(%.1f, %.1f, %.1f) mm" % (name, worst, where[0] * 1e3, where[1] * 1e3,
                                     where[2] * 1e3))
    check(worst <= SIDE_CURVATURE_MAX,
          "%s: side of the face no sharper than %.0f 1/m" % (name, SIDE_CURVATURE_MAX))


def check_face(meshes_dir, name, grid, stride=1, lo_mm=2.0, hi_mm=15.0):
    """Face sheet checks: see the module docstring (item 5)."""
    path = os.path.join(meshes_dir, name + ".obj")
    v, f = read_obj_merged(path)
    header, regions = read_regions(os.path.join(meshes_dir,
                                                name + ".regions"))
    base = name
    print("      %s: %d vertices, %d triangles" % (base, len(v), len(f)))
    check(header.startswith("#") and len(regions) == len(v),
          "%s.regions: '#' header and one region per vertex" % base)
    check(set(regions) == {0, 1} and regions.count(0) > 0
          and regions.count(1) > 0,
          "%s: both regions present (upper %d, lower %d)"
          % (base, regions.count(0), regions.count(1)))
    # triangles: area, angles, manifold edges, winding
    areas, small_angle, n_face, small_back, min_back = [], 0, 0, 0, 90.0
    for a, b, c in f:
        areas.append(0.5 * norm(cross(sub(v[b], v[a]), sub(v[c], v[a]))))
        angle = min(triangle_angles(v[a], v[b], v[c]))
        if all(on_face(v[k]) for k in (a, b, c)):
            n_face += 1
            small_angle += angle < 20.0
        else:
            small_back += angle < 20.0
            min_back = min(min_back, angle)
    check(min(areas) > 1e-10, "%s: no degenerate triangle (min area %.2e m^2)"
          % (base, min(areas)))
    frac = small_angle / n_face
    check(frac < 0.10, "%s: %.1f%% of the face's %d triangles have a min "
          "angle < 20 deg" % (base, 100.0 * frac, n_face))
    print("      %s: round the back, the neck and the scalp %d of %d "
          "triangles have a min angle < 20 deg (smallest %.1f deg)"
          % (base, small_back, len(f) - n_face, min_back))
    check(min_back > 4.0, "%s: no triangle of the back, neck or scalp with "
          "a min angle under 4 deg" % base)
    directed = edge_counts(f)
    loops, und = boundary_loops(f)
    check(max(und.values()) <= 2 and max(directed.values()) == 1,
          "%s: edge manifold, consistently wound (every edge in 1 or 2 "
          "triangles, interior edges traversed both ways)" % base)
    # mouth slit: an inner boundary loop with both regions, lips touching
    loops.sort(key=len)
    check(len(loops) == 2, "%s: 2 boundary loops (neck cut, mouth slit), "
          "found %d" % (base, len(loops)))
    if len(loops) >= 2:
        mouth = loops[0]
        regs = [regions[k] for k in mouth]
        ys = [v[k][1] for k in mouth]
        zs = [v[k][2] for k in mouth]
        check(regs.count(0) > 1 and regs.count(1) > 1,
              "%s: mouth slit (%d boundary vertices) has upper-lip (region 0)"
              " and lower-lip (region 1) rows" % (base, len(mouth)))
        up = [k for k in mouth if regions[k] == 0]
        low = [k for k in mouth if regions[k] == 1]
        gap = max(min(norm(sub(v[a], v[b])) for b in up) for a in low)
        print("      %s: mouth slit at y %.1f..%.1f mm, z up to %.1f mm, "
              "width %.1f mm; lip rows %.2f mm apart at most"
              % (base, min(ys) * 1e3, max(ys) * 1e3, max(zs) * 1e3,
                 (max(v[k][0] for k in mouth) - min(v[k][0] for k in mouth))
                 * 1e3, gap * 1e3))
        check(gap < 0.5e-3, "%s: lips closed (rows within 0.5 mm)" % base)
    # clearance to bones and teeth, and outward normals
    dists, cheek, outward, n_in = [], [], 0, 0
    worst_lo = worst_hi = None
    head = base.startswith("head")
    for k in range(0, len(v), stride):
        d, q = grid.nearest(v[k])
        if d < 0:
            n_in += 1
        if on_bone(v[k]):
            (cheek if head and over_masseter(v[k]) else dists).append((d, k))
    dists.sort()
    dmin, kmin = dists[0]
    dmax, kmax = dists[-1]
    print("      %s: skin-to-bone clearance %.2f .. %.2f mm (%s vertices "
          "over bone: not the neck or the ears, "
          "median %.2f mm); min at %s, max at %s" % (
              base, dmin * 1e3, dmax * 1e3,
              "all" if stride == 1 else "every %dth of the" % stride,
              dists[len(dists) // 2][0] * 1e3,
              tuple(round(c * 1e3, 1) for c in v[kmin]),
              tuple(round(c * 1e3, 1) for c in v[kmax])))
    check(n_in == 0, "%s: no skin vertex inside a bone" % base)
    check(lo_mm * 1e-3 <= dmin and dmax <= hi_mm * 1e-3,
          "%s: clearance within %.0f..%.0f mm" % (base, lo_mm, hi_mm))
    if cheek:
        cheek.sort()
        print("      %s: over the masseter (the filled cheek) %.2f .. %.2f mm, "
              "%d vertices; max at %s" % (
                  base, cheek[0][0] * 1e3, cheek[-1][0] * 1e3, len(cheek),
                  tuple(round(c * 1e3, 1) for c in v[cheek[-1][1]])))
        check(lo_mm * 1e-3 <= cheek[0][0] and cheek[-1][0] <= MASSETER_MAX_MM * 1e-3,
              "%s: clearance over the masseter within %.0f..%.0f mm"
              % (base, lo_mm, MASSETER_MAX_MM))
    total = 0
    for k, (a, b, c) in enumerate(f):
        if k % 7:
            continue
        cen = mul(add(add(v[a], v[b]), v[c]), 1.0 / 3.0)
        n = cross(sub(v[b], v[a]), sub(v[c], v[a]))
        if not on_bone(cen):
            # the neck: away from its axis (x = 0, z = -0.026)
            total += 1
            outward += n[0] * cen[0] + n[2] * (cen[2] + 0.026) > 0
            continue
        d, q = grid.nearest(cen)
        total += 1
        if q is not None and dot(n, sub(cen, q)) > 0:
            outward += 1
    check(outward > 0.95 * total, "%s: triangle normals point away from the "
          "bone (%.1f%% of sampled)" % (base, 100.0 * outward / total))
    return v, f, regions


def read_glb(path):
    """(json document, binary chunk) of a .glb file."""
    with open(path, "rb") as fh:
        data = fh.read()
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF" or version != 2 or length != len(data):
        raise ValueError("not a glTF 2.0 binary")
    jlen, jtype = struct.unpack_from("<I4s", data, 12)
    doc = json.loads(data[20:20 + jlen].decode())
    blen, btype = struct.unpack_from("<I4s", data, 20 + jlen)
    if jtype != b"JSON" or btype != b"BIN\0":
        raise ValueError("bad chunk types")
    return doc, data[28 + jlen:28 + jlen + blen]


def glb_accessor(doc, blob, k):
    acc = doc["accessors"][k]
    view = doc["bufferViews"][acc["bufferView"]]
    comp = {5126: "f", 5125: "I", 5123: "H", 5121: "B"}[acc["componentType"]]
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}[acc["type"]]
    n = acc["count"] * width
    vals = struct.unpack_from("<%d%s" % (n, comp), blob,
                              view["byteOffset"] + acc.get("byteOffset", 0))
    return [vals[i:i + width] for i in range(0, n, width)]


def check_glb(meshes_dir, name, v, f, regions):
    path = os.path.join(meshes_dir, name + ".glb")
    try:
        doc, blob = read_glb(path)
    except (OSError, ValueError) as exc:
        check(False, "%s.glb readable (%s)" % (name, exc))
        return
    prim = doc["meshes"][0]["primitives"][0]
    pos = glb_accessor(doc, blob, prim["attributes"]["POSITION"])
    idx = glb_accessor(doc, blob, prim["indices"])
    joints = glb_accessor(doc, blob, prim["attributes"]["JOINTS_0"])
    weights = glb_accessor(doc, blob, prim["attributes"]["WEIGHTS_0"])
    skin = doc["skins"][0]
    names = [doc["nodes"][j]["name"] for j in skin["joints"]]
    ibm = glb_accessor(doc, blob, skin["inverseBindMatrices"])
    ident = (1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1)
    flat = [i[0] for i in idx]
    same_pos = len(pos) == len(v) and all(
        abs(a - b) <= 1e-7 * max(1.0, abs(b)) + 1e-9
        for p, q in zip(pos, v) for a, b in zip(p, q))
    check(same_pos, "%s.glb: %d float32 positions match the OBJ (to float32 "
          "precision)" % (name, len(pos)))
    check(flat == [k for t in f for k in t], "%s.glb: indices match the OBJ "
          "faces" % name)
    check(names == ["skull", "jaw"] and all(tuple(m) == ident for m in ibm),
          "%s.glb: skin joints %s with identity inverse bind matrices"
          % (name, names))
    check(all(j[0] == r and tuple(w) == (1.0, 0.0, 0.0, 0.0)
              for j, w, r in zip(joints, weights, regions))
          and len(joints) == len(regions),
          "%s.glb: JOINTS_0/WEIGHTS_0 = weight 1 on 'jaw' for region 1, on "
          "'skull' for region 0" % name)


def check_seams(meshes_dir):
    """face_seams.obj welded by position must equal face.obj's lattice."""
    v0, f0 = read_obj_merged(os.path.join(meshes_dir, "face.obj"))
    v1, f1 = read_obj_merged(os.path.join(meshes_dir, "face_seams.obj"))
    _, r1 = read_regions(os.path.join(meshes_dir, "face_seams.regions"))
    check(len(r1) == len(v1), "face_seams.regions: one line per vertex")
    check(len(v1) > len(v0), "face_seams.obj has %d duplicated vertices"
          % (len(v1) - len(v0)))

    def lattice(v, f):
        key = {}
        ids = []
        for p in v:
            ids.append(key.setdefault(p, len(key)))
        edges = set()
        for t in f:
            for i in range(3):
                a, b = v[t[i]], v[t[(i + 1) % 3]]
                edges.add((min(a, b), max(a, b)))
        return len(key), edges
    n0, e0 = lattice(v0, f0)
    n1, e1 = lattice(v1, f1)
    check(n0 == len(v0), "face.obj has no two vertices at the same position")
    check(n0 == n1 and e0 == e1, "face_seams.obj welded by position gives "
          "face.obj's lattice (%d nodes, %d springs)" % (n1, len(e1)))



# ------------------------------------------------------------------- eyes
EYE_PARTS = ("pupil", "iris", "sclera")     # together the eyeball's sphere
CARUNCLE = "caruncle"                        # the lens in the medial corner
# The palpebral fissure seen from the front, against published adult means
# (assets/meshes/README.md, "Proportions"): intercanthal width en-en 31.4-40.6
# mm and fissure length ex-en 25.4-34.0 mm across the populations there, each
# range widened by 2.5 mm (about 1 SD) either side.
INTERCANTHAL_MM = (28.9, 43.1)
FISSURE_LENGTH_MM = (22.9, 36.5)


def weld(verts, faces):
    """Faces re-indexed onto unique positions (the eye's parts share their
    rims as duplicated vertices)."""
    index, out_v = {}, []
    remap = []
    for p in verts:
        if p not in index:
            index[p] = len(out_v)
            out_v.append(p)
        remap.append(index[p])
    return out_v, [tuple(remap[i] for i in f) for f in faces]


def check_eyes(meshes_dir):
    """eyes.obj: per eye (R = -X, L = +X) pupil, iris and sclera objects that
    together close an outward sphere, and a caruncle, a closed outward lens
    medial to it; returns {side: (centre, radius, caruncle triangles)}."""
    objects = {name: (v, f) for name, v, f in
               read_obj(os.path.join(meshes_dir, "eyes.obj"))}
    check(sorted(objects) == sorted("eye_%s_%s" % (s, k) for s in "RL"
                                    for k in EYE_PARTS + (CARUNCLE,)),
          "eyes.obj: objects eye_{R,L}_{pupil,iris,sclera,caruncle}")
    eyes = {}
    for side in "RL":
        verts, faces = [], []
        for part in EYE_PARTS:
            v, f = objects.get("eye_%s_%s" % (side, part), ([], []))
            base = len(verts)
            verts.extend(v)
            faces.extend(tuple(i + base for i in t) for t in f)
        wv, wf = weld(verts, faces)
        if not wv:
            check(False, "eye %s: has vertices" % side)
            continue
        c = tuple(sum(p[k] for p in wv) / len(wv) for k in range(3))
        lo, hi = min(p[2] for p in wv), max(p[2] for p in wv)
        c = (c[0], c[1], 0.5 * (lo + hi))     # the rings crowd at the poles
        radii = [norm(sub(p, c)) for p in wv]
        r = 0.5 * (min(radii) + max(radii))
        vol = signed_volume(wv, wf)
        check(is_closed_oriented(wf) and vol > 0.0,
              "eye %s: its three parts close an outward surface" % side)
        check(max(radii) - min(radii) < 2e-6 and 0.0115 <= r <= 0.0125,
              "eye %s: a sphere of radius %.2f mm (24 mm eyeball), centre "
              "(%.1f, %.1f, %.1f) mm" % (side, r * 1e3, c[0] * 1e3,
                                         c[1] * 1e3, c[2] * 1e3))
        check(abs(vol / (4.0 / 3.0 * math.pi * r ** 3) - 1.0) < 0.02,
              "eye %s: volume within 2 %% of the sphere's" % side)
        pupil = objects.get("eye_%s_pupil" % side, ([], []))[0]
        check(bool(pupil) and min(p[2] for p in pupil) > c[2] + 0.95 * r,
              "eye %s: the pupil looks forward (+Z)" % side)
        cv, cf = weld(*objects.get("eye_%s_%s" % (side, CARUNCLE), ([], [])))
        medial = bool(cv) and all(abs(p[0]) < abs(c[0]) for p in cv)
        check(bool(cf) and is_closed_oriented(cf) and signed_volume(cv, cf) > 0.0
              and medial, "eye %s: the caruncle is a closed outward surface "
              "medial to the eye's centre" % side)
        eyes[side] = (c, r, [(cv[a], cv[b], cv[k]) for a, b, k in cf])
    if len(eyes) == 2:
        (cr, _, _), (cl, _, _) = eyes["R"], eyes["L"]
        check(abs(cr[0] + cl[0]) < 1e-6 and abs(cr[1] - cl[1]) < 1e-6
              and abs(cr[2] - cl[2]) < 1e-6,
              "eyes: mirror images across x = 0")
        check(0.056 <= cl[0] - cr[0] <= 0.072,
              "eyes: interpupillary distance %.1f mm (adults 56-72 mm)"
              % ((cl[0] - cr[0]) * 1e3))
    return eyes


def check_eyes_in_head(meshes_dir, name, eyes, band=True):
    """Seen from the front (rays along -Z), each eye shows through its lids
    (the palpebral fissure) and is covered elsewhere: of the rays through the
    eyeball's disc, the share that meets the eye before the skin lies in
    15-60 %; the ray through the pupil's centre and at least 60 % of those
    through the iris meet the eye; none outside the disc's middle band
    (|dy| > 9 mm) does (band: head and head_fine; head_coarse's 10 mm cells
    cannot shape a 10 mm fissure that closely); and sclera (beyond the iris)
    shows on both sides of it, medial and lateral, on at least 8 rays (8 mm^2)
    each: with sclera on one side only an eye seems to look sideways, as the
    default head's eyes did before session 15 (4 medial rays; now 12)."""
    v, f = read_obj_merged(os.path.join(meshes_dir, name + ".obj"))
    for side, (c, r, _) in sorted(eyes.items()):
        near = [(v[a], v[b], v[c2]) for a, b, c2 in f
                if max(abs(v[k][0] - c[0]) for k in (a, b, c2)) < r + 0.01
                and max(abs(v[k][1] - c[1]) for k in (a, b, c2)) < r + 0.01]
        shown = total = iris_shown = iris_total = 0
        band_shown = sclera_medial = sclera_lateral = 0
        pupil_shown = False
        step = 0.001
        n = int(r / step)
        for i in range(-n, n + 1):
            for j in range(-n, n + 1):
                dx, dy = i * step, j * step
                rho2 = dx * dx + dy * dy
                if rho2 >= r * r:
                    continue
                z_eye = c[2] + math.sqrt(r * r - rho2)
                o = (c[0] + dx, c[1] + dy, c[2] - 0.05)
                t = outermost_hit(near, o, (0.0, 0.0, 1.0))
                z_skin = -1.0 if t is None else o[2] + t
                eye_first = z_eye > z_skin
                total += 1
                shown += eye_first
                if rho2 < (0.5 * r) ** 2:
                    iris_total += 1
                    iris_shown += eye_first
                if abs(dy) > 0.009:
                    band_shown += eye_first
                if eye_first and rho2 > (0.5 * r) ** 2:  # the iris: 6 mm
                    if dx * c[0] < 0.0:  # toward the nose
                        sclera_medial += 1
                    else:
                        sclera_lateral += 1
                if i == 0 and j == 0:
                    pupil_shown = eye_first
        share = shown / max(1, total)
        check(0.15 <= share <= 0.60,
              "%s: eye %s shows through its lids on %.0f %% of its disc "
              "from the front (15-60 %%)" % (name, side, 100.0 * share))
        check(pupil_shown and iris_shown >= 0.6 * iris_total,
              "%s: eye %s: pupil centre and %.0f %% of the iris uncovered "
              "(>= 60 %%)" % (name, side, 100.0 * iris_shown
                              / max(1, iris_total)))
        if band:
            check(band_shown == 0, "%s: eye %s covered by the lids above and "
                  "below the fissure (%d rays through)" % (name, side,
                                                           band_shown))
        check(min(sclera_medial, sclera_lateral) >= 8,
              "%s: eye %s shows sclera on both sides of the iris (%d rays "
              "medial, %d lateral; >= 8 each)" % (name, side, sclera_medial,
                                                  sclera_lateral))


def check_fissures(meshes_dir, name, eyes):
    """The palpebral fissures as a viewer sees them from the front: rays
    along -Z on a 0.5 mm grid round each eye, one showing the eye where the
    eyeball or the caruncle lies in front of the skin.  The canthi are the
    medial- and lateral-most such rays; the intercanthal width (en-en), the
    biocular width (ex-ex) and each fissure's length (ex-en) are checked
    against INTERCANTHAL_MM and FISSURE_LENGTH_MM, and each fissure's height
    is printed.  Returns {side: (en, ex)} in |x|, m."""
    v, f = read_obj_merged(os.path.join(meshes_dir, name + ".obj"))
    step = 0.0005
    canthi = {}
    for side, (c, r, caruncle) in sorted(eyes.items()):
        sx = 1.0 if c[0] > 0.0 else -1.0
        x_lo, x_hi = abs(c[0]) - 0.022, abs(c[0]) + 0.020
        near = [(v[a], v[b], v[k]) for a, b, k in f
                if all(x_lo - 0.002 < sx * v[q][0] < x_hi + 0.002
                       and abs(v[q][1] - c[1]) < r + 0.004 for q in (a, b, k))]
        shown = []
        for i in range(int(round(x_lo / step)), int(round(x_hi / step)) + 1):
            for j in range(-int(r / step), int(r / step) + 1):
                X, y = i * step, c[1] + j * step
                o = (sx * X, y, c[2] - 0.05)
                t_skin = outermost_hit(near, o, (0.0, 0.0, 1.0))
                t_car = outermost_hit(caruncle, o, (0.0, 0.0, 1.0))
                rho2 = (X - abs(c[0])) ** 2 + (y - c[1]) ** 2
                t_eye = 0.05 + math.sqrt(r * r - rho2) if rho2 < r * r else None
                t_shown = max(t for t in (t_car, t_eye, -1.0) if t is not None)
                if t_shown > 0.0 and (t_skin is None or t_shown > t_skin):
                    shown.append((X, y))
        if not check(bool(shown), "%s: eye %s shows from the front" % (name, side)):
            continue
        en, ex = min(p[0] for p in shown), max(p[0] for p in shown)
        columns = {}
        for X, y in shown:
            columns.setdefault(round(X / step), []).append(y)
        height = max(max(ys) - min(ys) + step for ys in columns.values())
        lo, hi = FISSURE_LENGTH_MM
        check(lo <= (ex - en) * 1e3 <= hi,
              "%s: eye %s's fissure from the front: %.1f mm long, en at %.1f "
              "and ex at %.1f mm from the midline, %.1f mm tall (length "
              "%.1f-%.1f mm)" % (name, side, (ex - en) * 1e3, en * 1e3,
                                 ex * 1e3, height * 1e3, lo, hi))
        canthi[side] = (en, ex)
    if len(canthi) == 2:
        en_en = canthi["R"][0] + canthi["L"][0]
        ex_ex = canthi["R"][1] + canthi["L"][1]
        lo, hi = INTERCANTHAL_MM
        check(lo <= en_en * 1e3 <= hi,
              "%s: intercanthal width en-en %.1f mm (%.1f-%.1f), biocular "
              "ex-ex %.1f mm" % (name, en_en * 1e3, lo, hi, ex_ex * 1e3))
    return canthi


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshes", default=os.path.join(HERE, "..", "assets",
                                                     "meshes"))
    ap.add_argument("--no-regen", action="store_true",
                    help="skip the byte-identity regeneration check")
    ap.add_argument("--full", action="store_true",
                    help="clearance of every face_fine vertex (default: "
                    "every 5th)")
    args = ap.parse_args()
    m = args.meshes
    if not args.no_regen:
        check_determinism(m, [])
    upper = check_teeth(os.path.join(m, "upper_teeth.obj"), "upper")
    lower = check_teeth(os.path.join(m, "lower_teeth.obj"), "lower")
    check_occlusion(upper, lower)
    mv, _ = check_bone(os.path.join(m, "mandible.obj"), condyles=True)
    sv, sf = check_bone(os.path.join(m, "skull.obj"))
    skull_grid = TriangleGrid([(sv[a], sv[b], sv[c]) for a, b, c in sf])
    lv, _ = read_obj_merged(os.path.join(m, "lower_teeth.obj"))
    gap = min(skull_grid.nearest(p)[0] for p in mv + lv)
    check(gap > 5e-4, "mandible and lower teeth clear of the skull at rest "
          "(min %.2f mm)" % (gap * 1e3))
    if os.path.exists(os.path.join(m, "face.obj")):
        grid = bone_grid(m)
        for name, stride in (("face_coarse", 1), ("face", 1),
                             ("face_fine", 1 if args.full else 5)):
            v, f, regions = check_face(m, name, grid, stride)
            check_glb(m, name, v, f, regions)
        check_seams(m)
    if os.path.exists(os.path.join(m, "head.obj")):
        grid = bone_grid(m)
        eyes = check_eyes(m)
        for name, stride in (("head_coarse", 1), ("head", 1),
                             ("head_fine", 1 if args.full else 5)):
            v, f, regions = check_face(m, name, grid, stride)
            check_glb(m, name, v, f, regions)
            check_landmark_depths(m, name)
            check_facial_heights(m, name)
            if name == "head":
                check_side_smoothness(m, name)
            check_eyes_in_head(m, name, eyes, band=name != "head_coarse")
            check_fissures(m, name, eyes)
    print("assets: %d passed, %d failed" % (len(PASSES), len(FAILURES)))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
