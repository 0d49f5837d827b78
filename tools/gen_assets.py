#!/usr/bin/env python3
"""Deterministic generator for jawsim's bone, teeth and face-skin meshes.

Pure Python 3 standard library.  Every run writes byte-identical files: all
geometry is computed from fixed constants (no randomness), iteration orders
are fixed, and numbers are written with fixed formats.

Frame (see assets/meshes/README.md): metres, +Y up, +Z forward (out of the
face), +X toward the subject's left (X = Y x Z, right-handed).  The origin is
the midpoint between the two condyle centres, which sit at (+-0.050, 0, 0); the
hinge axis is the X axis.

    python3 tools/gen_assets.py [--out assets/meshes] [--face-res N]
"""

import argparse
import json
import math
import os
import struct
import sys

# ----------------------------------------------------------------------------
# Key dimensions (metres).  Sources: /work/shared/reference/anatomy.md
# (bicondylar width ~10 cm, condyle to chin ~10-11 cm, soft tissue 5-15 mm)
# and common dental anatomy tables for crown sizes.
# ----------------------------------------------------------------------------
CONDYLE_X = 0.050            # condyle centres at (+-0.050, 0, 0)
Y_OCC = -0.036               # occlusal plane, 3.6 cm below the hinge axis
POSTERIOR_GAP_UM = 250       # upper/lower posterior tables 0.25 mm apart
OVERBITE_UM = 1500           # vertical overlap of the incisors
CANINE_OVERLAP_UM = 400      # vertical overlap of the canine cusp tips
LOWER_ARCH_Z0 = 0.0810       # lower incisor crown centre line at the midline
LOWER_ARCH_A = 0.00537       # depth(mm) = A * x(mm)^P  behind the incisors
LOWER_ARCH_P = 2.7
UPPER_OFFSET_ANT = 0.0031    # upper arch centre line outside the lower one
UPPER_OFFSET_POST = 0.0022   #   (anterior: overjet; posterior: buccal overlap)
INTERPROX_GAP = 0.0001       # 0.1 mm between neighbouring crowns

# Tooth crowns: (name, mesiodistal width W, buccolingual depth D, height H),
# in mm, from the midline backwards.  14 teeth per arch (no third molars).
UPPER_TEETH = [("I1", 8.6, 7.0, 10.0), ("I2", 6.8, 6.2, 9.0),
               ("C", 7.8, 8.0, 10.0), ("P1", 7.0, 9.0, 8.0),
               ("P2", 6.8, 9.0, 8.0), ("M1", 10.2, 11.0, 7.0),
               ("M2", 9.2, 10.5, 7.0)]
LOWER_TEETH = [("I1", 6.0, 6.0, 9.0), ("I2", 6.4, 6.3, 9.0),
               ("C", 7.0, 7.5, 10.0), ("P1", 7.0, 7.5, 8.0),
               ("P2", 7.2, 8.0, 8.0), ("M1", 11.0, 10.5, 7.5),
               ("M2", 10.5, 10.0, 7.5)]


