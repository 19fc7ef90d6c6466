#!/usr/bin/python3
"""Features benchmark (issue 5): sharp creases of fandisk and a user polyline on
cgal_sphere.mesh, through `mavr remesh`.

  /usr/bin/python3 bench/run_features_bench.py --mavr build/mavr [--out bench-out/features]

1. fandisk.off is tetrahedralized with TetGen (`tetgen -pq1.2` by default) and
   remeshed at 1x and 2x its mean boundary edge length with --features none,
   angle and vsa. Input creases = edges of the input surface whose facet normals
   differ by more than 40 degrees (computed here, independently of mavr).
   Reported: the Hausdorff distance between the input creases and the output
   feature edges (Medit Edges; input->output, and symmetric), the distance from
   the input creases to the output boundary surface (rounding shows here), and
   the crease angle error: for every input crease edge, the normal angle of the
   nearest output boundary edge minus the input's (median, 95th percentile).
2. A polyline drawn along surface edges of cgal_sphere.mesh (a quarter great
   circle) is given with --feature-curves; the output must hold it as one
   chain with its two end corners, at 0.5x (refinement) and 2x (coarsening),
   and with --freeze-feature-vertices every input polyline vertex is in the
   output at its exact coordinates.
3. An SVG rendering of fandisk's boundary with the feature lines, before and
   after (written next to the table).
Needs numpy and scipy (Debian python3-numpy, python3-scipy) and tetgen.
"""
import argparse, heapq, math, os, re, subprocess, sys, time
import numpy as np
from scipy.spatial import cKDTree

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.join(HERE, '..', '..', 'shared', 'data')


def read_medit(path):
    """Vertices, Tetrahedra (+ref), Edges (+ref), Corners of an ASCII Medit file."""
    toks = open(path).read().split()
    i, out = 0, {'edges': np.zeros((0, 2), int), 'edge_refs': np.zeros(0, int), 'corners': np.zeros(0, int)}
    while i < len(toks):
        k = toks[i]
        if k == 'Vertices':
            n = int(toks[i + 1]); a = np.array(toks[i + 2:i + 2 + 4 * n], float).reshape(n, 4)
            out['points'] = a[:, :3]; i += 2 + 4 * n
        elif k == 'Tetrahedra':
            n = int(toks[i + 1]); a = np.array(toks[i + 2:i + 2 + 5 * n], int).reshape(n, 5)
            out['tets'] = a[:, :4] - 1; out['labels'] = a[:, 4]; i += 2 + 5 * n
        elif k == 'Triangles':
            n = int(toks[i + 1]); i += 2 + 4 * n
        elif k == 'Edges':
            n = int(toks[i + 1]); a = np.array(toks[i + 2:i + 2 + 3 * n], int).reshape(n, 3)
            out['edges'] = a[:, :2] - 1; out['edge_refs'] = a[:, 2]; i += 2 + 3 * n
        elif k in ('Corners', 'RequiredVertices', 'Ridges'):
            n = int(toks[i + 1]); a = np.array(toks[i + 2:i + 2 + n], int)
            if k == 'Corners': out['corners'] = a - 1
            i += 2 + n
        else:
            i += 1
    return out


def write_medit(path, points, tets):
    with open(path, 'w') as f:
        f.write('MeshVersionFormatted 2\nDimension 3\nVertices\n%d\n' % len(points))
        for p in points: f.write('%.17g %.17g %.17g 0\n' % tuple(p))
        f.write('Tetrahedra\n%d\n' % len(tets))
        for t in tets: f.write('%d %d %d %d 1\n' % tuple(t + 1))
        f.write('End\n')


def tetgen(off, switches, workdir):
    base = os.path.join(workdir, 'fandisk')
    with open(off) as src, open(base + '.off', 'w') as dst: dst.write(src.read())
    subprocess.run(['tetgen', switches + 'Q', base + '.off'], check=True)
    def rows(fn):
        for line in open(fn):
            line = line.split('#')[0].split()
            if line: yield line
    node = list(rows(base + '.1.node')); n = int(node[0][0]); first = int(node[1][0])
    pts = np.array([[float(x) for x in r[1:4]] for r in node[1:n + 1]])
    ele = list(rows(base + '.1.ele')); m = int(ele[0][0])
    tets = np.array([[int(x) - first for x in r[1:5]] for r in ele[1:m + 1]])
    out = os.path.join(workdir, 'fandisk.mesh')
    write_medit(out, pts, tets)
    return out


