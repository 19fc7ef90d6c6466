#!/usr/bin/env python3
"""The resolution of meshcheck's interface Hausdorff distance on one input.

meshcheck measures the distance between two interfaces from random surface samples (60 000 per
interface plus the vertices, nearest sample by a k-d tree), so two different triangulations of
the *same* surface do not measure 0: the result has a floor set by the sample spacing. This
script measures that floor for an input: it splits every tet of the input into 8 (red
refinement: the edge midpoints, so the refined interfaces are exactly the input's) and runs
`meshcheck compare INPUT REFINED`. Any distance at or below the floor is below what meshcheck can
tell apart; the issue's bound (half the target over the bounding-box diagonal) is only measurable
where it is above the floor.

  bench/hausdorff_floor.py IN.mesh [--meshcheck PATH]   prints {"floor": ..., "diagonal": ...}

Python standard library only (Medit ASCII meshes, as the benchmark inputs and mavr's naive image
meshes are); meshcheck runs as a subprocess with its own interpreter.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

MESHCHECK = "/work/shared/tools/meshcheck"

# The 8 children of tet (a, b, c, d) in terms of its corners 0-3 and edge midpoints 4-9
# (ab, ac, ad, bc, bd, cd): 4 corner tets and the octahedron cut along its diagonal ac-bd.
_CHILDREN = [(0, 4, 5, 6), (4, 1, 7, 8), (5, 7, 2, 9), (6, 8, 9, 3),
             (4, 5, 6, 8), (4, 5, 7, 8), (5, 6, 8, 9), (5, 7, 8, 9)]
_EDGES = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]


def read_medit(path):
    """(vertices [(x, y, z)], tets [(i0, i1, i2, i3, ref)]) of an ASCII Medit mesh (0-based)."""
    with open(path) as f:
        tokens = f.read().split()
    vertices, tets = [], []
    k = 0
    while k < len(tokens):
        word = tokens[k]
        if word == "Vertices":
            n = int(tokens[k + 1])
            vals = tokens[k + 2:k + 2 + 4 * n]
            vertices = [(float(vals[4 * i]), float(vals[4 * i + 1]), float(vals[4 * i + 2]))
                        for i in range(n)]
            k += 2 + 4 * n
        elif word == "Tetrahedra":
            n = int(tokens[k + 1])
            vals = tokens[k + 2:k + 2 + 5 * n]
            tets = [tuple(int(vals[5 * i + j]) - (1 if j < 4 else 0) for j in range(5))
                    for i in range(n)]
            k += 2 + 5 * n
        else:
            k += 1
    if not vertices or not tets:
        raise ValueError(f"{path}: no Vertices or no Tetrahedra section")
    return vertices, tets


def _orient(p, q, r, s):
    u = [q[i] - p[i] for i in range(3)]
    v = [r[i] - p[i] for i in range(3)]
    w = [s[i] - p[i] for i in range(3)]
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
            + u[2] * (v[0] * w[1] - v[1] * w[0]))


def red_refine(vertices, tets):
    """Every tet split into 8 at its edge midpoints; children keep the parent's orientation sign."""
    out_vertices = list(vertices)
    midpoint = {}

    def mid(a, b):
        key = (a, b) if a < b else (b, a)
        m = midpoint.get(key)
        if m is None:
            pa, pb = vertices[a], vertices[b]
            m = len(out_vertices)
            out_vertices.append(tuple(0.5 * (pa[i] + pb[i]) for i in range(3)))
            midpoint[key] = m
        return m

    out_tets = []
    for t in tets:
        corners = list(t[:4])
        nodes = corners + [mid(corners[i], corners[j]) for i, j in _EDGES]
        parent_sign = _orient(*(vertices[v] for v in corners))
        for child in _CHILDREN:
            v = [nodes[i] for i in child]
            if (_orient(*(out_vertices[i] for i in v)) > 0) != (parent_sign > 0):
                v[0], v[1] = v[1], v[0]
            out_tets.append((*v, t[4]))
    return out_vertices, out_tets


def write_medit(path, vertices, tets):
    with open(path, "w") as f:
        f.write(f"MeshVersionFormatted 2\nDimension 3\nVertices\n{len(vertices)}\n")
        f.writelines(f"{x!r} {y!r} {z!r} 0\n" for x, y, z in vertices)
        f.write(f"Tetrahedra\n{len(tets)}\n")
        f.writelines(f"{a + 1} {b + 1} {c + 1} {d + 1} {r}\n" for a, b, c, d, r in tets)
        f.write("End\n")


def diagonal(vertices):
    return math.dist([min(p[i] for p in vertices) for i in range(3)],
                     [max(p[i] for p in vertices) for i in range(3)])


def measure(path, meshcheck=MESHCHECK, timeout=1800.0):
    """{"floor": meshcheck's hausdorff_rel_max between the input and its refinement,
    "diagonal": the input's bounding-box diagonal}."""
    vertices, tets = read_medit(path)
    fine_vertices, fine_tets = red_refine(vertices, tets)
    with tempfile.TemporaryDirectory() as tmp:
        fine = os.path.join(tmp, "refined.mesh")
        write_medit(fine, fine_vertices, fine_tets)
        run = subprocess.run([meshcheck, "compare", path, fine, "--json"], capture_output=True,
                             text=True, timeout=timeout)
    if run.returncode != 0:
        raise RuntimeError(f"meshcheck failed on {path}: {run.stderr.strip()[-300:]}")
    data = json.loads(run.stdout.strip().splitlines()[-1])
    if not data.get("topology_preserved"):
        raise RuntimeError(f"{path}: the refined copy does not keep the topology (a bug here)")
    return {"floor": data["hausdorff_rel_max"], "diagonal": diagonal(vertices)}


def main(argv):
    meshcheck = MESHCHECK
    if len(argv) == 3 and argv[1] == "--meshcheck":
        meshcheck = argv[2]
    elif len(argv) != 1:
        print(__doc__)
        return 2
    print(json.dumps(measure(argv[0], meshcheck)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