# ----------------------------------------------------------------------------
# Small vector helpers (tuples of floats).
# ----------------------------------------------------------------------------
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def mul(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(dot(a, a))


def unit(a):
    n = norm(a)
    return (a[0] / n, a[1] / n, a[2] / n)


def lerp(a, b, t):
    return a + (b - a) * t


def lerp3(a, b, t):
    return (lerp(a[0], b[0], t), lerp(a[1], b[1], t), lerp(a[2], b[2], t))


def smoothstep(e0, e1, x):
    t = min(1.0, max(0.0, (x - e0) / (e1 - e0)))
    return t * t * (3.0 - 2.0 * t)


# ----------------------------------------------------------------------------
# Mesh container and writers.
# ----------------------------------------------------------------------------
class Mesh:
    """Vertices (float tuples) and triangles (0-based index triples)."""

    def __init__(self):
        self.v = []
        self.f = []

    def add_vertex(self, p):
        self.v.append(p)
        return len(self.v) - 1

    def append(self, other):
        base = len(self.v)
        self.v.extend(other.v)
        self.f.extend((a + base, b + base, c + base) for a, b, c in other.f)

    def signed_volume(self):
        vol = 0.0
        for a, b, c in self.f:
            vol += dot(self.v[a], cross(self.v[b], self.v[c]))
        return vol / 6.0

    def flip(self):
        self.f = [(a, c, b) for a, b, c in self.f]


def fmt(x):
    """Fixed 6-decimal format (micrometres), never '-0.000000'."""
    s = "%.6f" % x
    return "0.000000" if s == "-0.000000" else s


def fmt_um(n):
    """Exact metres text for an integer number of micrometres."""
    sign = "-" if n < 0 else ""
    n = abs(n)
    return "%s%d.%06d" % (sign, n // 1000000, n % 1000000)


def obj_text(objects, header):
    """objects: list of (name or None, Mesh).  Returns OBJ text (v/f only)."""
    out = ["# " + line for line in header] if header else []
    base = 1
    for name, mesh in objects:
        if name:
            out.append("o " + name)
        for p in mesh.v:
            if isinstance(p[0], int):
                out.append("v %s %s %s" % (fmt_um(p[0]), fmt_um(p[1]),
                                           fmt_um(p[2])))
            else:
                out.append("v %s %s %s" % (fmt(p[0]), fmt(p[1]), fmt(p[2])))
        for a, b, c in mesh.f:
            out.append("f %d %d %d" % (a + base, b + base, c + base))
        base += len(mesh.v)
    return "\n".join(out) + "\n"


def write_text(path, text):
    with open(path, "w", newline="\n") as fh:
        fh.write(text)


# ----------------------------------------------------------------------------
# Exact convex hull on integer (micrometre) points.
#
# The teeth must be exactly convex in the *written* file.  Rounding a convex
# float mesh to 6 decimals can push coplanar points slightly outside, so the
# points are rounded first and the hull is built with exact integer
# orientation tests (Python ints do not overflow).
# ----------------------------------------------------------------------------
def orient(a, b, c, d):
    """Six times the signed volume of (a,b,c,d): >0 if d is above abc."""
    abx, aby, abz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    acx, acy, acz = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    adx, ady, adz = d[0] - a[0], d[1] - a[1], d[2] - a[2]
    return (abx * (acy * adz - acz * ady) - aby * (acx * adz - acz * adx)
            + abz * (acx * ady - acy * adx))


def convex_hull(points):
    """Incremental hull.  Returns (vertices, faces) with outward CCW faces.

    Points strictly inside (or on a face plane but inside the hull) are
    dropped.  Vertices are returned in first-appearance order of the input.
    """
    pts = []
    seen = set()
    for p in points:
        if p not in seen:
            seen.add(p)
            pts.append(p)
    # Initial tetrahedron: extreme points, chosen deterministically.
    i0 = 0
    i1 = max(range(len(pts)), key=lambda i: sum((pts[i][k] - pts[i0][k]) ** 2
                                                for k in range(3)))

    def area2(i):
        u = [pts[i1][k] - pts[i0][k] for k in range(3)]
        w = [pts[i][k] - pts[i0][k] for k in range(3)]
        c = (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
             u[0] * w[1] - u[1] * w[0])
        return c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
    i2 = max(range(len(pts)), key=area2)
    i3 = max(range(len(pts)),
             key=lambda i: abs(orient(pts[i0], pts[i1], pts[i2], pts[i])))
    if orient(pts[i0], pts[i1], pts[i2], pts[i3]) == 0:
        raise ValueError("degenerate point set")
    if orient(pts[i0], pts[i1], pts[i2], pts[i3]) > 0:
        i1, i2 = i2, i1
    faces = {}          # face id -> (a, b, c), outward CCW
    edge_face = {}      # directed edge (a, b) -> face id
    next_id = [0]

    def add_face(a, b, c):
        fid = next_id[0]
        next_id[0] += 1
        faces[fid] = (a, b, c)
        for e in ((a, b), (b, c), (c, a)):
            edge_face[e] = fid

    def remove_face(fid):
        a, b, c = faces.pop(fid)
        for e in ((a, b), (b, c), (c, a)):
            if edge_face.get(e) == fid:
                del edge_face[e]

    add_face(i0, i1, i2)
    add_face(i0, i3, i1)
    add_face(i1, i3, i2)
    add_face(i2, i3, i0)
    for ip in range(len(pts)):
        if ip in (i0, i1, i2, i3):
            continue
        p = pts[ip]
        visible = [fid for fid, (a, b, c) in faces.items()
                   if orient(pts[a], pts[b], pts[c], p) > 0]
        if not visible:
            continue
        vis = set(visible)
        horizon = []
        for fid in visible:
            a, b, c = faces[fid]
            for e in ((a, b), (b, c), (c, a)):
                if edge_face.get((e[1], e[0])) not in vis:
                    horizon.append(e)
        for fid in visible:
            remove_face(fid)
        for a, b in horizon:
            add_face(a, b, ip)
    used = sorted({i for f in faces.values() for i in f})
    remap = {old: new for new, old in enumerate(used)}
    out_faces = sorted(tuple(remap[i] for i in f) for f in faces.values())
    # Rotate each face so its smallest index comes first (canonical order).
    canon = []
    for a, b, c in out_faces:
        m = min(a, b, c)
        while a != m:
            a, b, c = b, c, a
        canon.append((a, b, c))
    canon.sort()
    return [pts[i] for i in used], canon


# ----------------------------------------------------------------------------
# Dental arches.
# ----------------------------------------------------------------------------
class Arch:
    """A horizontal curve x >= 0 (left half) sampled densely, by arc length.

    Points are (x, z) pairs; the arch is mirrored for the subject's right.
    """

    def __init__(self, pts):
        self.pts = pts
        self.s = [0.0]
        for (x0, z0), (x1, z1) in zip(pts, pts[1:]):
            self.s.append(self.s[-1] + math.hypot(x1 - x0, z1 - z0))

    def at(self, s):
        """Point, unit tangent (pointing away from the midline) and unit
        outward normal (away from the arch's inside) at arc length s."""
        lo, hi = 0, len(self.s) - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if self.s[mid] <= s:
                lo = mid
            else:
                hi = mid
        t = (s - self.s[lo]) / (self.s[hi] - self.s[lo])
        (x0, z0), (x1, z1) = self.pts[lo], self.pts[hi]
        p = (lerp(x0, x1, t), lerp(z0, z1, t))
        tx, tz = x1 - x0, z1 - z0
        n = math.hypot(tx, tz)
        tx, tz = tx / n, tz / n
        # Tangent heads to +x and -z; the outward normal is (tz, -tx)
        # rotated so that it points to +z at the midline: (-tz, tx)...
        # At the midline the tangent is (1, 0); outward is (0, 1).
        nx, nz = -tz, tx
        return p, (tx, tz), (nx, nz)


def lower_arch():
    """Lower crown centre line: z = z0 - A*x^P (mm), a U-shaped power curve:
    flat across the incisors, turning into nearly straight molar segments."""
    pts = []
    for i in range(0, 6001):
        x_mm = i * 0.01
        depth_mm = LOWER_ARCH_A * x_mm ** LOWER_ARCH_P
        pts.append((x_mm / 1000.0, LOWER_ARCH_Z0 - depth_mm / 1000.0))
    return Arch(pts)


def upper_arch(low):
    """Upper crown centre line: the lower one pushed outward along its normal
    (overjet at the incisors, buccal overlap at the molars)."""
    pts = []
    for i, s in enumerate(low.s):
        if i % 5:
            continue
        (x, z), _, (nx, nz) = low.at(min(s, low.s[-1] - 1e-9))
        off = lerp(UPPER_OFFSET_ANT, UPPER_OFFSET_POST,
                   smoothstep(0.024, 0.036, s))
        pts.append((x + nx * off, z + nz * off))
    # The offset curve must start exactly on the midline.
    pts[0] = (0.0, pts[0][1])
    return Arch(pts)


# Crown shape profiles: rings at depth d (mm from the occlusal tip/table or
# incisal edge toward the gum) with half extents as fractions of W (mesio-
# distal) and D (bucco-lingual) and a bucco-lingual centre shift (fraction of
# D).  The convex hull of the rings is the crown.
PROFILES = {
    # chisel: thin incisal edge, thick cingulum near the gum
    "incisor": (2.5, [(0.0, 0.46, 0.09, 0.10), (1.0, 0.49, 0.17, 0.08),
                      (3.0, 0.50, 0.30, 0.04), (6.0, 0.48, 0.45, 0.0),
                      (None, 0.36, 0.42, 0.0)]),
    # pointed cusp
    "canine": (2.2, [(0.0, 0.10, 0.10, 0.0), (1.0, 0.28, 0.26, 0.0),
                     (2.5, 0.42, 0.40, 0.0), (4.5, 0.50, 0.48, 0.0),
                     (None, 0.38, 0.40, 0.0)]),
    # flat occlusal table (a convex hull cannot have cusps and fossae)
    "premolar": (2.6, [(0.0, 0.30, 0.32, 0.0), (0.6, 0.40, 0.42, 0.0),
                       (1.8, 0.48, 0.49, 0.0), (3.5, 0.50, 0.50, 0.0),
                       (None, 0.40, 0.42, 0.0)]),
    "molar": (3.5, [(0.0, 0.34, 0.34, 0.0), (0.6, 0.42, 0.42, 0.0),
                    (1.8, 0.48, 0.48, 0.0), (3.2, 0.50, 0.50, 0.0),
                    (None, 0.42, 0.43, 0.0)]),
}
RING_POINTS = 16


def tooth_kind(name):
    return {"I": "incisor", "C": "canine", "P": "premolar",
            "M": "molar"}[name[0]]


def tooth_tip_y_um(upper, kind):
    """Height (um) of the occlusal tip/table of a tooth.  Posterior tables
    sit POSTERIOR_GAP_UM apart around the occlusal plane; incisors and
    canines overlap vertically by OVERBITE_UM (upper in front)."""
    occ = round(Y_OCC * 1e6)
    if kind in ("premolar", "molar"):
        half = POSTERIOR_GAP_UM // 2
        return occ + half if upper else occ - half
    half = (OVERBITE_UM if kind == "incisor" else CANINE_OVERLAP_UM) // 2
    return occ - half if upper else occ + half


def tooth_points(upper, centre, tangent, normal, dims):
    """Ring points of one crown in world micrometres (integers)."""
    name, w, dpt, h = dims
    kind = tooth_kind(name)
    expo, rings = PROFILES[kind]
    tip_um = tooth_tip_y_um(upper, kind)
    toward_root = 1 if upper else -1      # +Y for upper teeth
    pts = []
    for depth, fm, fb, fc in rings:
        depth = h if depth is None else depth
        y_um = tip_um + toward_root * round(depth * 1000.0)
        for j in range(RING_POINTS):
            # Offset the ring angles by half a step so no point sits exactly
            # on a local axis (avoids exactly collinear triples).
            ang = 2.0 * math.pi * (j + 0.5) / RING_POINTS
            c, s = math.cos(ang), math.sin(ang)
            cm = math.copysign(abs(c) ** (2.0 / expo), c) * fm * w
            cb = (math.copysign(abs(s) ** (2.0 / expo), s) * fb + fc) * dpt
            x = centre[0] + (tangent[0] * cm + normal[0] * cb) / 1000.0
            z = centre[1] + (tangent[1] * cm + normal[1] * cb) / 1000.0
            pts.append((round(x * 1e6), y_um, round(z * 1e6)))
    return pts


def arch_placements(arch, table):
    """Left-side crowns placed by arc length from the midline:
    [(dims, centre (x, z), tangent, outward normal)]."""
    left = []
    s = INTERPROX_GAP / 2.0
    for dims in table:
        w = dims[1] / 1000.0
        centre, tangent, normal = arch.at(s + w / 2.0)
        s += w + INTERPROX_GAP
        left.append((dims, centre, tangent, normal))
    return left


def build_arch_teeth(upper, arch, table):
    """Hull meshes of one arch.  Returns a list of (object name, Mesh with
    integer um vertices), right side first, from the last molar to the
    midline and on to the left last molar."""
    prefix = "upper" if upper else "lower"
    left = arch_placements(arch, table)
    teeth = []
    for side in ("R", "L"):
        order = reversed(left) if side == "R" else left
        for dims, centre, tangent, normal in order:
            if side == "R":       # mirror x
                centre = (-centre[0], centre[1])
                tangent = (-tangent[0], tangent[1])
                normal = (-normal[0], normal[1])
            pts = tooth_points(upper, centre, tangent, normal, dims)
            verts, faces = convex_hull(pts)
            mesh = Mesh()
            mesh.v = verts
            mesh.f = faces
            teeth.append(("%s_%s_%s" % (prefix, side, dims[0]), mesh))
    return teeth


def tooth_layout():
    """Both arches, plus the per-tooth placement for the bones."""
    low = lower_arch()
    up = upper_arch(low)
    return low, up


# ----------------------------------------------------------------------------
# Mandible: a swept "ribbon" of cross-sections between a lower/posterior
# border curve and an upper/anterior border curve, plus two condyle heads.
# ----------------------------------------------------------------------------
MANDIBLE_RING = 20            # points around each cross-section
Y_ALVEOLAR_LOW = -0.0433      # lower alveolar crest (crowns sink 1 mm)
MENTON = (0.0, -0.080, 0.076)
MAND_PLANE_SLOPE = math.tan(math.radians(22.0))   # lower border vs horizontal
GONION = (0.0475, -0.056, 0.004)
CONDYLE_SEMI = (0.0095, 0.0055, 0.0045)           # x, y, z semi-axes


def lower_border_y(z):
    """Inferior border: the mandibular plane through menton, 20 deg to the
    horizontal, rising backwards to the gonion."""
    return MENTON[1] + MAND_PLANE_SLOPE * max(0.0, MENTON[2] - z)


def polyline_resample(pts, n):
    """n points evenly spaced by arc length along a 3-D polyline."""
    cum = [0.0]
    for a, b in zip(pts, pts[1:]):
        cum.append(cum[-1] + norm(sub(b, a)))
    out = []
    j = 0
    for i in range(n):
        s = cum[-1] * i / (n - 1)
        while j < len(pts) - 2 and cum[j + 1] < s:
            j += 1
        t = (s - cum[j]) / (cum[j + 1] - cum[j])
        out.append(lerp3(pts[j], pts[j + 1], min(1.0, max(0.0, t))))
    return out


def chaikin(pts, rounds):
    """Corner-cutting smoothing of an open polyline (keeps the end points)."""
    for _ in range(rounds):
        new = [pts[0]]
        for a, b in zip(pts, pts[1:]):
            new.append(lerp3(a, b, 0.25))
            new.append(lerp3(a, b, 0.75))
        new.append(pts[-1])
        pts = new
    return pts


def mandible_stations(low_arch):
    """Cross-section stations of the left half (x >= 0), from the symphysis
    to the condylar neck.  Each is (P_low, P_high, t_low, t_high):
    border points and full bone thickness at the two borders."""
    stations = []
    # Body: under the lower crown centre line, out to 6 mm behind M2.
    teeth_len = sum(t[1] for t in LOWER_TEETH) / 1000.0 + 0.001
    body_end = teeth_len + 0.006
    n_body = 26
    for i in range(n_body):
        s = body_end * i / (n_body - 1)
        (x, z), _, (nx, nz) = low_arch.at(s)
        f = s / body_end
        # lower border: menton 5 mm lingual of the incisor crowns, the
        # border flaring to 6 mm outside the molars.
        off_low = lerp(MENTON[2] - LOWER_ARCH_Z0, 0.006,
                       smoothstep(0.0, 0.65, f))
        off_low += 0.005 * smoothstep(0.6, 1.0, f)     # toward the ramus
        pl = (x + nx * off_low, 0.0, z + nz * off_low)
        pl = (pl[0], lower_border_y(pl[2]), pl[2])
        ph = (x, Y_ALVEOLAR_LOW, z)
        # thick base at the chin (mental protuberance), thin alveolar bone
        t_low = lerp(0.018, 0.012, smoothstep(0.0, 0.5, f))
        t_high = lerp(0.008, 0.011, smoothstep(0.3, 0.8, f))
        stations.append((pl, ph, t_low, t_high))
    # Ramus: the lower border runs back to the gonion and up the posterior
    # border; the upper border climbs the anterior border to the coronoid
    # tip, dips into the sigmoid notch and rises to the condylar neck.
    pl0, ph0 = stations[-1][0], stations[-1][1]
    low_path = [pl0, (0.0435, lower_border_y(0.020), 0.020),
                GONION, (0.0490, -0.040, -0.0030),
                (0.0495, -0.012, -0.0080), (0.0495, -0.001, -0.0035)]
    high_path = [ph0, (0.0355, -0.0405, 0.0340), (0.0420, -0.020, 0.0330),
                 (0.0450, -0.004, 0.0300), (0.0470, -0.0120, 0.0210),
                 (0.0480, -0.0170, 0.0140), (0.0490, -0.0100, 0.0060),
                 (0.0495, -0.001, 0.0035)]
    n_ramus = 34
    lows = polyline_resample(chaikin(low_path, 3), n_ramus)
    highs = polyline_resample(chaikin(high_path, 2), n_ramus)
    for i in range(1, n_ramus):
        f = i / (n_ramus - 1)
        t_low = lerp(0.011, 0.007, smoothstep(0.0, 0.4, f))
        t_high = lerp(0.010, 0.006, smoothstep(0.0, 0.35, f))
        t_high = lerp(t_high, 0.0065, smoothstep(0.75, 1.0, f))
        t_low = lerp(t_low, 0.0065, smoothstep(0.75, 1.0, f))
        stations.append((lows[i], highs[i], t_low, t_high))
    return stations


def section_ring(pl, ph, t_low, t_high, normal):
    """Closed cross-section: a squarish rounded outline spanning the border
    points, bulging by half the thickness to each side of the sheet."""
    seg = sub(ph, pl)
    ring = []
    e = 0.7   # < 1 makes the outline squarer than an ellipse
    for j in range(MANDIBLE_RING):
        ang = 2.0 * math.pi * j / MANDIBLE_RING
        c, s = math.cos(ang), math.sin(ang)
        lam = 0.5 * (1.0 - math.copysign(abs(c) ** e, c))
        half = 0.5 * lerp(t_low, t_high, lam)
        off = math.copysign(abs(s) ** e, s) * half
        ring.append(add(add(pl, mul(seg, lam)), mul(normal, off)))
    return ring


def station_normals(stations):
    """Sheet normals: perpendicular to each section and to the path of the
    section midpoints, pointing out of the horseshoe."""
    mids = [lerp3(pl, ph, 0.5) for pl, ph, _, _ in stations]
    normals = []
    for i, (pl, ph, _, _) in enumerate(stations):
        a = mids[max(0, i - 1)]
        b = mids[min(len(mids) - 1, i + 1)]
        tangent = sub(b, a)
        if i == 0:   # symphysis: path runs along +x
            tangent = (1.0, 0.0, 0.0)
        n = unit(cross(tangent, sub(ph, pl)))
        hint = (mids[i][0], 0.0, mids[i][2] - 0.03)
        if dot(n, hint) < 0.0:
            n = mul(n, -1.0)
        # keep the normal perpendicular to the section segment
        seg = unit(sub(ph, pl))
        n = unit(sub(n, mul(seg, dot(n, seg))))
        normals.append(n)
    return normals


def tube_mesh(rings, cap_start=True, cap_end=True):
    """Triangulate a sequence of equal-size rings into a closed tube."""
    mesh = Mesh()
    m = len(rings[0])
    for ring in rings:
        for p in ring:
            mesh.add_vertex(p)
    for i in range(len(rings) - 1):
        for j in range(m):
            a = i * m + j
            b = i * m + (j + 1) % m
            c = (i + 1) * m + j
            d = (i + 1) * m + (j + 1) % m
            mesh.f.append((a, b, d))
            mesh.f.append((a, d, c))
    for cap, idx in ((cap_start, 0), (cap_end, len(rings) - 1)):
        if not cap:
            continue
        ring = rings[idx]
        centre = mul(
            (sum(p[0] for p in ring), sum(p[1] for p in ring),
             sum(p[2] for p in ring)), 1.0 / m)
        ci = mesh.add_vertex(centre)
        for j in range(m):
            a = idx * m + j
            b = idx * m + (j + 1) % m
            if idx == 0:
                mesh.f.append((ci, b, a))
            else:
                mesh.f.append((ci, a, b))
    return mesh


def ellipsoid_mesh(centre, semi, n_lat=10, n_lon=16):
    """UV ellipsoid, poles on the local y axis, outward winding."""
    mesh = Mesh()
    top = mesh.add_vertex((centre[0], centre[1] + semi[1], centre[2]))
    for i in range(1, n_lat):
        th = math.pi * i / n_lat
        for j in range(n_lon):
            ph = 2.0 * math.pi * j / n_lon
            mesh.add_vertex((centre[0] + semi[0] * math.sin(th) * math.cos(ph),
                             centre[1] + semi[1] * math.cos(th),
                             centre[2] + semi[2] * math.sin(th) * math.sin(ph)))
    bot = mesh.add_vertex((centre[0], centre[1] - semi[1], centre[2]))

    def ring(i, j):
        return 1 + (i - 1) * n_lon + j % n_lon
    for j in range(n_lon):
        mesh.f.append((top, ring(1, j + 1), ring(1, j)))
        mesh.f.append((bot, ring(n_lat - 1, j), ring(n_lat - 1, j + 1)))
    for i in range(1, n_lat - 1):
        for j in range(n_lon):
            a, b = ring(i, j), ring(i, j + 1)
            c, d = ring(i + 1, j), ring(i + 1, j + 1)
            mesh.f.append((a, b, d))
            mesh.f.append((a, d, c))
    return mesh


def orient_shell(mesh, inside):
    """Flip a single closed shell so that it winds outward about a point."""
    vol = 0.0
    for a, b, c in mesh.f:
        vol += dot(sub(mesh.v[a], inside),
                   cross(sub(mesh.v[b], inside), sub(mesh.v[c], inside)))
    if vol < 0.0:
        mesh.flip()
    return mesh


def build_mandible(low_arch):
    """Mandible = ribbon body/rami + two condyle heads (overlapping shells)."""
    left = mandible_stations(low_arch)
    normals = station_normals(left)
    left_rings = [section_ring(pl, ph, tl, th, n)
                  for (pl, ph, tl, th), n in zip(left, normals)]

    def mirror(p):
        return (-p[0], p[1], p[2])
    # Right half: mirrored stations, from the right condyle to the symphysis.
    right_rings = [[mirror(p) for p in ring] for ring in left_rings[1:]]
    right_rings.reverse()
    rings = right_rings + left_rings
    body = tube_mesh(rings)
    if body.signed_volume() < 0.0:     # one closed shell: fix its winding
        body.flip()
    mesh = Mesh()
    mesh.append(body)
    for sx in (-1.0, 1.0):
        centre = (sx * CONDYLE_X, 0.0, 0.0)
        cond = orient_shell(ellipsoid_mesh(centre, CONDYLE_SEMI, 8, 14),
                            centre)
        mesh.append(cond)
    return mesh


# ----------------------------------------------------------------------------
# Skull: one closed star-shaped shell about SKULL_CENTRE.  Along each
# direction the radius is the smooth maximum of the far ray intersections with
# a set of ellipsoids (cranium, maxilla, cheek bones, zygomatic arches, joint
# eminences, nose, alveolar bone over every upper tooth), minus shallow dents
# for the orbits.  A radial function cannot fold over itself, so the shell is
# always a closed 2-manifold.
# ----------------------------------------------------------------------------
SKULL_CENTRE = (0.0, 0.045, -0.008)
# Cranium: octant-wise semi-axes (x, +y, -y, +z, -z).
CRANIUM_SEMI = (0.071, 0.077, 0.048, 0.092, 0.098)
SKULL_CUBE_N = 20            # cube-sphere subdivisions per face edge


class Ellipsoid:
    """Oriented ellipsoid: centre, orthonormal axes, semi-axis lengths."""

    def __init__(self, centre, semi, axes=None, blend=0.004):
        self.c = centre
        self.s = semi
        self.axes = axes or ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0),
                             (0.0, 0.0, 1.0))
        self.blend = blend

    def radial(self, o, d):
        """Continuous 'far hit' radius along the ray o + t d.

        Inside the silhouette this is the far intersection t* + H sqrt(1-rho^2)
        (t*: closest approach, rho: its normalised distance from the centre,
        H: half chord through the centre).  Near and beyond the silhouette
        (rho > RHO0) the profile continues along its tangent and goes
        negative, so a primitive fades out smoothly instead of leaving a
        radial step where it stops being hit.  None if behind the origin.
        """
        q = sub(o, self.c)
        qs = [dot(q, u) / s for u, s in zip(self.axes, self.s)]
        ds = [dot(d, u) / s for u, s in zip(self.axes, self.s)]
        a = sum(x * x for x in ds)
        t_star = -sum(x * y for x, y in zip(qs, ds)) / a
        if t_star <= 0.0:
            return None
        rho = math.sqrt(max(0.0, sum((x + t_star * y) ** 2
                                     for x, y in zip(qs, ds))))
        half = 1.0 / math.sqrt(a)
        if rho <= RHO0:
            g = math.sqrt(1.0 - rho * rho)
        else:
            g0 = math.sqrt(1.0 - RHO0 * RHO0)
            g = g0 - RHO0 / g0 * (rho - RHO0)
        return t_star + half * g