def boundary_triangles(mesh):
    """Faces of material tets with no material tet on the other side, oriented outward."""
    tets, lab = mesh['tets'], mesh['labels']
    tets = tets[lab > 0]
    faces = np.concatenate([tets[:, [1, 2, 3]], tets[:, [0, 3, 2]], tets[:, [0, 1, 3]], tets[:, [0, 2, 1]]])
    key = np.sort(faces, axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    tri = faces[cnt[inv.ravel()] == 1]
    P = mesh['points']
    # orient outward: the face normal must point away from its tet's 4th vertex
    opp = np.concatenate([tets[:, 0], tets[:, 1], tets[:, 2], tets[:, 3]])[cnt[inv.ravel()] == 1]
    n = np.cross(P[tri[:, 1]] - P[tri[:, 0]], P[tri[:, 2]] - P[tri[:, 0]])
    flip = np.einsum('ij,ij->i', n, P[opp] - P[tri[:, 0]]) > 0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    return tri


def edge_angles(P, tri):
    """Edges of a closed triangle surface with the angle (deg) between their two facet normals."""
    n = np.cross(P[tri[:, 1]] - P[tri[:, 0]], P[tri[:, 2]] - P[tri[:, 0]])
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    f = np.tile(np.arange(len(tri)), 3)
    key = np.sort(e, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    key, f = key[order], f[order]
    same = np.all(key[1:] == key[:-1], axis=1)
    idx = np.nonzero(same)[0]
    edges = key[idx]
    cosang = np.clip(np.einsum('ij,ij->i', n[f[idx]], n[f[idx + 1]]), -1, 1)
    return edges, np.degrees(np.arccos(cosang))


def sample_segments(P, edges, step):
    pts = []
    for a, b in edges:
        p, q = P[a], P[b]
        k = max(1, int(math.ceil(np.linalg.norm(q - p) / step)))
        t = np.linspace(0, 1, k + 1)[:, None]
        pts.append(p + t * (q - p))
    return np.concatenate(pts) if pts else np.zeros((0, 3))


def point_triangle_distance(X, A, B, C):
    """Exact distance from points X[i] to triangles (A[i], B[i], C[i]) (Ericson's closest point)."""
    ab, ac, ap = B - A, C - A, X - A
    d1, d2 = np.einsum('ij,ij->i', ab, ap), np.einsum('ij,ij->i', ac, ap)
    bp = X - B; d3, d4 = np.einsum('ij,ij->i', ab, bp), np.einsum('ij,ij->i', ac, bp)
    cp = X - C; d5, d6 = np.einsum('ij,ij->i', ab, cp), np.einsum('ij,ij->i', ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    denom = np.where(np.abs(va + vb + vc) > 0, va + vb + vc, 1)
    v, w = vb / denom, vc / denom
    Q = A + v[:, None] * ab + w[:, None] * ac
    def seg(P0, P1):
        d = P1 - P0; t = np.clip(np.einsum('ij,ij->i', X - P0, d) / np.maximum(np.einsum('ij,ij->i', d, d), 1e-300), 0, 1)
        return P0 + t[:, None] * d
    cand = [Q, seg(A, B), seg(B, C), seg(C, A)]
    inside = (va >= 0) & (vb >= 0) & (vc >= 0)
    dist = np.stack([np.linalg.norm(X - c, axis=1) for c in cand])
    dist[0, ~inside] = np.inf
    return dist.min(axis=0)


def distance_to_surface(X, P, tri, k=12):
    cent = P[tri].mean(axis=1)
    _, idx = cKDTree(cent).query(X, k=k)
    best = np.full(len(X), np.inf)
    for j in range(k):
        t = tri[idx[:, j]]
        best = np.minimum(best, point_triangle_distance(X, P[t[:, 0]], P[t[:, 1]], P[t[:, 2]]))
    return best


def run(cmd, log):
    t0 = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    with open(log, 'w') as f: f.write(' '.join(cmd) + '\n' + r.stderr + r.stdout)
    if r.returncode != 0:
        sys.exit('failed: %s\n%s' % (' '.join(cmd), r.stderr[-2000:]))
    m = re.search(r'dihedral \[([\d.]+), ([\d.]+)\]', r.stderr)
    return time.time() - t0, (float(m.group(1)), float(m.group(2))) if m else (float('nan'), float('nan'))


def meshcheck(tool, inp, out):
    """(topology preserved, interface Hausdorff / diagonal) from `meshcheck compare --json`."""
    import json
    if not os.path.exists(tool): return '-', float('nan')
    r = subprocess.run(['/usr/bin/python3', tool, 'compare', inp, out, '--json'], capture_output=True, text=True)
    try:
        d = json.loads(r.stdout)
        return ('yes' if d['topology_preserved'] else 'NO'), float(d['hausdorff_rel_max'])
    except Exception:
        return 'error', float('nan')


def project_svg(panels, path, title):
    """panels: list of (caption, P, tri, feature_edges): orthographic view, painter's algorithm."""
    W, H = 520, 440
    az, el = math.radians(-50), math.radians(25)
    R = np.array([[math.cos(az), -math.sin(az), 0], [math.sin(az), math.cos(az), 0], [0, 0, 1]])
    E = np.array([[1, 0, 0], [0, math.cos(el), -math.sin(el)], [0, math.sin(el), math.cos(el)]])
    M = E @ R
    allP = np.concatenate([p[1] for p in panels])
    V = allP @ M.T
    lo, hi = V.min(axis=0), V.max(axis=0)
    s = 0.9 * min(W / (hi[0] - lo[0]), (H - 40) / (hi[2] - lo[2]))
    def xy(Q):
        V = Q @ M.T
        return np.stack([(V[:, 0] - (lo[0] + hi[0]) / 2) * s + W / 2, -(V[:, 2] - (lo[2] + hi[2]) / 2) * s + H / 2 + 10], 1), V[:, 1]
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d">' % (W * len(panels), H + 30),
           '<rect width="100%%" height="100%%" fill="white"/><text x="10" y="20" font-size="15" font-family="sans-serif">%s</text>' % title]
    light = np.array([0.3, -0.8, 0.5]); light /= np.linalg.norm(light)
    for k, (caption, P, tri, fe) in enumerate(panels):
        X, depth = xy(P)
        X[:, 0] += k * W
        n = np.cross(P[tri[:, 1]] - P[tri[:, 0]], P[tri[:, 2]] - P[tri[:, 0]])
        n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
        view = M.T @ np.array([0, -1, 0])  # towards the viewer
        front = n @ view > 0
        order = np.argsort(-depth[tri].mean(axis=1))
        out.append('<g stroke="none">')
        for t in order:
            if not front[t]: continue
            c = int(60 + 170 * max(0.0, float(n[t] @ light)))
            pts = ' '.join('%.1f,%.1f' % tuple(X[v]) for v in tri[t])
            out.append('<polygon points="%s" fill="rgb(%d,%d,%d)"/>' % (pts, c, c, min(255, c + 20)))
        out.append('</g><g stroke="#d62728" stroke-width="1.6">')
        for a, b in fe:
            if depth[a] + depth[b] > 2 * np.median(depth) + 0.25 * (hi[1] - lo[1]): continue  # hide the back
            out.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f"/>' % (X[a, 0], X[a, 1], X[b, 0], X[b, 1]))
        out.append('</g><text x="%d" y="%d" font-size="13" font-family="sans-serif">%s</text>' % (k * W + 10, H + 22, caption))
    out.append('</svg>')
    with open(path, 'w') as f: f.write('\n'.join(out))


def write_png(path, img):
    """img: H x W x 3 uint8 array -> PNG (zlib, no dependency)."""
    import struct, zlib
    h, w, _ = img.shape
    raw = b''.join(b'\x00' + img[y].tobytes() for y in range(h))
    def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
    with open(path, 'wb') as f:
        f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0)) +
                chunk(b'IDAT', zlib.compress(raw, 6)) + chunk(b'IEND', b''))


