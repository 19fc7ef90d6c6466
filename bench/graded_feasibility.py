#!/usr/bin/python3
"""How few tets can a graded field give on one input? (issue 4's "at most a third" target)

The graded field of the sizing benchmark is l(x) = l_B + (l_V - l_B) D(x), D the distance to the
nearest interface (the outer boundary included) over its largest value, l_V = 8 l_B. A mesh that
follows a field l has about as many tets as the integral of l^-3 over the volume, so the ratio of
graded to uniform (l_B) tets is about the mean of (l_B / l)^3 over the materials. That is the
"ideal" ratio. But no tet can be much larger than its distance to the interfaces around it: an
edge of a material tet stays inside its material, so where l exceeds about twice the distance d
to the nearest interface the mesh cannot follow it. The "capped" ratio takes l = max(l_B, min(l,
2 d)); a benchmark input whose l_V is large against its largest distance gets little from the
field whatever the remesher does. The "graded" ratio is the field mavr builds by default, whose
size grows by at most G - 1 (G = 2: 1) per unit of distance (the gradation, MMG's hgrad): a field
the edges can follow, which a steeper one is not near the interfaces (an edge leaving the
interface along the gradient, of length l, has its midpoint's target l_B + s l / 2 at slope s).

With `--outputs UNIFORM GRADED` (the uniform and graded outputs at L_B) it also counts what the
interfaces alone cost: every interface facet is the face of a tet on each of its sides (the
outer boundary's, on one), so the "sided facets" are a floor no mesh at l_B gets under, and a
third of the uniform tets allows only so many tets per sided facet. The graded outputs of the
benchmark's inputs spend 1.6 to 2.8 (session 20).

  /usr/bin/python3 bench/graded_feasibility.py IN.mesh L_B [--volume-rel 8] [--gradation G]
                   [--outputs UNIFORM.mesh GRADED.mesh]

IN is an ASCII Medit mesh (a label image: its naive mesh from `mavr convert`). Prints one JSON
line. Needs numpy and scipy (Debian's python3-numpy, python3-scipy).
"""
import argparse
import json
import os
import sys

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hausdorff_floor import read_medit  # noqa: E402


def classified_facets(tets, labels):
    """(sorted facet keys, indices of the outer boundary's, indices of those between two labels):
    a facet of one tet is on the outer boundary unless that tet is background (label <= 0)."""
    faces = np.concatenate([tets[:, [1, 2, 3]], tets[:, [0, 2, 3]], tets[:, [0, 1, 3]], tets[:, [0, 1, 2]]])
    owner = np.tile(labels, 4)
    key = np.sort(faces, axis=1)
    order = np.lexsort(key.T[::-1])
    key, owner = key[order], owner[order]
    starts = np.r_[0, np.nonzero(np.any(key[1:] != key[:-1], axis=1))[0] + 1]
    counts = np.diff(np.r_[starts, len(key)])
    single = starts[counts == 1]
    double = starts[(counts == 2)]
    return key, single[owner[single] > 0], double[owner[double] != owner[double + 1]]


def interface_facets(tets, labels):
    """Facets between two different labels (label 0 and the outside count), as vertex triples."""
    key, outer, differ = classified_facets(tets, labels)
    return key[np.r_[outer, differ]]


def sided_facets(path):
    """(material tets, sided interface facets) of an output: facets between two materials count
    twice (a tet on each side), facets of one material tet once (the outer boundary)."""
    _, rows = read_medit(path)
    rows = np.array(rows, np.int64)
    rows = rows[rows[:, 4] > 0] if (rows[:, 4] > 0).any() else rows
    _, outer, differ = classified_facets(rows[:, :4], np.maximum(rows[:, 4], 1))
    return len(rows), len(outer) + 2 * len(differ)


def surface_samples(points, facets, n, rng):
    a, b, c = points[facets[:, 0]], points[facets[:, 1]], points[facets[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    pick = rng.choice(len(facets), n, p=area / area.sum())
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    return a[pick] + u[:, None] * (b[pick] - a[pick]) + v[:, None] * (c[pick] - a[pick])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mesh")
    ap.add_argument("size_boundary", type=float, help="l_B, absolute")
    ap.add_argument("--volume-rel", type=float, default=8.0, help="l_V / l_B (default 8)")
    ap.add_argument("--samples", type=int, default=200000)
    ap.add_argument("--gradation", type=float, default=2.0,
                    help="G of the graded ratio (default 2, mavr's default for a distance field)")
    ap.add_argument("--outputs", nargs=2, metavar=("UNIFORM", "GRADED"),
                    help="the uniform and graded outputs at L_B: tets per sided interface facet")
    args = ap.parse_args()
    vertices, tet_rows = read_medit(args.mesh)
    points = np.array(vertices, float)
    rows = np.array(tet_rows, np.int64)
    tets, labels = rows[:, :4], rows[:, 4]
    if (labels <= 0).all():
        labels = np.ones_like(labels)  # reference 0 everywhere: one material
    rng = np.random.default_rng(1)
    tree = cKDTree(surface_samples(points, interface_facets(tets, labels), 2 * args.samples, rng))
    material = tets[labels > 0]
    corners = points[material]
    volume = np.abs(np.einsum("ij,ij->i", np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]),
                              corners[:, 3] - corners[:, 0])) / 6.0
    pick = rng.choice(len(material), args.samples, p=volume / volume.sum())
    weights = rng.dirichlet([1, 1, 1, 1], args.samples)
    x = np.einsum("ij,ijk->ik", weights, corners[pick])
    d, _ = tree.query(x)
    lb, lv = args.size_boundary, args.size_boundary * args.volume_rel
    size = lb + (lv - lb) * d / d.max()
    capped = np.maximum(lb, np.minimum(size, 2.0 * d))
    graded = np.minimum(size, lb + (args.gradation - 1.0) * d)  # the size grows by at most G - 1 per unit distance
    out = {}
    if args.outputs:
        uniform_tets, _ = sided_facets(args.outputs[0])
        graded_tets, graded_sided = sided_facets(args.outputs[1])
        out = {"uniform_tets": uniform_tets, "graded_tets": graded_tets, "graded_sided_facets": graded_sided,
               "graded_tets_per_sided_facet": graded_tets / graded_sided,
               "third_allows_tets_per_sided_facet": uniform_tets / 3.0 / graded_sided}
    print(json.dumps({"input": os.path.basename(args.mesh), "l_B": lb, "l_V": lv, "max_distance": float(d.max()),
                      "l_V_over_max_distance": lv / float(d.max()),
                      "ideal_ratio": float(np.mean((lb / size) ** 3)),
                      "capped_ratio": float(np.mean((lb / capped) ** 3)),
                      "gradation": args.gradation, "graded_ratio": float(np.mean((lb / graded) ** 3)), **out}))


if __name__ == "__main__":
    main()