RHO0 = 0.85


def axes_from(forward, up):
    """Orthonormal (side, up, forward) axes from two rough directions."""
    f = unit(forward)
    u = unit(sub(up, mul(f, dot(up, f))))
    return (cross(u, f), u, f)


def skull_primitives(up_arch):
    prims = []

    def pair(centre, semi, blend=0.004, axes=None):
        for sx in (-1.0, 1.0):
            ax = axes
            if axes is not None and sx < 0:
                ax = tuple((-a[0], a[1], a[2]) for a in axes)
                ax = (mul(ax[0], -1.0), ax[1], ax[2])   # keep right-handed
            prims.append(Ellipsoid((sx * centre[0], centre[1], centre[2]),
                                   semi, ax, blend))
    # maxilla body with the palate as its lower surface
    prims.append(Ellipsoid((0.0, 0.012, 0.050), (0.040, 0.030, 0.036)))
    # cheek bones (malar eminences) and zygomatic arches
    pair((0.046, 0.014, 0.058), (0.013, 0.014, 0.017))
    pair((0.060, 0.012, 0.022), (0.0065, 0.0065, 0.036), 0.003)
    # glenoid (mandibular) fossa: articular eminence in front of the condyle
    # and the postglenoid process behind it; the condyle sits between them
    pair((0.050, 0.0065, 0.0125), (0.011, 0.0065, 0.0055), 0.002)
    pair((0.050, 0.0080, -0.0110), (0.010, 0.0060, 0.0045), 0.002)
    # zygomatic buttress: the maxilla's lateral wall from the cheek bone
    # down to the molar alveolus
    pair((0.041, -0.006, 0.050), (0.007, 0.016, 0.010))
    # mastoid processes
    pair((0.048, 0.000, -0.030), (0.008, 0.014, 0.010))
    # nose: nasal bones + cartilage ridge, and the alar base
    ridge = axes_from((0.0, -0.032, 0.014), (0.0, 0.014, 0.032))
    ridge = (ridge[0], ridge[2], ridge[1])   # long axis = second semi-axis
    prims.append(Ellipsoid((0.0, 0.020, 0.097), (0.0075, 0.0185, 0.0085),
                           (ridge[0], ridge[1], cross(ridge[0], ridge[1])),
                           0.003))
    prims.append(Ellipsoid((0.0, 0.005, 0.090), (0.016, 0.008, 0.011)))
    # alveolar bone over each upper crown (root eminences)
    for dims, (x, z), (tx, tz), (nx, nz) in arch_placements(up_arch,
                                                             UPPER_TEETH):
        kind = tooth_kind(dims[0])
        cerv = (tooth_tip_y_um(True, kind) + dims[3] * 1000.0) / 1e6
        # long mesiodistally so neighbours merge into one alveolar ridge
        semi = (dims[1] / 2000.0 + 0.0020, 0.0065, dims[2] / 2000.0 + 0.0008)
        for sx in (-1.0, 1.0):
            axes = ((sx * tx, 0.0, tz), (0.0, 1.0, 0.0), (sx * nx, 0.0, nz))
            # y centre: the bone edge 1 mm below the crown's cervical line
            centre = (sx * x, cerv - 0.001 + semi[1], z)
            prims.append(Ellipsoid(centre, semi, axes, 0.004))
    return prims


# Directional bumps (target point, radial height, angular radius): negative for
# the orbits, positive for the brow ridges.  A bump in direction space follows
# the cranium's curvature, which an added ellipsoid would not.
DIR_BUMPS = ([((sx * 0.033, 0.030, 0.086), -0.009, math.radians(14.0))
              for sx in (-1.0, 1.0)]
             + [((sx * 0.030, 0.053, 0.086), 0.0035, math.radians(16.0))
                for sx in (-1.0, 1.0)])


def smooth_max(a, b, k):
    h = max(k - abs(a - b), 0.0) / k
    return max(a, b) + h * h * k * 0.25


def cranium_radius(d):
    """Octant-wise ellipsoid; below the equator the vertical term has a
    higher exponent, so the temporal walls stay upright before turning into
    the flat skull base (an ellipsoid there reads as a hat brim)."""
    ax, ayp, ayn, azp, azn = CRANIUM_SEMI
    az = azp if d[2] >= 0.0 else azn
    h2 = (d[0] / ax) ** 2 + (d[2] / az) ** 2
    if d[1] >= 0.0:
        return 1.0 / math.sqrt(h2 + (d[1] / ayp) ** 2)
    e = 3.0
    return 1.0 / (h2 ** (e / 2.0) + abs(d[1] / ayn) ** e) ** (1.0 / e)


# Glenoid fossae: dents of the cranial base above the condyles, applied to
# the cranium before the articular eminences are added around them.
FOSSAE = [((sx * CONDYLE_X, 0.0, 0.0), -0.0085, math.radians(16.0))
          for sx in (-1.0, 1.0)]


def bump_sum(d, bumps):
    total = 0.0
    for target, height, width in bumps:
        c = dot(d, unit(sub(target, SKULL_CENTRE)))
        ang = math.acos(max(-1.0, min(1.0, c)))
        if ang < width:
            u = ang / width
            total += height * (1.0 - u * u) ** 2
    return total


def skull_radius(d, prims):
    """Radius of the skull surface along unit direction d from the centre."""
    r = cranium_radius(d) + bump_sum(d, FOSSAE)
    for p in prims:
        t = p.radial(SKULL_CENTRE, d)
        if t is not None:
            r = smooth_max(r, t, p.blend)
    return r + bump_sum(d, DIR_BUMPS)


def cube_sphere(n):
    """Unit directions of a cube-sphere (tan-warped for evenness) and its
    triangles, wound counter-clockwise seen from outside."""
    index = {}
    dirs = []
    faces = []

    def vid(key):
        if key not in index:
            index[key] = len(dirs)
            w = [math.tan(k / n * math.pi / 4.0) for k in key]
            dirs.append(unit(tuple(w)))
        return index[key]
    # each cube face: fixed axis a with sign sg, spanned by axes b, c chosen
    # so that (b, c, sg * a) is right-handed -> CCW seen from outside
    for a in range(3):
        for sg in (1, -1):
            b, c = (a + 1) % 3, (a + 2) % 3
            if sg < 0:
                b, c = c, b
            for i in range(-n, n, 2):
                for j in range(-n, n, 2):
                    def key(ii, jj):
                        k = [0, 0, 0]
                        k[a] = sg * n
                        k[b] = ii
                        k[c] = jj
                        return tuple(k)
                    p00 = vid(key(i, j))
                    p10 = vid(key(i + 2, j))
                    p01 = vid(key(i, j + 2))
                    p11 = vid(key(i + 2, j + 2))
                    faces.append((p00, p10, p11))
                    faces.append((p00, p11, p01))
    return dirs, faces


def build_skull(up_arch):
    prims = skull_primitives(up_arch)
    dirs, faces = cube_sphere(SKULL_CUBE_N)
    mesh = Mesh()
    for d in dirs:
        mesh.add_vertex(add(SKULL_CENTRE, mul(d, skull_radius(d, prims))))
    mesh.f = faces
    return mesh, prims


# ----------------------------------------------------------------------------
# Face skin: an open sheet over a (theta, phi) grid of rays from FACE_CENTRE.
#
# FACE_CENTRE sits on the mid-sagittal plane at the height of the mouth slit,
# so the grid row phi = 0 is a horizontal line through the lips: it becomes the
# mouth slit, cut between the two corners.  Along each ray the outermost hit
# on the bones and teeth (ray cast on the generated meshes) gives the bone
# envelope; it is smoothed, and the skin sits a soft-tissue thickness t(theta,
# phi) outside it, t divided by the cosine of the ray/envelope-normal angle so
# that the offset is measured along the normal.  Facial features (brows, lids,
# nose, lips) are shapes of t.
# ----------------------------------------------------------------------------
FACE_CENTRE = (0.0, -0.035, 0.0)       # theta = azimuth from +Z toward +X,
                                       # phi = elevation above the XZ plane
BASE_STEP = 1.0                        # envelope sampling (degrees)
BASE_THETA = 100.0                     # envelope grid half width (degrees)
BASE_PHI = (-50.0, 72.0)
HEAD_BASE_PHI = (-78.0, 90.0)          # head: full circle in theta (periodic)
FACE_THETA = 85.0                      # sheet: |theta| <= 85 deg (to the ears)
FACE_PHI_TOP = 57.0                    # forehead, near the hairline; on the
                                       # head the scalp cap closes it above
NECK_CUT_Y = -0.110                    # the neck is cut by this plane
# Neck: a vertical elliptic cylinder (skin surface), semi-axes x / z about
# (0, ., NECK_Z): 11.4 x 11.2 cm, circumference 35.6 cm (adult necks are
# about 34-40 cm round).  Under the jaw: an ellipsoid of soft tissue (the
# floor of the mouth and the submandibular glands) that the skin drapes from
# the chin to the throat.
NECK_SEMI = (0.057, 0.056)
NECK_Z = -0.026
NECK_TOP_Y = 0.0
SUBMANDIBULAR = ((0.0, -0.074, 0.020), (0.050, 0.030, 0.060))
MOUTH_CORNER = 17.0                    # mouth corners at theta = +-17 deg
LIP_GAP = 0.0001                       # lip rows 0.1 mm above/below the slit
SUBMENTAL_PART = 0.9                   # head: parting under the chin, this
SUBMENTAL_THETA = 30.0                 #   far down the neck rows, tapering
#                                        off from here to the rami (deg)
PART_EAR = 14.0                        # parting line elevation at the ears
FACE_RES = {"face_coarse": 35, "face": 67, "face_fine": 193}
HEAD_RES = {"head_coarse": 35, "head": 67, "head_fine": 193}


def face_phi_bottom(theta):
    """Lower edge of the sheet: under the chin in front, just under the jaw
    line at the sides (the mandible's lower border rises toward the gonion)."""
    return -35.0 + 8.0 * smoothstep(20.0, 75.0, abs(theta))


def ray_dir(theta, phi):
    t, p = math.radians(theta), math.radians(phi)
    return (math.cos(p) * math.sin(t), math.sin(p), math.cos(p) * math.cos(t))


def angles_of(point):
    x, y, z = sub(point, FACE_CENTRE)
    return (math.degrees(math.atan2(x, z)),
            math.degrees(math.atan2(y, math.hypot(x, z))))


def ray_triangle(o, d, a, b, c):
    """Moller-Trumbore: ray parameter t of the hit, or None."""
    e1, e2 = sub(b, a), sub(c, a)
    pv = cross(d, e2)
    det = dot(e1, pv)
    if abs(det) < 1e-18:
        return None
    inv = 1.0 / det
    tv = sub(o, a)
    u = dot(tv, pv) * inv
    if u < 0.0 or u > 1.0:
        return None
    qv = cross(tv, e1)
    v = dot(d, qv) * inv
    if v < 0.0 or u + v > 1.0:
        return None
    t = dot(e2, qv) * inv
    return t if t > 0.0 else None


def bone_triangles(bones):
    tris = []
    for mesh in bones:
        for a, b, c in mesh.f:
            tris.append((mesh.v[a], mesh.v[b], mesh.v[c]))
    return tris


def as_float_mesh(mesh):
    out = Mesh()
    out.v = [tuple(c / 1e6 for c in p) if isinstance(p[0], int) else p
             for p in mesh.v]
    out.f = mesh.f
    return out