def project_png(panels, path, W=520, H=440):
    """The same views as project_svg, rasterized with a z-buffer (numpy)."""
    az, el = math.radians(-50), math.radians(25)
    R = np.array([[math.cos(az), -math.sin(az), 0], [math.sin(az), math.cos(az), 0], [0, 0, 1]])
    E = np.array([[1, 0, 0], [0, math.cos(el), -math.sin(el)], [0, math.sin(el), math.cos(el)]])
    M = E @ R
    V = np.concatenate([p[1] for p in panels]) @ M.T
    lo, hi = V.min(axis=0), V.max(axis=0)
    s = 0.9 * min(W / (hi[0] - lo[0]), H / (hi[2] - lo[2]))
    img = np.full((H, W * len(panels), 3), 255, np.uint8)
    light = np.array([0.3, -0.8, 0.5]); light /= np.linalg.norm(light)
    for k, (_, P, tri, fe) in enumerate(panels):
        V = P @ M.T
        X = np.stack([(V[:, 0] - (lo[0] + hi[0]) / 2) * s + W / 2, -(V[:, 2] - (lo[2] + hi[2]) / 2) * s + H / 2], 1)
        zbuf = np.full((H, W), np.inf)
        n = np.cross(P[tri[:, 1]] - P[tri[:, 0]], P[tri[:, 2]] - P[tri[:, 0]])
        n /= np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]
        sub = img[:, k * W:(k + 1) * W]
        for t in range(len(tri)):
            a, b, c = X[tri[t]]
            x0, x1 = int(max(0, min(a[0], b[0], c[0]))), int(min(W - 1, max(a[0], b[0], c[0]) + 1))
            y0, y1 = int(max(0, min(a[1], b[1], c[1]))), int(min(H - 1, max(a[1], b[1], c[1]) + 1))
            if x1 < x0 or y1 < y0: continue
            gx, gy = np.meshgrid(np.arange(x0, x1 + 1) + 0.5, np.arange(y0, y1 + 1) + 0.5)
            d = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
            if abs(d) < 1e-12: continue
            l1 = ((gx - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (gy - a[1])) / d
            l2 = ((b[0] - a[0]) * (gy - a[1]) - (gx - a[0]) * (b[1] - a[1])) / d
            inside = (l1 >= 0) & (l2 >= 0) & (l1 + l2 <= 1)
            z = V[tri[t, 0], 1] + l1 * (V[tri[t, 1], 1] - V[tri[t, 0], 1]) + l2 * (V[tri[t, 2], 1] - V[tri[t, 0], 1])
            zb = zbuf[y0:y1 + 1, x0:x1 + 1]
            m = inside & (z < zb)
            zb[m] = z[m]
            cval = int(60 + 170 * abs(float(n[t] @ light)))
            sub[y0:y1 + 1, x0:x1 + 1][m] = (cval, cval, min(255, cval + 20))
        for a, b in fe:  # feature lines, depth-tested with a tolerance
            L = max(2, int(np.linalg.norm(X[a] - X[b]) * 2))
            for u in np.linspace(0, 1, L):
                x, y = X[a] * (1 - u) + X[b] * u
                z = V[a, 1] * (1 - u) + V[b, 1] * u
                xi, yi = int(x), int(y)
                if 0 <= xi < W and 0 <= yi < H and z <= zbuf[yi, xi] + 0.01 * (hi[1] - lo[1]):
                    sub[max(0, yi - 1):yi + 1, max(0, xi - 1):xi + 1] = (214, 39, 40)
    write_png(path, img)


def sphere_polyline(mesh, path):
    """A quarter great circle in the plane z = c along surface edges (Dijkstra), written as a polyline file."""
    P = mesh['points']; tri = boundary_triangles(mesh)
    e = np.unique(np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1), axis=0)
    center = P[np.unique(tri)].mean(axis=0); r = np.linalg.norm(P[np.unique(tri)] - center, axis=1).mean()
    bv = np.unique(tri)
    def nearest(d):
        q = center + r * np.asarray(d) / np.linalg.norm(d)
        return bv[np.argmin(np.linalg.norm(P[bv] - q, axis=1))]
    s, t = nearest([1, 0, 0.3]), nearest([0, 1, 0.3])
    adj = {}
    for a, b in e:
        w = np.linalg.norm(P[a] - P[b])
        adj.setdefault(a, []).append((b, w)); adj.setdefault(b, []).append((a, w))
    dist, prev, pq = {s: 0.0}, {}, [(0.0, s)]
    while pq:
        d, u = heapq.heappop(pq)
        if u == t: break
        if d > dist[u]: continue
        for v, w in adj[u]:
            if d + w < dist.get(v, np.inf):
                dist[v] = d + w; prev[v] = u; heapq.heappush(pq, (d + w, v))
    chain = [t]
    while chain[-1] != s: chain.append(prev[chain[-1]])
    chain = chain[::-1]
    with open(path, 'w') as f:
        f.write('# a quarter great circle on cgal_sphere.mesh, along surface edges\npolyline %d 1\n' % len(chain))
        for v in chain: f.write('%.17g %.17g %.17g\n' % tuple(P[v]))
    return P[chain]


