#!/usr/bin/python3
"""Where an output's interfaces are farthest from the input's, and how far they really are.

meshcheck's interface Hausdorff distance (`hausdorff_rel_max`) is the largest distance from a
random sample of one interface to the nearest *sample* of the other (60 000 per interface plus
the vertices). This script takes meshcheck's own sampling (its functions, imported from the
meshcheck file: the same seed, the same samples) and reports, per interface of the input:

  sampled   meshcheck's value (sample to nearest sample), relative to the input's diagonal
  exact     the same samples' distances to the other interface's triangles (exact point-triangle
            distances), relative to the diagonal: what the surfaces' distance is once the
            sampling's spacing is taken out
  where     the sample farthest from the other surface (input -> output, or output -> input)

Use it to tell a real gap from meshcheck's resolution (bench/hausdorff_floor.py measures that
resolution as a number) and to find the place to look at.

  bench/interface_distance.py IN OUT [OUT ...] [--top N] [--meshcheck PATH]

Needs numpy and scipy (run with /usr/bin/python3, as meshcheck).
"""
import argparse
import importlib.machinery
import importlib.util

import numpy as np
from scipy.spatial import cKDTree

MESHCHECK = "/work/shared/tools/meshcheck"


def load_meshcheck(path):
    loader = importlib.machinery.SourceFileLoader("meshcheck", path)
    spec = importlib.util.spec_from_loader("meshcheck", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def point_triangle_distances(p, a, b, c):
    """Distance from each p[i] to triangle (a[i], b[i], c[i]) (closest point by Voronoi regions)."""
    ab, ac = b - a, c - a
    ap, bp, cp = p - a, p - b, p - c
    d1, d2 = (ab * ap).sum(1), (ac * ap).sum(1)
    d3, d4 = (ab * bp).sum(1), (ac * bp).sum(1)
    d5, d6 = (ab * cp).sum(1), (ac * cp).sum(1)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2

    def ratio(num, den):
        return num / np.where(den == 0, np.inf, den)

    denom = va + vb + vc
    v, w = ratio(vb, denom), ratio(vc, denom)
    closest = a + ab * v[:, None] + ac * w[:, None]  # inside the face
    regions = [  # (mask, point), later ones win, as the region tests are exclusive
        ((va <= 0) & (d4 >= d3) & (d5 >= d6), b + (c - b) * ratio(d4 - d3, (d4 - d3) + (d5 - d6))[:, None]),
        ((vb <= 0) & (d2 >= 0) & (d6 <= 0), a + ac * ratio(d2, d2 - d6)[:, None]),
        ((vc <= 0) & (d1 >= 0) & (d3 <= 0), a + ab * ratio(d1, d1 - d3)[:, None]),
        ((d6 >= 0) & (d5 <= d6), c),
        ((d3 >= 0) & (d4 <= d3), b),
        ((d1 <= 0) & (d2 <= 0), a),
    ]
    for mask, point in regions:
        closest[mask] = point[mask]
    return np.linalg.norm(closest - p, axis=1)


def distances_to_surface(samples, points, triangles, candidates=32):
    """Exact distance from each sample to the triangles, among the `candidates` triangles whose
    centroids are nearest (plus every triangle when there are fewer)."""
    centroids = points[triangles].mean(axis=1)
    k = min(candidates, len(triangles))
    _, nearest = cKDTree(centroids).query(samples, k=k)
    nearest = nearest.reshape(len(samples), k)
    best = np.full(len(samples), np.inf)
    for j in range(k):
        t = triangles[nearest[:, j]]
        best = np.minimum(best, point_triangle_distances(samples, points[t[:, 0]], points[t[:, 1]], points[t[:, 2]]))
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("input")
    ap.add_argument("outputs", nargs="+")
    ap.add_argument("--top", type=int, default=3, help="interfaces listed per output, worst first")
    ap.add_argument("--meshcheck", default=MESHCHECK)
    args = ap.parse_args()
    mc = load_meshcheck(args.meshcheck)
    a, (pa, fa, loa, hia) = mc.stats(args.input)
    diagonal = float(np.linalg.norm(pa.max(axis=0) - pa.min(axis=0)))
    for out in args.outputs:
        _, (pb, fb, lob, hib) = mc.stats(out)
        rows = []
        for key in a["signature"]["interfaces"]:
            x, y = map(int, key.split("-"))
            ta, tb = fa[(loa == x) & (hia == y)], fb[(lob == x) & (hib == y)]
            if not len(ta) or not len(tb):
                continue
            sa, sb = mc.sample_surface(pa, ta, 60000), mc.sample_surface(pb, tb, 60000)
            near_ab, near_ba = cKDTree(sb).query(sa)[0], cKDTree(sa).query(sb)[0]
            exact_ab, exact_ba = distances_to_surface(sa, pb, tb), distances_to_surface(sb, pa, ta)
            if exact_ab.max() >= exact_ba.max():
                where, direction = sa[exact_ab.argmax()], "input -> output"
            else:
                where, direction = sb[exact_ba.argmax()], "output -> input"
            rows.append((max(near_ab.max(), near_ba.max()) / diagonal,
                         max(exact_ab.max(), exact_ba.max()) / diagonal, key, where, direction))
        rows.sort(key=lambda r: -r[0])
        print(f"{out}: sampled {rows[0][0]:.3e}, exact {max(r[1] for r in rows):.3e} (of the diagonal {diagonal:.4g})")
        for sampled, exact, key, where, direction in rows[:args.top]:
            at = ", ".join(f"{c:.3g}" for c in where)
            print(f"  {key:>8}  sampled {sampled:.3e}  exact {exact:.3e}  farthest ({direction}) at ({at})")


if __name__ == "__main__":
    main()