class Grid:
    """Regular (theta, phi) grid of floats, row-major by phi."""

    def __init__(self, t0, p0, step, nt, np_, fill=None, wrap=False):
        self.t0, self.p0, self.step, self.nt, self.np = t0, p0, step, nt, np_
        self.wrap = wrap          # theta periodic: column nt is column 0
        self.val = [[fill] * nt for _ in range(np_)]

    def col(self, i):
        """Column index i, wrapped (periodic theta) or clamped."""
        if self.wrap:
            return i % self.nt
        return min(self.nt - 1, max(0, i))

    def angles(self, i, j):
        return self.t0 + i * self.step, self.p0 + j * self.step

    def sample(self, theta, phi):
        """Bicubic (Catmull-Rom) interpolation, clamped at the borders."""
        x = (theta - self.t0) / self.step
        y = (phi - self.p0) / self.step
        ix, iy = int(math.floor(x)), int(math.floor(y))
        fx, fy = x - ix, y - iy

        def w(f):
            return (((-f + 2.0) * f - 1.0) * f * 0.5,
                    ((3.0 * f - 5.0) * f * f + 2.0) * 0.5,
                    ((-3.0 * f + 4.0) * f + 1.0) * f * 0.5,
                    (f - 1.0) * f * f * 0.5)
        wx, wy = w(fx), w(fy)
        total = 0.0
        for a in range(4):
            jj = min(self.np - 1, max(0, iy - 1 + a))
            row = self.val[jj]
            acc = 0.0
            for b in range(4):
                acc += wx[b] * row[self.col(ix - 1 + b)]
            total += wy[a] * acc
        return total


def bone_envelope(bones):
    """Outermost ray hit radius on the bones over the base grid, holes
    filled by diffusion, then smoothed."""
    nt = int(round(2 * BASE_THETA / BASE_STEP)) + 1
    np_ = int(round((BASE_PHI[1] - BASE_PHI[0]) / BASE_STEP)) + 1
    grid = Grid(-BASE_THETA, BASE_PHI[0], BASE_STEP, nt, np_)
    # Bin triangles by the grid nodes their angular box covers.
    bins = {}
    for k, (a, b, c) in enumerate(bone_triangles(bones)):
        ang = [angles_of(p) for p in (a, b, c)]
        ts = [q[0] for q in ang]
        ps = [q[1] for q in ang]
        if max(ts) - min(ts) > 180.0:
            continue                      # behind the head, across the seam
        margin = 0.6
        i0 = max(0, int(math.floor((min(ts) - margin + BASE_THETA)
                                   / BASE_STEP)))
        i1 = min(nt - 1, int(math.ceil((max(ts) + margin + BASE_THETA)
                                       / BASE_STEP)))
        j0 = max(0, int(math.floor((min(ps) - margin - BASE_PHI[0])
                                   / BASE_STEP)))
        j1 = min(np_ - 1, int(math.ceil((max(ps) + margin - BASE_PHI[0])
                                        / BASE_STEP)))
        for j in range(j0, j1 + 1):
            for i in range(i0, i1 + 1):
                bins.setdefault((i, j), []).append((a, b, c))
    for j in range(np_):
        for i in range(nt):
            d = ray_dir(*grid.angles(i, j))
            best = None
            for a, b, c in bins.get((i, j), ()):
                t = ray_triangle(FACE_CENTRE, d, a, b, c)
                if t is not None and (best is None or t > best):
                    best = t
            grid.val[j][i] = best
    fill_holes(grid)
    # Skin drapes over hollows narrower than a few centimetres (under the
    # zygomatic arches, between the teeth and the cheek bones): a grey-scale
    # morphological closing of the radius field (never moves inward of the
    # bone), then smoothing.
    close_grid(grid, ENVELOPE_CLOSING)
    limit_vertical_slope(grid, ENVELOPE_MAX_SLOPE_DEG)
    upper_smooth(grid, ENVELOPE_SMOOTH_ROUNDS, ENVELOPE_SMOOTH_PASSES)
    for _ in range(ENVELOPE_FINAL_PASSES):
        smooth_grid(grid)
    return grid




def head_envelope(bones):
    """Outermost ray hit radius on the bones over the base grid, holes
    filled by diffusion, then smoothed."""
    nt = int(round(360.0 / BASE_STEP))
    np_ = int(round((HEAD_BASE_PHI[1] - HEAD_BASE_PHI[0]) / BASE_STEP)) + 1
    grid = Grid(-180.0, HEAD_BASE_PHI[0], BASE_STEP, nt, np_, wrap=True)
    # Bin triangles by the grid nodes their angular box covers (theta
    # periodic: a box across the back seam is unwrapped; one round the pole
    # covers every column of its rows).
    bins = {}
    for k, (a, b, c) in enumerate(bone_triangles(bones)):
        ang = [angles_of(p) for p in (a, b, c)]
        ts = [q[0] for q in ang]
        ps = [q[1] for q in ang]
        if max(ts) - min(ts) > 180.0:
            ts = [t + 360.0 if t < 0.0 else t for t in ts]
        margin = 0.6
        if max(ts) - min(ts) > 180.0 or max(ps) > 88.0:
            cols = range(nt)
        else:
            i0 = int(math.floor((min(ts) - margin + 180.0) / BASE_STEP))
            i1 = int(math.ceil((max(ts) + margin + 180.0) / BASE_STEP))
            cols = [i % nt for i in range(i0, i1 + 1)]
        j0 = max(0, int(math.floor((min(ps) - margin - HEAD_BASE_PHI[0])
                                   / BASE_STEP)))
        j1 = min(np_ - 1, int(math.ceil((max(ps) + margin - HEAD_BASE_PHI[0])
                                        / BASE_STEP)))
        for j in range(j0, j1 + 1):
            for i in cols:
                bins.setdefault((i, j), []).append((a, b, c))
    for j in range(np_):
        for i in range(nt):
            theta, phi = grid.angles(i, j)
            d = ray_dir(theta, phi)
            # the neck and the tissue under the jaw: skin surfaces, stored
            # as the envelope they would be a base thickness outside of
            best = soft_neck_radius(d) - TISSUE_BASE
            for a, b, c in bins.get((i, j), ()):
                t = ray_triangle(FACE_CENTRE, d, a, b, c)
                if t is not None and t > best:
                    best = t
            grid.val[j][i] = best
    # Skin drapes over hollows narrower than a few centimetres (under the
    # zygomatic arches, between the teeth and the cheek bones): a grey-scale
    # morphological closing of the radius field (never moves inward of the
    # bone), then smoothing.
    close_grid(grid, ENVELOPE_CLOSING)
    limit_vertical_slope(grid, ENVELOPE_MAX_SLOPE_DEG)
    limit_slope_round_back(grid)
    limit_cheek_slope(grid)
    upper_smooth(grid, ENVELOPE_SMOOTH_ROUNDS, ENVELOPE_SMOOTH_PASSES)
    for _ in range(ENVELOPE_FINAL_PASSES):
        smooth_grid(grid)
    return grid


TISSUE_BASE = 0.006


def ray_ellipsoid_far(o, d, c, semi):
    """Far intersection parameter of the ray o + t d with an ellipsoid, or 0."""
    q = [(o[k] - c[k]) / semi[k] for k in range(3)]
    e = [d[k] / semi[k] for k in range(3)]
    a2, b2, c2 = dot(e, e), 2.0 * dot(q, e), dot(q, q) - 1.0
    disc = b2 * b2 - 4.0 * a2 * c2
    if a2 <= 0.0 or disc < 0.0:
        return 0.0
    return max(0.0, (-b2 + math.sqrt(disc)) / (2.0 * a2))


def soft_neck_radius(d):
    """Skin radius along d (from FACE_CENTRE) of the neck cylinder and the
    tissue under the jaw: the farther of the two surfaces."""
    o = FACE_CENTRE
    # cylinder: (x / a)^2 + ((z - z0) / b)^2 = 1, any y
    a, b = NECK_SEMI
    ex, ez = d[0] / a, d[2] / b
    qx, qz = o[0] / a, (o[2] - NECK_Z) / b
    aa = ex * ex + ez * ez
    t_neck = 0.0
    if aa > 1e-12:
        bb = 2.0 * (qx * ex + qz * ez)
        cc = qx * qx + qz * qz - 1.0
        t_neck = (-bb + math.sqrt(bb * bb - 4.0 * aa * cc)) / (2.0 * aa)
    # the neck ends at y = 0 (the level of the nuchal lines, where its
    # muscles meet the occiput): above, the head takes over
    if o[1] + t_neck * d[1] > NECK_TOP_Y:
        t_neck = 0.0
    t_sub = ray_ellipsoid_far(o, d, SUBMANDIBULAR[0], SUBMANDIBULAR[1])
    return max(t_neck, t_sub, TISSUE_BASE + 0.001)


def upper_smooth(grid, rounds, passes):
    """Smooth without sinking below the bone: repeat 'take the max with the
    unsmoothed field, then smooth', so narrow ridges (nose, chin) keep their
    height instead of being flattened into the skin's thickness."""
    raw = [row[:] for row in grid.val]
    for r in range(rounds):
        if r:
            grid.val = [[max(a, b) for a, b in zip(row, rrow)]
                        for row, rrow in zip(grid.val, raw)]
        for _ in range(passes):
            smooth_grid(grid)


ENVELOPE_SMOOTH_PASSES = 3
ENVELOPE_SMOOTH_ROUNDS = 4
ENVELOPE_FINAL_PASSES = 3
ENVELOPE_CLOSING = 4           # half window of the closing (grid cells)


ENVELOPE_MAX_SLOPE_DEG = 70.0


def limit_vertical_slope(grid, max_deg):
    """Raise the radius field so that, going up or down a column, the
    surface is never steeper than max_deg to the sphere about FACE_CENTRE:
    skin hangs from a ledge (the zygomatic arch over the ramus, the brow over
    the orbit) as a slope instead of following the bone round the corner."""
    lam = math.tan(math.radians(max_deg)) * math.radians(grid.step)
    reach = int(1.0 / lam) + 1
    out = [row[:] for row in grid.val]
    for i in range(grid.nt):
        col = [grid.val[j][i] for j in range(grid.np)]
        for j in range(grid.np):
            best = col[j]
            for k in range(1, reach):
                for jj in (j - k, j + k):
                    if 0 <= jj < grid.np:
                        best = max(best, col[jj] * (1.0 - lam * k))
            out[j][i] = best
    grid.val = out


NAPE_MAX_SLOPE_DEG = 50.0


def raise_to_slope(grid, max_deg, weight, sideways):
    """The raising of limit_vertical_slope with max_deg, hanging only from
    the rows above (and, with sideways, from the columns either side),
    blended in by weight(theta, phi) in 0..1: a node moves the fraction w of
    the way up to the highest radius the slope allows below its neighbours."""
    lam = math.tan(math.radians(max_deg)) * math.radians(grid.step)
    reach = int(1.0 / lam) + 1
    out = [row[:] for row in grid.val]
    for j in range(grid.np):
        for i in range(grid.nt):
            w = weight(*grid.angles(i, j))
            if w <= 0.0:
                continue
            best = grid.val[j][i]
            for k in range(1, reach):
                f = 1.0 - lam * k
                if j + k < grid.np:            # hangs from what is above
                    best = max(best, grid.val[j + k][i] * f)
                if sideways:
                    for ii in (i - k, i + k):
                        best = max(best, grid.val[j][grid.col(ii)] * f)
            out[j][i] = grid.val[j][i] + w * (best - grid.val[j][i])
    grid.val = out


def limit_slope_round_back(grid):
    """Below the ears and behind them the skin does not follow the bone's
    ledges at all: from the occiput and the mastoids it falls to the neck in
    a gentle fillet.  raise_to_slope with a shallower angle than
    limit_vertical_slope, in both grid directions, and only below the
    hinge axis (phi < 20 deg) and behind the ramus (|theta| > 80 deg).
    Only rows above raise a row (the neck's radius grows downward as
    1 / cos(phi) and must not lift the head). At 35 deg (until session 13)
    the fillet stood out of the head as a roll round the back, at the
    height of the ear lobes, above the neck: seen in profile a ring; at
    50 deg the occiput curves into the nape."""
    raise_to_slope(grid, NAPE_MAX_SLOPE_DEG,
                   lambda theta, phi: smoothstep(80.0, 100.0, abs(theta))
                   * (1.0 - smoothstep(5.0, 20.0, phi)), sideways=True)


CHEEK_MAX_SLOPE_DEG = 45.0             # head: the cheek below the arch
CHEEK_THETA = (40.0, 55.0)             #   from this azimuth back (deg)


def cheek_fill_weight(theta, phi):
    """Where limit_cheek_slope applies (0..1): the side of the face from
    CHEEK_THETA back to the ear, below the zygomatic arch and above the
    jaw line. It starts behind the mouth's corner region (the corners are at
    17 deg, the modiolus reaches about 35 deg). Blended in over 30-45 or
    34-50 deg instead, the fuller cheek beside the corners cost eat.json's
    fixed BDF2 step at t = 1.25 s more than its 30 Newton iterations (the
    run stopped there), and on a lip seal of 150 N/m it let chew.json's
    sealed lips part by 1.75 mm (0.8 mm without the fill)."""
    at = abs(theta)
    return (smoothstep(CHEEK_THETA[0], CHEEK_THETA[1], at)
            * (1.0 - smoothstep(88.0, 100.0, at))
            * (1.0 - smoothstep(26.0, 34.0, phi))
            * smoothstep(-40.0, -25.0, phi))


def limit_cheek_slope(grid):
    """Below the cheek bones the skin does not step in under the zygomatic
    arch as the bone does: the masseter, the buccal fat pad and the parotid
    fill the hollow between the arch and the ramus, so the cheek falls from
    the cheek bone to the jaw line as one slope. The bone alone, under the
    general 70 deg slope limit, gave a shelf: on the head at 60-70 deg of
    azimuth the skin's radius jumped from 64-74 mm to 90-96 mm between 25
    and 30 deg of elevation, a 14 mm step out over 17 mm of height.
    raise_to_slope with CHEEK_MAX_SLOPE_DEG, hanging only from the rows
    above, blended in by cheek_fill_weight. The filled hollow lies up to
    17 mm over the bone (check_assets: over the masseter)."""
    raise_to_slope(grid, CHEEK_MAX_SLOPE_DEG, cheek_fill_weight, sideways=False)