def sphere_free_curve(path, z=0.15, n=48):
    """3/4 of the circle of latitude z on the sphere of radius 0.5 (cgal_sphere's vertices lie on it):
    free points, at no vertex and up to 1e-2 off the facets, written as a polyline file."""
    r = math.sqrt(0.25 - z * z)
    a = 0.3 + 1.5 * math.pi * np.arange(n + 1) / n
    pts = np.stack([r * np.cos(a), r * np.sin(a), np.full(n + 1, z)], axis=1)
    with open(path, 'w') as f:
        f.write('# 3/4 of a circle of latitude on the sphere, points at no vertex\npolyline %d 1\n' % len(pts))
        for q in pts: f.write('%.17g %.17g %.17g\n' % tuple(q))
    return pts


def chains_of(edges):
    """Connected components of an edge set and the vertices of degree != 2."""
    parent = {}
    def find(x):
        while parent.setdefault(x, x) != x: x = parent[x]
        return x
    deg = {}
    for a, b in edges:
        parent[find(a)] = find(b); deg[a] = deg.get(a, 0) + 1; deg[b] = deg.get(b, 0) + 1
    comps = len({find(v) for v in deg})
    ends = [v for v, d in deg.items() if d != 2]
    return comps, ends


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--mavr', default=os.path.join(HERE, '..', 'build', 'mavr'))
    ap.add_argument('--out', default='bench-out/features')
    ap.add_argument('--tetgen', default='-pq1.2', help='TetGen switches for fandisk (default -pq1.2)')
    ap.add_argument('--angle', type=float, default=40.0)
    ap.add_argument('--sizes', default='1,2')
    ap.add_argument('--meshcheck', default=os.path.join(HERE, '..', '..', 'shared', 'tools', 'meshcheck'),
                    help='referee for topology and interface Hausdorff distance (skipped if missing)')
    ap.add_argument('--only-sphere', action='store_true', help='only the user polylines on cgal_sphere.mesh')
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    rows = []
    if not args.only_sphere: fandisk(args, rows)
    sphere_curves(args, rows)
    table(args, rows)