def filter_grid(grid, k, op):
    """Separable running op (max, min, mean) over a (2k+1)^2 window (theta
    wrapped or clamped, the window cut at the phi borders)."""
    rows = []
    for row in grid.val:
        rows.append([op([row[grid.col(ii)] for ii in range(i - k, i + k + 1)])
                     for i in range(grid.nt)])
    out = []
    for j in range(grid.np):
        lo, hi = max(0, j - k), min(grid.np, j + k + 1)
        out.append([op([rows[jj][i] for jj in range(lo, hi)])
                    for i in range(grid.nt)])
    grid.val = out


def close_grid(grid, k):
    filter_grid(grid, k, max)
    filter_grid(grid, k, min)


def fill_holes(grid):
    """Rays that miss every bone (under the jaw, in the neck) get the mean
    of their known neighbours, iterated outward from the known region."""
    known = [[v is not None for v in row] for row in grid.val]
    for _ in range(grid.nt + grid.np):
        changed = False
        new_known = [row[:] for row in known]
        for j in range(grid.np):
            for i in range(grid.nt):
                if known[j][i]:
                    continue
                acc, n = 0.0, 0
                for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                    ii, jj = i + di, j + dj
                    if 0 <= ii < grid.nt and 0 <= jj < grid.np and \
                            known[jj][ii]:
                        acc += grid.val[jj][ii]
                        n += 1
                if n:
                    grid.val[j][i] = acc / n
                    new_known[j][i] = True
                    changed = True
        known = new_known
        if not changed:
            break


def smooth_grid(grid):
    """One separable [1 2 1]/4 pass (borders clamped)."""
    for j in range(grid.np):
        row = grid.val[j]
        grid.val[j] = [0.25 * row[grid.col(i - 1)] + 0.5 * row[i]
                       + 0.25 * row[grid.col(i + 1)]
                       for i in range(grid.nt)]
    cols = grid.val
    grid.val = [[0.25 * cols[max(0, j - 1)][i] + 0.5 * cols[j][i]
                 + 0.25 * cols[min(grid.np - 1, j + 1)][i]
                 for i in range(grid.nt)] for j in range(grid.np)]


def ang_dist(theta, phi, t0, p0):
    """Angle (deg) between the rays (theta, phi) and (t0, p0)."""
    c = dot(ray_dir(theta, phi), ray_dir(t0, p0))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def bump(dist, radius):
    """Smooth compact bump: 1 at 0, 0 beyond radius."""
    if dist >= radius:
        return 0.0
    u = dist / radius
    return (1.0 - u * u) ** 2


EYE_DIRS = [angles_of((sx * 0.033, 0.030, 0.086)) for sx in (-1, 1)]


def tissue_thickness(theta, phi):
    """Soft-tissue thickness (m) over the bone envelope, with the features.

    Base 6 mm (anatomy.md: 5-15 mm over jaw and cheeks), thinner on the
    forehead and the nose, thicker over the masseter, lids filling most of
    the orbits (closed eyes sit a little behind the orbital rims), lips 8-9 mm
    in front of the incisors with vermilion rolls and a crease at the slit.
    """
    at = abs(theta)
    t = 0.006
    t -= 0.0010 * bump(abs(at - 50.0), 22.0) * bump(abs(phi - 5.0), 18.0)  # cheeks
    t -= 0.0012 * smoothstep(25.0, 45.0, phi)                  # forehead
    t -= 0.0015 * smoothstep(55.0, 75.0, at) * smoothstep(
        15.0, 30.0, phi)                                       # temples
    t -= 0.0015 * smoothstep(62.0, 75.0, at) * bump(abs(phi - 15.0), 20.0)
    #                                             (thin skin before the ear)
    # hollow below the front of the zygomatic arch, above the coronoid
    t -= 0.0022 * bump(ang_dist(theta, phi, math.copysign(66.0, theta), 20.0),
                       16.0)
    t += 0.0020 * smoothstep(45.0, 70.0, at) * (1.0 - smoothstep(
        -5.0, 15.0, phi))                                      # masseter
    for et, ep in EYE_DIRS:                                    # closed lids
        t += 0.0050 * bump(ang_dist(theta, phi, et, ep), 13.0)
    # nose: the smoothing rounds the narrow cartilage ridge off; a little
    # extra tissue keeps the nasal skin >= 3 mm off it
    t += 0.0010 * bump(at, 9.0) * smoothstep(4.0, 10.0, phi) * (
        1.0 - smoothstep(30.0, 40.0, phi))
    # lips: fuller over the teeth, vermilion rolls, crease along the slit
    mouth = bump(at, MOUTH_CORNER + 4.0)
    t += 0.0033 * mouth * bump(abs(phi), 14.0)
    t += 0.0022 * bump(at, MOUTH_CORNER) * bump(abs(phi - 4.5), 4.5)
    t += 0.0020 * bump(at, MOUTH_CORNER) * bump(abs(phi + 5.5), 5.5)
    t -= 0.0008 * bump(at, MOUTH_CORNER + 1.0) * bump(abs(phi), 1.6)
    # chin: the soft-tissue pad
    t += 0.0015 * bump(at, 20.0) * bump(abs(phi + 24.0), 10.0)
    return t




def head_tissue_thickness(theta, phi):
    """Soft-tissue thickness (m) over the bone envelope, with the features.

    Base 6 mm (anatomy.md: 5-15 mm over jaw and cheeks), thinner on the
    forehead and the nose, thicker over the masseter, lids filling most of
    the orbits (closed eyes sit a little behind the orbital rims), lips 8-9 mm
    in front of the incisors with vermilion rolls and a crease at the slit.
    """
    at = abs(theta)
    front = 1.0 - smoothstep(85.0, 100.0, at)    # face features end at the ear
    t = TISSUE_BASE
    t -= 0.0010 * bump(abs(at - 50.0), 22.0) * bump(abs(phi - 5.0), 18.0)  # cheeks
    t -= 0.0012 * smoothstep(25.0, 45.0, phi)                  # forehead, scalp
    t -= 0.0015 * smoothstep(55.0, 75.0, at) * smoothstep(
        15.0, 30.0, phi) * front                               # temples
    t -= 0.0015 * smoothstep(62.0, 75.0, at) * bump(abs(phi - 15.0), 20.0) \
        * front                                   # (thin skin before the ear)
    # hollow below the front of the zygomatic arch, above the coronoid
    t -= 0.0022 * bump(ang_dist(theta, phi, math.copysign(66.0, theta), 20.0),
                       16.0)
    t += 0.0020 * smoothstep(45.0, 70.0, at) * (1.0 - smoothstep(
        -5.0, 15.0, phi)) * front * smoothstep(-40.0, -25.0, phi)  # masseter
    for et, ep in EYE_DIRS:          # the socket round the eyes (eye_skin_radius)
        t += HEAD_SOCKET_FILL * bump(ang_dist(theta, phi, et, ep), 13.0)
    # nose: the smoothing rounds the narrow cartilage ridge off; a little
    # extra tissue keeps the nasal skin >= 3 mm off it
    t += 0.0010 * bump(at, 9.0) * smoothstep(4.0, 10.0, phi) * (
        1.0 - smoothstep(30.0, 40.0, phi))
    # lips: fuller over the teeth, vermilion rolls, crease along the slit
    mouth = bump(at, MOUTH_CORNER + 4.0)
    t += 0.0033 * mouth * bump(abs(phi), 14.0)
    t += 0.0022 * bump(at, MOUTH_CORNER) * bump(abs(phi - 4.5), 4.5)
    t += 0.0020 * bump(at, MOUTH_CORNER) * bump(abs(phi + 5.5), 5.5)
    t -= 0.0008 * bump(at, MOUTH_CORNER + 1.0) * bump(abs(phi), 1.6)
    # chin: the soft-tissue pad
    t += 0.0015 * bump(at, 20.0) * bump(abs(phi + 24.0), 10.0)
    # soft-tissue depths at the landmarks of the table in check_assets.py
    # (Stephan and Simpson 2008): the nasal root and brows, the philtrum,
    # the chin pad, the jaw angle (masseter and parotid), the cheek bone
    t += 0.0030 * bump(at, 10.0) * bump(abs(phi - 37.0), 7.0)   # nasion
    t -= 0.0010 * bump(at, 14.0) * bump(abs(phi - 44.5), 6.0)   # glabella
    t += 0.0052 * bump(at, 9.0) * bump(abs(phi - 10.0), 6.0)    # philtrum
    t += 0.0060 * bump(at, 16.0) * bump(abs(phi + 18.0), 9.0)   # pogonion
    t += GONION_PAD[0] * bump(ang_dist(theta, phi, math.copysign(84.0, theta),
                                -22.0), GONION_PAD[1])           # gonion
    t += ZYGION_PAD[0] * bump(ang_dist(theta, phi, math.copysign(ZYGION_DIR[0],
                                                          theta),
                                ZYGION_DIR[1]), ZYGION_PAD[1])   # zygion
    # over the jaw joint: the condyle glides 10 mm forward onto the articular
    # eminence at a wide gape, under the skin in front of the tragus
    t += TMJ_PAD * bump(ang_dist(theta, phi, math.copysign(87.0, theta),
                                 27.0), 12.0)
    # nostrils: two dimples under the tip of the nose, either side of the
    # columella
    for sx in (-1.0, 1.0):
        t -= 0.0022 * bump(ang_dist(theta, phi, sx * NOSTRIL[0], NOSTRIL[1]),
                           3.2)
    t += ear_tissue(at, phi)
    return t


def ear_tissue(at, phi):
    """The ear's tissue (m) at azimuth |theta| = at and elevation phi (deg).

    Simple, but shaped as an ear, not a pad: in the ellipse of EAR (centre,
    half widths in deg: about 6 cm tall and 3.4 cm wide), with X toward the
    back of the head and Y up, both in half widths, u = |(X, Y)| and psi the
    angle round the centre (0 up, 90 back, 180 down), the pinna's low base, a
    helix rim standing EAR[4] off the head near the outline (from the front
    top round the back to the lobe), the antihelix inside it (upper back), the
    concha hollowed in front of the middle, the tragus before it and a thicker
    lobe at the bottom; everything fades out over the outline's last 15 %."""
    X = (at - EAR[0]) / EAR[2]
    Y = (phi - EAR[1]) / EAR[3]
    u = math.hypot(X, Y)
    if u >= 1.05:
        return 0.0
    psi = math.degrees(math.atan2(X, Y))            # 0 up, 90 back, +-180 down
    edge = 1.0 - smoothstep(0.85, 1.05, u)
    helix = smoothstep(-80.0, -40.0, psi) * (1.0 - smoothstep(140.0, 175.0, psi))
    antihelix = smoothstep(-30.0, 0.0, psi) * (1.0 - smoothstep(90.0, 130.0, psi))
    lobe = smoothstep(130.0, 170.0, abs(psi))
    shape = (0.35 * bump(u, 1.05)
             + 0.60 * helix * math.exp(-((u - 0.74) / 0.19) ** 2)
             + 0.20 * antihelix * math.exp(-((u - 0.42) / 0.16) ** 2)
             + 0.30 * lobe * math.exp(-((u - 0.70) / 0.25) ** 2)
             - 0.22 * bump(math.hypot(X + 0.15, Y + 0.15), 0.50)       # concha
             + 0.25 * bump(math.hypot(X + 0.72, Y + 0.05), 0.30))      # tragus
    return EAR[4] * max(0.0, shape) * edge


# The tissue added over the jaw angle and the zygomatic arch for the landmark
# depths: (m, radius in deg). Broad and low, so that they read as the fullness of
# the masseter and the parotid and of the cheek over the arch, not as lumps (until
# session 14: 5.8 mm over 14 deg and 5.2 mm over 12 deg, round lumps below the ear
# and on the arch in the three-quarter view).
GONION_PAD = (0.0045, 26.0)
ZYGION_PAD = (0.0040, 22.0)
TMJ_PAD = 0.005                        # extra tissue over the jaw joint (m)
HEAD_SOCKET_FILL = 0.0015              # tissue filling the orbit round the eye (m)
ZYGION_DIR = (73.6, 33.7)              # (theta, phi) deg of the zygion
NOSTRIL = (4.8, 12.5)                  # (theta, phi) deg of each nostril
EAR = (103.0, 29.0, 16.0, 21.0, 0.013)  # theta, phi, half widths (deg), m


def skin_radius_grid(env, thickness=None):
    """Skin radius on the base grid: envelope + thickness / cos(alpha)."""
    thickness = thickness or tissue_thickness
    skin = Grid(env.t0, env.p0, env.step, env.nt, env.np, 0.0, env.wrap)
    h = math.radians(env.step)
    for j in range(env.np):
        for i in range(env.nt):
            theta, phi = env.angles(i, j)
            r = env.val[j][i]
            ip, im = env.col(i + 1), env.col(i - 1)
            jp, jm = min(env.np - 1, j + 1), max(0, j - 1)
            di = 2 if env.wrap else ip - im
            dr_dt = (env.val[j][ip] - env.val[j][im]) / (di * h)
            dr_dp = (env.val[jp][i] - env.val[jm][i]) / ((jp - jm) * h)
            cphi = max(0.2, math.cos(math.radians(phi)))
            tan2 = (dr_dp ** 2 + (dr_dt / cphi) ** 2) / (r * r)
            factor = min(2.0, math.sqrt(1.0 + tan2))
            skin.val[j][i] = r + thickness(theta, phi) * factor
    return skin


SIDE_BLUR_HALF = 5        # side of the face: box half width (grid cells, 1 deg)
SIDE_BLUR_PASSES = 3      #   three passes: about a Gaussian of sigma 5.5 deg
SIDE_MIN_TISSUE = 0.0045  #   never closer than this to the bone envelope (m)