def fandisk(args, rows):
    # ---- fandisk ------------------------------------------------------------
    src = tetgen(os.path.join(SHARED, 'surfaces', 'fandisk.off'), args.tetgen, args.out)
    inp = read_medit(src)
    P0 = inp['points']; tri0 = boundary_triangles(inp)
    diag = np.linalg.norm(P0.max(axis=0) - P0.min(axis=0))
    e0, ang0 = edge_angles(P0, tri0)
    crease = e0[ang0 > args.angle]; crease_ang = ang0[ang0 > args.angle]
    step = diag / 4000
    crease_samples = sample_segments(P0, crease, step)
    mids0 = 0.5 * (P0[crease[:, 0]] + P0[crease[:, 1]])
    print('fandisk: %d tets, %d boundary triangles, %d crease edges (> %g deg), diagonal %.4g'
          % (len(inp['tets']), len(tri0), len(crease), args.angle, diag), flush=True)
    renders = {}
    for size in [float(s) for s in args.sizes.split(',')]:
        for mode in ['none', 'angle', 'vsa']:
            out = os.path.join(args.out, 'fandisk_%s_%gx.mesh' % (mode, size))
            cmd = [args.mavr, 'remesh', src, '-o', out, '--size-rel', '%g' % size, '--feature-angle', '%g' % args.angle]
            if mode != 'none':
                cmd += ['--features', mode, '--write-features', out.replace('.mesh', '_input_creases.txt')]
            secs, dih = run(cmd, out.replace('.mesh', '.log'))
            o = read_medit(out)
            P, tri = o['points'], boundary_triangles(o)
            fe = o['edges']
            d_surface = distance_to_surface(crease_samples, P, tri).max() / diag
            if len(fe):
                fs = sample_segments(P, fe, step)
                h_in = cKDTree(fs).query(crease_samples)[0].max() / diag
                h_sym = max(h_in, cKDTree(crease_samples).query(fs)[0].max() / diag)
            else:
                h_in = h_sym = float('nan')
            e1, ang1 = edge_angles(P, tri)
            mids1 = 0.5 * (P[e1[:, 0]] + P[e1[:, 1]])
            # the output boundary edge nearest to each input crease midpoint
            # (point-to-segment distance among the 12 edges of nearest midpoints)
            _, cand = cKDTree(mids1).query(mids0, k=12)
            best_d, nearest = np.full(len(mids0), np.inf), np.zeros(len(mids0), int)
            for j in range(cand.shape[1]):
                A, B = P[e1[cand[:, j], 0]], P[e1[cand[:, j], 1]]
                d = B - A
                t = np.clip(np.einsum('ij,ij->i', mids0 - A, d) / np.einsum('ij,ij->i', d, d), 0, 1)
                dist = np.linalg.norm(mids0 - (A + t[:, None] * d), axis=1)
                better = dist < best_d
                best_d[better], nearest[better] = dist[better], cand[better, j]
            err = np.abs(ang1[nearest] - crease_ang)
            topo, haus = meshcheck(args.meshcheck, src, out)
            rows.append(dict(input='fandisk', size='%gx' % size, mode=mode, tets=len(o['tets']), seconds=secs,
                             topo=topo, haus='%.2e' % haus,
                             dih='%.1f / %.1f' % dih, fedges=len(fe), corners=len(o['corners']),
                             h_in='%.2e' % h_in, h_sym='%.2e' % h_sym, d_surf='%.2e' % d_surface,
                             ang_med='%.1f' % np.median(err), ang_p95='%.1f' % np.percentile(err, 95)))
            print(rows[-1], flush=True)
            renders[(mode, size)] = (P, tri, fe)
    crease_vertices = crease
    size0 = float(args.sizes.split(',')[0])
    svg = os.path.join(args.out, 'fandisk_features.svg')
    project_svg([('input (tetgen %s), creases > %g deg' % (args.tetgen, args.angle), P0, tri0, crease_vertices),
                 ('--features angle, %gx: feature edges' % size0,) + renders[('angle', size0)],
                 ('--features vsa, %gx: feature edges' % size0,) + renders[('vsa', size0)],
                 ('--features none, %gx: rounded (creases > %g deg)' % (size0, args.angle), renders[('none', size0)][0],
                  renders[('none', size0)][1], edge_angles(renders[('none', size0)][0], renders[('none', size0)][1])[0][
                      edge_angles(renders[('none', size0)][0], renders[('none', size0)][1])[1] > args.angle])],
                svg, 'fandisk: boundary and feature lines before / after (red)')
    none_P, none_tri = renders[('none', size0)][0], renders[('none', size0)][1]
    e_n, a_n = edge_angles(none_P, none_tri)
    project_png([(None, P0, tri0, crease), (None,) + renders[('angle', size0)], (None,) + renders[('vsa', size0)],
                 (None, none_P, none_tri, e_n[a_n > args.angle])], svg.replace('.svg', '.png'))
    print('picture:', svg)


def sphere_curves(args, rows):
    # ---- user polylines on the sphere: along edges, free ------------------------
    sphere = os.path.join(SHARED, 'meshes', 'cgal_sphere.mesh')
    sm = read_medit(sphere)
    sdiag = np.linalg.norm(sm['points'].max(axis=0) - sm['points'].min(axis=0))
    for kind in ['polyline', 'free curve']:
        pl = os.path.join(args.out, 'sphere_%s.txt' % kind.replace(' ', '_'))
        line = sphere_polyline(sm, pl) if kind == 'polyline' else sphere_free_curve(pl)
        lsamples = sample_segments(line, np.array([[i, i + 1] for i in range(len(line) - 1)]), sdiag / 4000)
        for size in [0.5, 2.0]:
            for freeze in [False, True]:
                out = os.path.join(args.out, 'sphere_%s_%gx%s.mesh' % (kind.replace(' ', '_'), size, '_freeze' if freeze else ''))
                cmd = [args.mavr, 'remesh', sphere, '-o', out, '--size-rel', '%g' % size, '--feature-curves', pl]
                if freeze: cmd.append('--freeze-feature-vertices')
                secs, dih = run(cmd, out.replace('.mesh', '.log'))
                o = read_medit(out)
                P = o['points']; fe = o['edges']
                comps, ends = chains_of(fe)
                ends_ok = len(ends) == 2 and all(np.min(np.linalg.norm(P[ends] - q, axis=1)) == 0 for q in (line[0], line[-1]))
                corners_ok = set(ends) <= set(o['corners'].tolist())
                fs = sample_segments(P, fe, sdiag / 4000)
                h = max(cKDTree(fs).query(lsamples)[0].max(), cKDTree(lsamples).query(fs)[0].max()) / sdiag
                exact = sum(1 for q in line if np.min(np.linalg.norm(P - q, axis=1)) == 0)
                topo, haus = meshcheck(args.meshcheck, sphere, out)
                rows.append(dict(input='cgal_sphere + ' + kind, size='%gx' % size, mode='curve' + (' + freeze' if freeze else ''),
                                 tets=len(o['tets']), seconds=secs, topo=topo, haus='%.2e' % haus, dih='%.1f / %.1f' % dih, fedges=len(fe),
                                 corners=len(o['corners']), h_in='%.2e' % h, h_sym='chains %d, ends at corners %s' % (comps, 'yes' if ends_ok and corners_ok else 'NO'),
                                 d_surf='-', ang_med='%d/%d input vertices exact' % (exact, len(line)), ang_p95='-'))
                print(rows[-1], flush=True)


def table(args, rows):
    # ---- table -----------------------------------------------------------------
    head = ('| input | size | features | tets out | s | min/max dih | topology (meshcheck) | interface H / diag (meshcheck) '
            '| feature edges | corners | H(input creases -> output features) / diag '
            '| symmetric H / diag | crease -> output surface / diag | crease angle error median (deg) | p95 (deg) |')
    lines = [head, '|' + '---|' * 15]
    for r in rows:
        lines.append('| %s | %s | %s | %d | %.1f | %s | %s | %s | %d | %d | %s | %s | %s | %s | %s |' % (
            r['input'], r['size'], r['mode'], r['tets'], r['seconds'], r['dih'], r['topo'], r['haus'], r['fedges'],
            r['corners'], r['h_in'], r['h_sym'], r['d_surf'], r['ang_med'], r['ang_p95']))
    text = '\n'.join(lines)
    with open(os.path.join(args.out, 'features_table.md'), 'w') as f: f.write(text + '\n')
    print(text)


if __name__ == '__main__':
    main()