def side_weight(theta, phi):
    """Where smooth_side_of_face applies (0..1): the face from beside the nose
    and the mouth back to the ear and from the jaw line up to the temples;
    not over the eyes, the ears, the lips or the nose, whose shapes are
    modelled."""
    at = abs(theta)
    w = (smoothstep(12.0, 24.0, at) * (1.0 - smoothstep(100.0, 115.0, at))
         * smoothstep(-45.0, -32.0, phi) * (1.0 - smoothstep(32.0, 44.0, phi)))
    for et, ep in EYE_DIRS:
        w *= 1.0 - bump(ang_dist(theta, phi, et, ep), 22.0)
    u = math.hypot((at - EAR[0]) / (1.4 * EAR[2]), (phi - EAR[1]) / (1.3 * EAR[3]))
    w *= 1.0 - bump(u, 1.0)                                           # ear
    w *= 1.0 - bump(at, MOUTH_CORNER + 8.0) * bump(abs(phi), 18.0)   # lips
    w *= 1.0 - bump(at, 16.0) * smoothstep(0.0, 8.0, phi)            # nose
    return w


def smooth_side_of_face(skin, env):
    """Head only: the skin of the cheeks, the jaw angle and the temples drapes
    over the bone's relief instead of following it. Soft tissue (the
    buccinator, the buccal fat pad, the masseter, the parotid) fills the
    hollows between the maxilla, the zygomatic arch and the ramus, so the
    face is smooth there at the scale of a few centimetres. The skin radius
    is blended, by side_weight, toward its low-pass (SIDE_BLUR_*), held at
    least SIDE_MIN_TISSUE outside the bone envelope. Without it (until
    session 14) the skin showed a knob beside each mouth corner (at 48 deg of
    azimuth, on the ridge between the hollow behind the last molars and the
    ramus, 163 1/m of curvature, visible on the silhouette from the front),
    grooves below the cheek bones and a groove from the nose wing to the jaw."""
    blurred = Grid(skin.t0, skin.p0, skin.step, skin.nt, skin.np, 0.0, skin.wrap)
    blurred.val = skin.val
    for _ in range(SIDE_BLUR_PASSES):
        filter_grid(blurred, SIDE_BLUR_HALF, lambda xs: sum(xs) / len(xs))
    low = blurred.val
    for j in range(skin.np):
        for i in range(skin.nt):
            w = side_weight(*skin.angles(i, j))
            if w > 0.0:
                target = max(low[j][i], env.val[j][i] + SIDE_MIN_TISSUE)
                skin.val[j][i] += w * (target - skin.val[j][i])


class FaceSheet:
    """The skin sheet at one resolution: vertices, triangles, regions."""

    def __init__(self):
        self.v = []
        self.f = []
        self.region = []
        self.grid_index = {}      # (i, j, copy) -> vertex id
        self.meta = {}


def face_theta(n_theta, i, half_mouth):
    """Column angle: uniform steps inside the mouth and (slightly different)
    uniform steps outside, so that the mouth corners fall exactly on the
    columns +-half_mouth at +-MOUTH_CORNER at every resolution."""
    k = i - (n_theta - 1) // 2
    half = (n_theta - 1) // 2
    if abs(k) <= half_mouth:
        return MOUTH_CORNER * k / half_mouth
    out = MOUTH_CORNER + (FACE_THETA - MOUTH_CORNER) * (abs(k) - half_mouth) \
        / (half - half_mouth)
    return math.copysign(out, k)


def face_phi(theta, j, n_phi, j_slit):
    """Row angle: rows below the slit row span the column's lower edge .. 0,
    rows above span 0 .. the forehead."""
    if j <= j_slit:
        return face_phi_bottom(theta) * (1.0 - j / j_slit)
    return FACE_PHI_TOP * (j - j_slit) / (n_phi - 1 - j_slit)


def parting_phi(theta, corner):
    """Parting line: the mouth slit between the corners (at +-corner deg),
    then rising from each corner to below the ear lobe."""
    at = abs(theta)
    if at <= corner + 1e-9:
        return 0.0
    return PART_EAR * (at - corner) / (FACE_THETA - corner)


def submental_parting_phi(theta, phi_cut):
    """Parting line under the jaw (head only): below the front sheet's lower
    edge, a fraction of the way down the neck rows toward the cut, largest
    under the chin and none behind the rami, so the skin under the chin
    moves with the mandible and the stretch falls on the throat."""
    hi = face_phi_bottom(theta)
    frac = SUBMENTAL_PART * (1.0 - smoothstep(SUBMENTAL_THETA, FACE_THETA,
                                              abs(theta)))
    return hi - frac * (hi - phi_cut)


def neck_cut_phi(theta):
    """Elevation of the bottom row: where the neck cylinder, seen from
    FACE_CENTRE in direction theta, reaches the cut plane y = NECK_CUT_Y."""
    t = math.radians(theta)
    a, b = NECK_SEMI
    ex, ez = math.sin(t) / a, math.cos(t) / b
    qz = -NECK_Z / b
    aa, bb, cc = ex * ex + ez * ez, 2.0 * qz * ez, qz * qz - 1.0
    rho = (-bb + math.sqrt(bb * bb - 4.0 * aa * cc)) / (2.0 * aa)
    return -math.degrees(math.atan2(FACE_CENTRE[1] - NECK_CUT_Y, rho))


def head_columns(n_theta, half_mouth):
    """All column angles, ascending in (-180, 180]: the front sheet's
    columns (|theta| <= FACE_THETA, as before) and coarser columns round
    the back.  Returns (thetas, index of the front's first column)."""
    step = 2.0 * FACE_THETA / (n_theta - 1)
    ne = max(3, int(round((EAR_THETA_END - FACE_THETA) / (1.6 * step))))
    nb = max(4, int(round((180.0 - EAR_THETA_END) / (BACK_STEP_RATIO
                                                     * step))))
    back = [FACE_THETA + (EAR_THETA_END - FACE_THETA) * k / ne
            for k in range(1, ne + 1)]
    back += [EAR_THETA_END + (180.0 - EAR_THETA_END) * k / nb
             for k in range(1, nb + 1)]
    right = [-t for t in reversed(back[:-1])]           # -180 is +180
    front = [face_theta(n_theta, i, half_mouth) for i in range(n_theta)]
    return right + front + back, len(right)


EAR_THETA_END = 120.0          # columns nearly as fine as the face's to here
BACK_STEP_RATIO = 4.0          # back columns this much wider than the front's
CAP_STEP_RATIO = 1.25          # scalp cap rings this much wider than a row


def zip_rings(outer, inner):
    """Triangles between two closed rings of (theta, vertex id), each sorted
    by theta: walk both round once, always advancing the ring whose next
    vertex comes first in angle."""
    na, nb = len(outer), len(inner)
    ib = min(range(nb), key=lambda k: abs(inner[k][0] - outer[0][0]))
    shift = 0.0
    if inner[ib][0] - outer[0][0] > 180.0:
        shift = -360.0
    elif inner[ib][0] - outer[0][0] < -180.0:
        shift = 360.0

    tris = []
    ca = cb = 0
    # unwrapped angles: each ring's angles increase by 360 per turn
    ua = [outer[k % na][0] + 360.0 * (k // na) for k in range(na + 1)]
    ub = [inner[(ib + k) % nb][0] + 360.0 * ((ib + k) // nb) + shift
          for k in range(nb + 1)]
    while ca < na or cb < nb:
        a0, a1 = outer[ca % na][1], outer[(ca + 1) % na][1]
        b0, b1 = inner[(ib + cb) % nb][1], inner[(ib + cb + 1) % nb][1]
        if cb >= nb or (ca < na and ua[ca + 1] <= ub[cb + 1]):
            tris.append((a0, a1, b0))
            ca += 1
        else:
            tris.append((a0, b1, b0))
            cb += 1
    return tris


def orient_outward(sheet, tri):
    """The triangle wound counter-clockwise seen from outside (its normal
    away from FACE_CENTRE)."""
    a, b, c = (sheet.v[k] for k in tri)
    n = cross(sub(b, a), sub(c, a))
    cen = mul(add(add(a, b), c), 1.0 / 3.0)
    if dot(n, sub(cen, FACE_CENTRE)) < 0.0:
        return (tri[0], tri[2], tri[1])
    return tri


def build_face(skin, n_theta):
    """Triangulated skin sheet.  n_theta (odd) columns; rows chosen to keep
    the cells roughly square at the front; the slit row is cut."""
    span_phi = FACE_PHI_TOP - face_phi_bottom(0.0)
    n_phi = int(round((n_theta - 1) * span_phi / (2.0 * FACE_THETA) * 1.25)) \
        + 1
    j_slit = int(round((n_phi - 1) * -face_phi_bottom(0.0) / span_phi))
    i_mid = (n_theta - 1) // 2
    step = 2.0 * FACE_THETA / (n_theta - 1)
    half_mouth = int(round(MOUTH_CORNER / step))     # corner column offset
    corner = MOUTH_CORNER
    sheet = FaceSheet()

    def add_node(i, j, copy):
        theta = face_theta(n_theta, i, half_mouth)
        phi = face_phi(theta, j, n_phi, j_slit)
        r = skin.sample(theta, phi)
        p = add(FACE_CENTRE, mul(ray_dir(theta, phi), r))
        if copy == 1:
            p = (p[0], p[1] + LIP_GAP, p[2])
            region = 0
        elif copy == 2:
            p = (p[0], p[1] - LIP_GAP, p[2])
            region = 1
        else:
            region = 1 if phi < parting_phi(theta, corner) - 1e-9 else 0
        sheet.grid_index[(i, j, copy)] = len(sheet.v)
        sheet.v.append(p)
        sheet.region.append(region)

    def in_slit(i, j):
        return j == j_slit and abs(i - i_mid) < half_mouth
    for j in range(n_phi):
        for i in range(n_theta):
            if in_slit(i, j):
                add_node(i, j, 1)      # upper lip copy
                add_node(i, j, 2)      # lower lip copy
            else:
                add_node(i, j, 0)

    def vid(i, j, above):
        if in_slit(i, j):
            return sheet.grid_index[(i, j, 1 if above else 2)]
        return sheet.grid_index[(i, j, 0)]
    for j in range(n_phi - 1):
        for i in range(n_theta - 1):
            # the quad between rows j and j+1: row j is "below" it, so slit
            # vertices on row j use the upper-lip copy, on row j+1 the lower
            a = vid(i, j, True)
            b = vid(i + 1, j, True)
            c = vid(i + 1, j + 1, False)
            d = vid(i, j + 1, False)
            pa, pb, pc, pd = (sheet.v[k] for k in (a, b, c, d))
            # split along the shorter diagonal; CCW seen from outside:
            # theta grows to +X (subject's left, the viewer's right) and phi
            # upward, so (a, b, c) runs counter-clockwise seen from the front
            if norm(sub(pa, pc)) <= norm(sub(pb, pd)):
                sheet.f.append((a, b, c))
                sheet.f.append((a, c, d))
            else:
                sheet.f.append((a, b, d))
                sheet.f.append((b, c, d))
    sheet.meta = {"n_theta": n_theta, "n_phi": n_phi, "j_slit": j_slit,
                  "i_mid": i_mid, "half_mouth": half_mouth}
    return sheet





# ----------------------------------------------------------------------------
# Eyes: eyeballs fixed to the skull, and the lids and sockets of the head skin.
#
# Each eye is a sphere of radius EYE_RADIUS (adult axial length about 24 mm)
# centred at EYE_CENTRE (mirrored in x), looking along +Z.  eyes.obj holds,
# per eye, three objects that together close the sphere: the pupil (a cap of
# EYE_PUPIL_DEG half-angle, 4 mm wide), the iris (to EYE_IRIS_DEG, 12 mm
# wide) and the sclera (the rest); the renderer colours them by name.
#
# The caruncle: a real fissure reaches about 4 mm medial of the globe, where
# the caruncle (pink mucosa) fills its corner; without it the canthi could
# not pass the eyeball's silhouette, and the fissure seen from the front was
# 17.5 mm long with the canthi 50 mm apart (published 25-34 and 31-41 mm).
# eyes.obj holds one per eye: a lens under the skin in the fissure's medial
# corner (caruncle_mesh), fixed to the skull like the eyeballs.
#
# The head skin over an eye: along a ray from FACE_CENTRE that meets the
# eyeball or the caruncle, with t_far the distance to their outermost surface
# and delta the distance (m, on the lids' chart: the front view of the skin
# without eyes, eye_chart) from the lid margin (> 0 outside the palpebral
# fissure, < 0 inside it), the skin radius is
#   outside: r = smooth_max(r0, t_far + LID_MARGIN
#                               + LID_RISE s(delta / LID_RISE_WIDTH)),
#   inside:  r = r_m + (t_far - FISSURE_DEPTH - r_m) s(-delta / FISSURE_FOLD),
# with r0 the skin radius without the eye, r_m the outside value at the
# margin and s a smoothstep: the lids lie on the eyeball and thicken away
# from their margins, and inside the fissure the skin folds FISSURE_DEPTH
# behind the eye's surface, so the eye shows there and nowhere else.  The
# surface is continuous (both branches meet at delta = 0, and far from the
# eye's silhouette r0 wins; the caruncle lies CARUNCLE_DEPTH and more under
# r0).  The fissure is an almond on the chart: from EYE_CANTHI[0] (medial
# canthus) to EYE_CANTHI[1] (lateral), upper lid EYE_LIDS[0] above and lower
# lid EYE_LIDS[1] below the canthal line at the middle.  The grid's vertices
# nearest the margin snap onto the almond delta = LID_RIM_DELTA, far enough
# inside it that the skin there is already behind the eye's surface: the
# default head's 4 mm cells have no vertex inside the fissure's narrow
# corners, and triangles between rim vertices on the margin itself closed
# them (check_assets.py measures the fissures from the front).
# ----------------------------------------------------------------------------
EYE_CENTRE = (0.032, 0.031, 0.072)
EYE_RADIUS = 0.012
EYE_PUPIL_DEG = 9.6            # asin(2 / 12): a 4 mm pupil
EYE_IRIS_DEG = 30.0            # asin(6 / 12): a 12 mm iris
EYE_CHART_Z = 0.082            # chart_ray's first guess of the skin's depth
EYE_CANTHI = ((0.0165, 0.0298), (0.0450, 0.0323))  # chart (X, y) of en, ex (m)
EYE_LIDS = (0.0027, 0.0034)    # upper lid above, lower lid below the canthal
#                                line at the fissure's middle (m, chart)
LID_MARGIN = 0.0006            # lid thickness over the eyeball at the margin
LID_RISE = 0.0012              # ... and this much more LID_RISE_WIDTH away
LID_RISE_WIDTH = 0.0050        #   from it (m, chart)
FISSURE_DEPTH = 0.0020         # skin inside the fissure, behind the eyeball
FISSURE_FOLD = 0.0008          #   reached this far inside the margin (chart)
LID_SNAP = 0.45                # head vertices this near the rim snap on it (cells)
LID_RIM_DELTA = -0.0006       # the rim: where the lid meets the eyeball (chart)
# The caruncle: a pink lens in the medial corner of the fissure, between the
# eyeball and the nose, where a real fissure reaches about 4 mm past the
# globe.  Its footprint is an ellipse on the chart (centre X, y; semi-axes);
# its front lies CARUNCLE_DEPTH under the head's skin at the middle and
# CARUNCLE_SINK deeper at the rim, its back CARUNCLE_THICK behind the front.
CARUNCLE = ((0.0215, 0.0305), (0.0065, 0.0042))
CARUNCLE_DEPTH = 0.0016
CARUNCLE_SINK = 0.0030
CARUNCLE_THICK = 0.0020
CARUNCLE_RINGS = (5, 20)       # rings, segments
EYE_RINGS = (2, 4, 14)         # latitude segments: pupil, iris, sclera
EYE_SEGMENTS = 32              # longitude segments


def eye_centres():
    """(side sign, centre) of the right (-X) and the left (+X) eye."""
    return [(sx, (sx * EYE_CENTRE[0], EYE_CENTRE[1], EYE_CENTRE[2]))
            for sx in (-1.0, 1.0)]


def eye_point(centre, gamma, psi):
    """Point of the eyeball at polar angle gamma from the gaze (+Z) and
    azimuth psi about it (degrees)."""
    g, p = math.radians(gamma), math.radians(psi)
    return add(centre, mul((math.sin(g) * math.cos(p), math.sin(g)
                            * math.sin(p), math.cos(g)), EYE_RADIUS))


def eye_part(centre, g0, g1, rings):
    """The zone of the eyeball between polar angles g0 < g1 (deg), wound
    counter-clockwise seen from outside; a cap at either pole closes on it."""
    mesh = Mesh()
    pole0, pole1 = g0 <= 0.0, g1 >= 180.0
    index = {}
    for k in range(rings + 1):
        gamma = g0 + (g1 - g0) * k / rings
        if (k == 0 and pole0) or (k == rings and pole1):
            index[(k, 0)] = mesh.add_vertex(eye_point(centre, gamma, 0.0))
            continue
        for m in range(EYE_SEGMENTS):
            index[(k, m)] = mesh.add_vertex(eye_point(
                centre, gamma, 360.0 * m / EYE_SEGMENTS))

    def vid(k, m):
        if (k == 0 and pole0) or (k == rings and pole1):
            return index[(k, 0)]
        return index[(k, m % EYE_SEGMENTS)]
    for k in range(rings):
        for m in range(EYE_SEGMENTS):
            a, b = vid(k, m), vid(k, m + 1)
            c, d = vid(k + 1, m + 1), vid(k + 1, m)
            # gamma grows outward from the gaze axis and psi counter-clockwise
            # seen from the front, so (a, d, c) is counter-clockwise outside
            if a != b:
                mesh.f.append((a, d, b))
            if c != d:
                mesh.f.append((b, d, c))
    return mesh


def caruncle_mesh(sx, skin):
    """The caruncle on side sx: a closed lens over its chart ellipse, front
    at caruncle_front, back CARUNCLE_THICK (1 - rho^2) behind it, so the two
    meet on the rim.  Wound counter-clockwise seen from outside."""
    (cx, cy), (ax, ay) = CARUNCLE
    rings, segments = CARUNCLE_RINGS
    mesh = Mesh()

    def point(rho, psi, back):
        X = cx + ax * rho * math.cos(psi)
        y = cy + ay * rho * math.sin(psi)
        theta, phi = chart_ray(sx, X, y, skin)
        r = caruncle_front(rho, skin.sample(theta, phi))
        if back:
            r -= CARUNCLE_THICK * (1.0 - rho * rho)
        return add(FACE_CENTRE, mul(ray_dir(theta, phi), r))
    index = {}
    for back in (False, True):
        index[(back, 0, 0)] = mesh.add_vertex(point(0.0, 0.0, back))
        for k in range(1, rings):
            for m in range(segments):
                index[(back, k, m)] = mesh.add_vertex(point(
                    k / rings, 2.0 * math.pi * m / segments, back))
    for m in range(segments):                  # the rim, shared
        index[(False, rings, m)] = index[(True, rings, m)] = mesh.add_vertex(
            point(1.0, 2.0 * math.pi * m / segments, False))

    def vid(back, k, m):
        return index[(back, k, 0 if k == 0 else m % segments)]
    for back in (False, True):
        for k in range(rings):
            for m in range(segments):
                a, b = vid(back, k, m), vid(back, k, m + 1)
                c, d = vid(back, k + 1, m + 1), vid(back, k + 1, m)
                tris = [(a, d, c)] if k == 0 else [(a, d, c), (a, c, b)]
                for t in tris:
                    mesh.f.append(t if back else (t[0], t[2], t[1]))
    # outward: the front faces away from FACE_CENTRE (flip all if not)
    if mesh.signed_volume() < 0.0:
        mesh.flip()
    return mesh


def build_eyes(skin):
    """[(object name, mesh)]: per eye (R = -X first) pupil, iris, sclera and
    the caruncle in the fissure's medial corner."""
    objects = []
    for sx, c in eye_centres():
        side = "R" if sx < 0 else "L"
        objects.append(("eye_%s_pupil" % side,
                        eye_part(c, 0.0, EYE_PUPIL_DEG, EYE_RINGS[0])))
        objects.append(("eye_%s_iris" % side,
                        eye_part(c, EYE_PUPIL_DEG, EYE_IRIS_DEG,
                                 EYE_RINGS[1])))
        objects.append(("eye_%s_sclera" % side,
                        eye_part(c, EYE_IRIS_DEG, 180.0, EYE_RINGS[2])))
        objects.append(("eye_%s_caruncle" % side, caruncle_mesh(sx, skin)))
    return objects


def ray_sphere_far(o, d, c, radius):
    """Far intersection parameter of the ray o + t d (|d| = 1) with a sphere,
    or None when it misses."""
    q = sub(o, c)
    b = dot(q, d)
    disc = b * b - (dot(q, q) - radius * radius)
    if disc < 0.0:
        return None
    return -b + math.sqrt(disc)


def eye_chart(d, r0):
    """The lids' chart: (x, y) of the head's skin without eyes (radius r0)
    along the ray from FACE_CENTRE along d.  Round the eyes that surface
    faces forward, so the chart is smooth and one-to-one there, the
    eyeball's silhouette included (a chart on the eyeball ends there), and
    it is the front view of the face: the canthi are placed in it as a
    viewer measures them."""
    p = add(FACE_CENTRE, mul(d, r0))
    return p[0], p[1]


def chart_ray(sx, X, y, skin):
    """(theta, phi) of the ray whose chart point is (sx X, y): fixed-point
    iteration on the skin point's depth."""
    z = EYE_CHART_Z
    for _ in range(40):
        theta, phi = angles_of((sx * X, y, z))
        p = add(FACE_CENTRE, mul(ray_dir(theta, phi), skin.sample(theta, phi)))
        if abs(p[2] - z) < 1e-9:
            break
        z = p[2]
    return theta, phi


def fissure_delta(sx, q):
    """Distance (m, on the chart) of the chart point q = (x, y) from the lid
    margin of the eye on side sx: < 0 inside the palpebral fissure.  The
    fissure is an almond from the medial canthus EYE_CANTHI[0] to the
    lateral one EYE_CANTHI[1] (X = sx x, lateral > 0), the upper lid
    EYE_LIDS[0] above and the lower EYE_LIDS[1] below the canthal line at
    the middle; the lids close on the medial canthus more bluntly than on
    the lateral one, as a real fissure's do round the caruncle."""
    (x0, y0), (x1, y1) = EYE_CANTHI
    X, y = sx * q[0], q[1]
    half = 0.5 * (x1 - x0)
    s = (X - 0.5 * (x0 + x1)) / half
    canthal = y0 + (y1 - y0) * 0.5 * (1.0 + s)
    if abs(s) >= 1.0:
        return max((abs(s) - 1.0) * half, abs(y - canthal) * 0.5)
    # a blunt medial corner (round the caruncle), a sharp lateral one
    blunt = 0.55 if s < 0.0 else 1.0
    up = canthal + EYE_LIDS[0] * (1.0 - s * s) ** (0.6 * blunt)
    low = canthal - EYE_LIDS[1] * (1.0 - s * s) ** (0.8 * blunt)
    if low < y < up:
        return -min(y - low, up - y, (1.0 - abs(s)) * half)
    return max(low - y, y - up)


def caruncle_rho(sx, q):
    """The caruncle's elliptic radius at chart point q (0 at its middle, 1 on
    its rim)."""
    (cx, cy), (ax, ay) = CARUNCLE
    return math.hypot((sx * q[0] - cx) / ax, (q[1] - cy) / ay)


def caruncle_front(rho, r0):
    """Radius of the caruncle's front along a ray whose head skin (without
    eyes) is at r0, at elliptic radius rho < 1."""
    return r0 - CARUNCLE_DEPTH - CARUNCLE_SINK * rho * rho


def eye_hit(sx, c, d, r0):
    """Outermost radius along d of the eyeball at c and the caruncle on side
    sx (the surface the lids lie on and the fissure shows), or None."""
    t_far = ray_sphere_far(FACE_CENTRE, d, c, EYE_RADIUS)
    rho = caruncle_rho(sx, eye_chart(d, r0))
    if rho < 1.0:
        t_car = caruncle_front(rho, r0)
        t_far = t_car if t_far is None else max(t_far, t_car)
    return t_far


def eye_skin_radius(theta, phi, r0):
    """The head skin's radius along (theta, phi) with the eyes' lids and
    fissures (see the section comment); r0 where no ray meets an eye."""
    d = ray_dir(theta, phi)
    r = r0
    for sx, c in eye_centres():
        t_far = eye_hit(sx, c, d, r0)
        if t_far is None:
            continue
        delta = fissure_delta(sx, eye_chart(d, r0))
        lid = t_far + LID_MARGIN + LID_RISE * smoothstep(
            0.0, LID_RISE_WIDTH, max(delta, 0.0))
        outside = smooth_max(r0, lid, 0.002)
        if delta >= 0.0:
            r = outside
        else:
            r = outside + (t_far - FISSURE_DEPTH - outside) * smoothstep(
                0.0, FISSURE_FOLD, -delta)
    return r


def lid_delta(theta, phi, skin):
    """fissure_delta of the head's ray (theta, phi) where it meets an eye
    (eyeball or caruncle), or None."""
    d = ray_dir(theta, phi)
    r0 = skin.sample(theta, phi)
    for sx, c in eye_centres():
        if eye_hit(sx, c, d, r0) is not None:
            return fissure_delta(sx, eye_chart(d, r0))
    return None


def snap_to_lid_margin(theta, phi, reach, skin):
    """(theta, phi) moved onto the lid's rim when it lies within `reach`
    degrees of it (in theta, phi), else as given.

    The head's grid cells (about 3-4 mm) are coarse against the fissure
    (about 10 mm tall): without the snap its rim runs along whichever grid
    vertices fall inside, a staircase.  Every vertex within `reach`
    (LID_SNAP of a cell) moves onto the almond delta = LID_RIM_DELTA inside
    the margin, where the skin is already behind the eye's surface
    (eye_skin_radius: LID_MARGIN above it at delta 0, FISSURE_DEPTH below
    it FISSURE_FOLD inside), so the rim the eye shows through is a polygon
    with its corners on the almond, and the triangles spanning the
    fissure's narrow corners, which hold no vertex inside, lie behind the
    eye.  Newton on delta along its gradient (central differences); a point
    where that does not converge (at the canthi delta is not smooth) keeps
    its place."""
    def excess(t, p):
        d = lid_delta(t, p, skin)
        return None if d is None else d - LID_RIM_DELTA
    e = excess(theta, phi)
    if e is None:
        return theta, phi
    t, p = theta, phi
    for k in range(8):
        h = 1e-3
        et, ep = excess(t + h, p), excess(t, p + h)
        mt, mp = excess(t - h, p), excess(t, p - h)
        if None in (et, ep, mt, mp):
            return theta, phi
        gt, gp = (et - mt) / (2 * h), (ep - mp) / (2 * h)
        g2 = gt * gt + gp * gp
        if g2 == 0.0 or (k == 0 and abs(e) / math.sqrt(g2) >= reach):
            return theta, phi                 # farther than reach: not snapped
        t, p = t - e * gt / g2, p - e * gp / g2
        e = excess(t, p)
        if e is None:
            return theta, phi
        if abs(e) < 1e-6:
            break
    if abs(e) > 1e-3 or math.hypot(t - theta, p - phi) >= reach:
        return theta, phi
    return t, p


def build_head(skin, n_theta):
    """The closed head's skin: the front sheet's (theta, phi) grid (n_theta
    odd columns over |theta| <= FACE_THETA; rows chosen to keep the cells
    roughly square at the front; the slit row cut) continued round the back
    of the head with coarser columns, down the neck to the cut plane with
    extra rows, and closed over the scalp by rings round the crown."""
    span_phi = FACE_PHI_TOP - face_phi_bottom(0.0)
    n_phi = int(round((n_theta - 1) * span_phi / (2.0 * FACE_THETA) * 1.25)) \
        + 1
    j_slit = int(round((n_phi - 1) * -face_phi_bottom(0.0) / span_phi))
    step = 2.0 * FACE_THETA / (n_theta - 1)
    half_mouth = int(round(MOUTH_CORNER / step))     # corner column offset
    thetas, i_front = head_columns(n_theta, half_mouth)
    n_cols = len(thetas)
    i_mid = i_front + (n_theta - 1) // 2
    row_step = span_phi / (n_phi - 1)
    n_neck = max(3, int(round((face_phi_bottom(0.0) - neck_cut_phi(0.0))
                              / (2.5 * row_step))))
    n_rows = n_neck + n_phi
    j_slit_all = n_neck + j_slit
    corner = MOUTH_CORNER
    sheet = FaceSheet()

    def row_phi(theta, j):
        if j < n_neck:
            lo, hi = neck_cut_phi(theta), face_phi_bottom(theta)
            return lo + (hi - lo) * j / n_neck
        return face_phi(theta, j - n_neck, n_phi, j_slit)

    def add_point(theta, phi, region, dy=0.0):
        theta, phi = snap_to_lid_margin(theta, phi,
                                        LID_SNAP * min(step, row_step), skin)
        r = eye_skin_radius(theta, phi, skin.sample(theta, phi))
        p = add(FACE_CENTRE, mul(ray_dir(theta, phi), r))
        sheet.v.append((p[0], p[1] + dy, p[2]))
        sheet.region.append(region)
        return len(sheet.v) - 1

    def in_slit(i, j):
        return j == j_slit_all and abs(i - i_mid) < half_mouth
    for j in range(n_rows):
        for i in range(n_cols):
            theta = thetas[i]
            phi = row_phi(theta, j)
            if in_slit(i, j):
                sheet.grid_index[(i, j, 1)] = add_point(theta, phi, 0, LIP_GAP)
                sheet.grid_index[(i, j, 2)] = add_point(theta, phi, 1,
                                                        -LIP_GAP)
                continue
            lower = (abs(theta) <= FACE_THETA + 1e-9
                     and phi < parting_phi(theta, corner) - 1e-9
                     and (j >= n_neck or phi > submental_parting_phi(
                         theta, row_phi(theta, 0)) + 1e-9))
            sheet.grid_index[(i, j, 0)] = add_point(theta, phi,
                                                    1 if lower else 0)

    def vid(i, j, above):
        if in_slit(i, j):
            return sheet.grid_index[(i, j, 1 if above else 2)]
        return sheet.grid_index[(i, j, 0)]
    for j in range(n_rows - 1):
        for i in range(n_cols):
            i1 = (i + 1) % n_cols          # the back column wraps round
            # the quad between rows j and j+1: row j is "below" it, so slit
            # vertices on row j use the upper-lip copy, on row j+1 the lower
            a = vid(i, j, True)
            b = vid(i1, j, True)
            c = vid(i1, j + 1, False)
            d = vid(i, j + 1, False)
            pa, pb, pc, pd = (sheet.v[k] for k in (a, b, c, d))
            # split along the shorter diagonal; CCW seen from outside:
            # theta grows to +X (subject's left, the viewer's right) and phi
            # upward, so (a, b, c) runs counter-clockwise seen from the front
            if norm(sub(pa, pc)) <= norm(sub(pb, pd)):
                sheet.f.append((a, b, c))
                sheet.f.append((a, c, d))
            else:
                sheet.f.append((a, b, d))
                sheet.f.append((b, c, d))
    # scalp cap: rings at equal steps of elevation from the top row to the
    # crown, vertex counts in proportion to the ring's circumference
    n_cap = max(2, int(round((90.0 - FACE_PHI_TOP) / (CAP_STEP_RATIO
                                                      * row_step))))
    outer = [(thetas[i], vid(i, n_rows - 1, False)) for i in range(n_cols)]
    for r in range(n_cap - 1, 0, -1):
        phi = 90.0 - (90.0 - FACE_PHI_TOP) * r / n_cap
        n_r = max(6, int(round(n_cols * math.cos(math.radians(phi))
                               / math.cos(math.radians(FACE_PHI_TOP)))))
        ring = []
        for k in range(n_r):
            theta = -180.0 + 360.0 * (k + 0.5 * (r % 2) + 0.5) / n_r
            if theta > 180.0:
                theta -= 360.0
            ring.append((theta, add_point(theta, phi, 0)))
        ring.sort()
        sheet.f.extend(orient_outward(sheet, t) for t in zip_rings(outer,
                                                                   ring))
        outer = ring
    pole = add_point(0.0, 90.0, 0)
    for k in range(len(outer)):
        sheet.f.append(orient_outward(sheet, (outer[k][1],
                                              outer[(k + 1) % len(outer)][1],
                                              pole)))
    sheet.meta = {"n_theta": n_cols, "n_phi": n_rows, "j_slit": j_slit_all,
                  "i_mid": i_mid, "half_mouth": half_mouth, "n_cap": n_cap,
                  "n_front": n_theta}
    return sheet


def face_with_seam(sheet):
    """A copy of the sheet whose midline column is written twice: faces
    left of the column (theta < 0 side) use the original vertices, faces on
    the right side use the duplicates.  Welding by position (and region)
    gives back the original lattice."""
    m = sheet.meta
    column = [k for (i, j, copy), k in sorted(sheet.grid_index.items())
              if i == m["i_mid"]]
    dup = {}
    v = list(sheet.v)
    region = list(sheet.region)
    for k in column:
        dup[k] = len(v)
        v.append(sheet.v[k])
        region.append(sheet.region[k])
    faces = []
    mid_x = 0.0
    for tri in sheet.f:
        cx = sum(sheet.v[k][0] for k in tri) / 3.0
        if cx > mid_x:
            tri = tuple(dup.get(k, k) for k in tri)
        faces.append(tri)
    out = FaceSheet()
    out.v, out.f, out.region = v, faces, region
    return out


def regions_text(region, what):
    lines = ["# %s: one line per OBJ vertex, 0 = upper face (skull), "
             "1 = lower face (mandible)" % what]
    lines.extend(str(r) for r in region)
    return "\n".join(lines) + "\n"


def glb_bytes(verts, faces, region):
    """glTF 2.0 binary: one skinned mesh (POSITION float32, uint32 indices,
    JOINTS_0/WEIGHTS_0), a skin with joints 'skull' and 'jaw' (identity
    inverse bind matrices), and the joint nodes at the origin."""
    n = len(verts)
    pos = b"".join(struct.pack("<3f", *p) for p in verts)
    idx = b"".join(struct.pack("<3I", *f) for f in faces)
    joints = b"".join(struct.pack("<4B", r, 0, 0, 0) for r in region)
    weights = b"".join(struct.pack("<4f", 1.0, 0.0, 0.0, 0.0)
                       for _ in region)
    ident = struct.pack("<16f", 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0,
                        0, 0, 0, 1)
    ibm = ident + ident
    chunks = [pos, idx, joints, weights, ibm]
    views, offset, blob = [], 0, b""
    for k, data in enumerate(chunks):
        pad = (-len(blob)) % 4
        blob += b"\0" * pad
        view = {"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)}
        if k == 0 or k == 2 or k == 3:
            view["target"] = 34962
        elif k == 1:
            view["target"] = 34963
        views.append(view)
        blob += data
    blob += b"\0" * ((-len(blob)) % 4)
    f32 = [struct.unpack("<f", struct.pack("<f", c))[0]
           for p in verts for c in p]
    mins = [min(f32[k::3]) for k in range(3)]
    maxs = [max(f32[k::3]) for k in range(3)]
    doc = {
        "asset": {"version": "2.0", "generator": "jawsim tools/gen_assets.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 2]}],
        "nodes": [{"name": "skull", "children": [1]},
                  {"name": "jaw"},
                  {"name": "face", "mesh": 0, "skin": 0}],
        "skins": [{"joints": [0, 1], "inverseBindMatrices": 4,
                   "skeleton": 0, "name": "skull_jaw"}],
        "meshes": [{"name": "face", "primitives": [{
            "attributes": {"POSITION": 0, "JOINTS_0": 2, "WEIGHTS_0": 3},
            "indices": 1, "mode": 4}]}],
        "buffers": [{"byteLength": len(blob)}],
        "bufferViews": views,
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n,
             "type": "VEC3", "min": mins, "max": maxs},
            {"bufferView": 1, "componentType": 5125, "count": 3 * len(faces),
             "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5121, "count": n,
             "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": n,
             "type": "VEC4"},
            {"bufferView": 4, "componentType": 5126, "count": 2,
             "type": "MAT4"}],
    }
    js = json.dumps(doc, sort_keys=True, separators=(",", ":")).encode()
    js += b" " * ((-len(js)) % 4)
    total = 12 + 8 + len(js) + 8 + len(blob)
    return (struct.pack("<4sII", b"glTF", 2, total)
            + struct.pack("<I4s", len(js), b"JSON") + js
            + struct.pack("<I4s", len(blob), b"BIN\0") + blob)


def rounded(verts):
    """Positions as written to the OBJ (6 decimals), reused for the GLB so
    both files describe the same points."""
    return [tuple(float(fmt(c)) for c in p) for p in verts]


def write_face(out, name, sheet, header):
    verts = rounded(sheet.v)
    mesh = Mesh()
    mesh.v, mesh.f = verts, sheet.f
    write_text(os.path.join(out, name + ".obj"), obj_text(
        [(name, mesh)], header + FRAME_NOTE))
    write_text(os.path.join(out, name + ".regions"),
               regions_text(sheet.region, name + ".obj"))


def write_heads(out, bones, resolutions):
    """The closed heads: head_coarse, head, head_fine (the faces' columns
    and rows at the front, continued round the head)."""
    env = head_envelope([as_float_mesh(b) for b in bones])
    skin = skin_radius_grid(env, head_tissue_thickness)
    smooth_side_of_face(skin, env)
    write_text(os.path.join(out, "eyes.obj"), obj_text(
        build_eyes(skin), ["jawsim eyeballs, fixed to the skull: per eye "
                           "(R = -X, L = +X) pupil, iris and sclera, which "
                           "together close a sphere of radius %.1f mm, and "
                           "the caruncle, a lens in the fissure's medial "
                           "corner" % (EYE_RADIUS * 1000.0)]
        + FRAME_NOTE))
    for name, n_theta in resolutions:
        sheet = build_head(skin, n_theta)
        header = ["jawsim head skin (outer layer): closed over the head, "
                  "open at the neck cut; mouth slit cut between the corners",
                  "grid %d x %d (theta x phi) and a scalp cap of %d rings, "
                  "regions in %s.regions"
                  % (sheet.meta["n_theta"], sheet.meta["n_phi"],
                     sheet.meta["n_cap"], name)]
        write_face(out, name, sheet, header)
        with open(os.path.join(out, name + ".glb"), "wb") as fh:
            fh.write(glb_bytes(rounded(sheet.v), sheet.f, sheet.region))


def write_faces(out, bones, resolutions):
    env = bone_envelope([as_float_mesh(b) for b in bones])
    skin = skin_radius_grid(env)
    for name, n_theta in resolutions:
        sheet = build_face(skin, n_theta)
        header = ["jawsim face skin (outer layer), open sheet; mouth slit cut "
                  "between the corners",
                  "grid %d x %d (theta x phi), regions in %s.regions"
                  % (sheet.meta["n_theta"], sheet.meta["n_phi"], name)]
        write_face(out, name, sheet, header)
        with open(os.path.join(out, name + ".glb"), "wb") as fh:
            fh.write(glb_bytes(rounded(sheet.v), sheet.f, sheet.region))
        if name == "face":
            seam = face_with_seam(sheet)
            write_face(out, "face_seams", seam, [
                "jawsim face.obj with its midline column duplicated (a seam):"
                " welding by position gives face.obj's lattice"])


# ----------------------------------------------------------------------------
# Driver.
# ----------------------------------------------------------------------------
FRAME_NOTE = ["units: metres; +Y up, +Z forward, +X to the subject's left",
              "origin: midpoint of the condyle centres (+-0.05, 0, 0); "
              "hinge axis = X"]


def write_bones_and_teeth(out):
    low, up = tooth_layout()
    upper = build_arch_teeth(True, up, UPPER_TEETH)
    lower = build_arch_teeth(False, low, LOWER_TEETH)
    write_text(os.path.join(out, "upper_teeth.obj"), obj_text(
        upper, ["jawsim upper dental arch: one convex object per crown"]
        + FRAME_NOTE))
    write_text(os.path.join(out, "lower_teeth.obj"), obj_text(
        lower, ["jawsim lower dental arch: one convex object per crown"]
        + FRAME_NOTE))
    mand = build_mandible(low)
    write_text(os.path.join(out, "mandible.obj"), obj_text(
        [("mandible", mand)], ["jawsim mandible (body, rami, condyles)"]
        + FRAME_NOTE))
    skull, _ = build_skull(up)
    write_text(os.path.join(out, "skull.obj"), obj_text(
        [("skull", skull)], ["jawsim skull with maxilla"] + FRAME_NOTE))
    return [skull, mand] + [m for _, m in upper] + [m for _, m in lower]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "assets", "meshes"))
    ap.add_argument("--face-res", type=int, default=None,
                    help="write only face.* and head.* with this many grid "
                    "columns "
                    "(odd; default: face_coarse/face/face_fine at %s)"
                    % "/".join(str(v) for v in FACE_RES.values()))
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    bones = write_bones_and_teeth(args.out)
    if args.face_res is not None:
        n = args.face_res | 1
        write_faces(args.out, bones, [("face", n)])
        write_heads(args.out, bones, [("head", n)])
        return 0
    write_faces(args.out, bones, list(FACE_RES.items()))
    write_heads(args.out, bones, list(HEAD_RES.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
