#!/usr/bin/env python3
"""Sizing benchmark (issue 4): uniform vs graded remeshing and remeshing sessions, side by side.

For every input (meshes as they are; images through `mavr convert IMAGE naive.mesh`, the naive
5-tet mesh, background kept) it runs, one after the other on the same machine:

  uniform   mavr remesh IN --size-rel sB                                   (l = l_B = sB * l0)
  graded    mavr remesh IN --size-boundary-rel sB --size-volume-rel 8      (l_V = 8 l_B; mavr's default
            gradation of a distance field, 2)
  graded G  the same with --gradation G (default G = 0, the paper's field as it is, and 1.5;
            --gradations)
  session   mavr remesh IN --size-rel 4sB,2sB,sB   (each step from the previous output, IN as reference)
  direct    mavr remesh IN --size-rel 4sB  and  2sB (the uniform run is the direct run at sB)

and scores every output with `meshcheck compare IN OUT --target L --json` (interface Hausdorff
distance relative to the diagonal, minimum dihedral angle, topology) and mavr's own --report
(fraction of edges within [4/5, 4/3] of their local target). sB is 1 for meshes and 2 for images
(--mesh-sb, --image-sb). The distance-field time is read from mavr's progress line
("sizing: ... distance field ... in X s").

liver_crop.inr.gz (336x281x138 voxels, every slice labeled: a 65M-tet naive mesh) takes 11 min
and 15 GB for its graded run alone on the 2-core development machine (session 20), its uniform
run longer; by default it is first downsampled by 3 along each axis (nearest voxel,
`--liver-downsample`, 0 keeps it whole), with /usr/bin/python3 + numpy.

  bench/run_sizing_bench.py --mavr build/mavr --markdown
  bench/run_sizing_bench.py --inputs cgal_sphere.mesh t16.mesh --no-session

Python standard library only (meshcheck and the downsampling run under /usr/bin/python3).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_bench import (IMAGE_DIR, MESH_DIR, MESHCHECK, is_image, last_json_line,  # noqa: E402
                       meshcheck, run_measured, strip_suffix)

DEFAULT_INPUTS = ["cgal_sphere.mesh", "cleaver_spheres.mesh", "t16.mesh", "hand.mesh",
                  "quadDomainCube.inr", "liver_crop.inr.gz"]

DOWNSAMPLE = r'''
import gzip, sys, numpy as np
src, dst, f = sys.argv[1], sys.argv[2], int(sys.argv[3])
raw = gzip.open(src).read() if src.endswith(".gz") else open(src, "rb").read()
head = raw[:256].decode("latin-1")
end = raw.index(b"##}\n") + 4
kv = dict(l.split("=", 1) for l in raw[:end].decode("latin-1").splitlines() if "=" in l)
nx, ny, nz = int(kv["XDIM"]), int(kv["YDIM"]), int(kv["ZDIM"])
bits = int(kv["PIXSIZE"].split()[0])
assert kv["TYPE"].startswith("unsigned") and bits == 8, "8-bit label images only"
a = np.frombuffer(raw[end:end + nx * ny * nz], dtype=np.uint8).reshape(nz, ny, nx)
b = np.ascontiguousarray(a[f // 2::f, f // 2::f, f // 2::f])
vx, vy, vz = (float(kv.get(k, "1")) * f for k in ("VX", "VY", "VZ"))
h = "#INRIMAGE-4#{\nXDIM=%d\nYDIM=%d\nZDIM=%d\nVDIM=1\nTYPE=unsigned fixed\nPIXSIZE=8 bits\nCPU=decm\nVX=%g\nVY=%g\nVZ=%g\n" % (
    b.shape[2], b.shape[1], b.shape[0], vx, vy, vz)
h += "\n" * (256 - 4 - len(h)) + "##}\n"
open(dst, "wb").write(h.encode() + b.tobytes())
print(b.shape)
'''


def resolve(name):
    for d in (MESH_DIR, IMAGE_DIR):
        p = os.path.join(d, name)
        if os.path.exists(p):
            return p
    if os.path.exists(name):
        return os.path.abspath(name)
    raise SystemExit(f"run_sizing_bench: no input {name!r}")


def parse_progress(stderr):
    """Per-output remeshing seconds and distance-field times. A session step
    redone with the imaginary layer counts both of its runs ('done: ... in X s'
    lines before its 'mavr: wrote' line)."""
    done, pending = [], 0.0
    for line in stderr.splitlines():
        m = re.match(r"^done: \d+ -> \d+ tets in ([0-9.]+) s", line)
        if m:
            pending += float(m.group(1))
        elif line.startswith("mavr: wrote "):
            done.append(pending)
            pending = 0.0
    dist = [(float(a), float(b)) for a, b in
            re.findall(r"^sizing: .*distance field .* in ([0-9.]+) s, ([0-9.]+) s$", stderr, re.M)]
    return done, dist


def score(args, src, out, target, report_path):
    data, err = meshcheck(["compare", src, out, "--target", f"{target:.10g}"], args.meshcheck, args.timeout)
    if err:
        return {"error": err}
    o = data["output"]
    row = {"tets": o["tets"], "dihedral_min": o["dihedral_min"], "hausdorff": data.get("hausdorff_rel_max"),
           "topology": data["topology_preserved"], "inverted": o["inverted_or_flat"]}
    if report_path and os.path.exists(report_path):
        rep = json.load(open(report_path))
        row["within"] = rep.get("edges_within_4/5_4/3_of_local_target", rep.get("edges_within_4/5_4/3_of_target"))
        row["l"] = rep.get("target_edge_length")
    return row


def remesh(args, src, dst, extra, log):
    cmd = [args.mavr, "remesh", src, "-o", dst] + (["--iterations", str(args.iterations)] if args.iterations is not None else []) + extra
    run = run_measured(cmd, args.timeout, log)
    done, dist = parse_progress(run.stderr)
    return run, done, dist, " ".join(cmd)


def bench_input(args, path, work):
    name = os.path.basename(path)
    stem = strip_suffix(name)
    src = path
    notes = []
    sb = args.mesh_sb
    if is_image(path):
        sb = args.image_sb
        if name.startswith("liver_crop") and args.liver_downsample > 1:
            small = os.path.join(work, f"{stem}_ds{args.liver_downsample}.inr")
            r = subprocess.run(["/usr/bin/python3", "-c", DOWNSAMPLE, path, small, str(args.liver_downsample)],
                               capture_output=True, text=True)
            if r.returncode:
                return [{"input": name, "mode": "-", "error": r.stderr.strip()[-200:]}], []
            notes.append(f"downsampled x{args.liver_downsample} to {r.stdout.strip()} voxels")
            path = small
        src = os.path.join(work, stem + "_naive.mesh")
        run = run_measured([args.mavr, "convert", path, src], args.timeout)
        if run.rc != 0:
            return [{"input": name, "mode": "-", "error": run.stderr.strip()[-200:]}], []
    rows, session = [], []
    label = name + (f" ({notes[0]})" if notes else "")

    def one(mode, extra, target_for_score=None):
        dst = os.path.join(work, f"{stem}__{mode}.mesh")
        rep = os.path.join(work, f"{stem}__{mode}.json")
        run, done, dist, cmd = remesh(args, src, dst, extra + ["--report", rep], os.path.join(work, f"{stem}__{mode}"))
        row = {"input": label, "mode": mode, "seconds": run.seconds, "command": cmd}
        if run.rc != 0:
            row["error"] = (run.stderr.strip().splitlines() or ["?"])[-1][:200]
            return row
        if dist:
            row["distance_s"], row["sizing_s"] = dist[0]
        if done:
            row["remesh_s"] = done[-1]
        l = target_for_score
        if l is None and os.path.exists(rep):
            l = json.load(open(rep)).get("target_edge_length")
        row.update(score(args, src, dst, l or 1.0, rep))
        return row

    uni = one("uniform", ["--size-rel", f"{sb:g}"])
    rows.append(uni)
    lb = uni.get("l")
    if not args.graded:
        graded = None
    else:
        graded = one("graded", ["--size-boundary-rel", f"{sb:g}", "--size-volume-rel", f"{args.volume_rel:g}",
                            "--distance-grid", str(args.grid)], lb)
        rows.append(graded)
    for g in (args.gradations if args.graded else []):
        rows.append(one(f"graded G{g:g}", ["--size-boundary-rel", f"{sb:g}", "--size-volume-rel",
                                           f"{args.volume_rel:g}", "--distance-grid", str(args.grid),
                                           "--gradation", f"{g:g}"], lb))
    for r in rows[1:]:
        if r.get("tets") and uni.get("tets"):
            r["tets_ratio"] = r["tets"] / uni["tets"]
            if uni.get("hausdorff") and r.get("hausdorff"):
                r["hausdorff_ratio"] = r["hausdorff"] / uni["hausdorff"]
            r["dihedral_delta"] = r["dihedral_min"] - uni["dihedral_min"]

    if args.session:
        sizes = [4 * sb, 2 * sb, sb]
        dst = os.path.join(work, f"{stem}__session.mesh")
        run, done, _, cmd = remesh(args, src, dst, ["--size-rel", ",".join(f"{s:g}" for s in sizes)],
                                   os.path.join(work, f"{stem}__session"))
        if run.rc != 0:
            session.append({"input": label, "error": (run.stderr.strip().splitlines() or ["?"])[-1][:200]})
            return rows, session
        eq = re.findall(r"^mavr: topology: (equal|DIFFERS)", run.stderr, re.M)
        direct = {sb: (uni.get("remesh_s"), uni)}
        for s in sizes[:2]:
            d = one(f"direct{s:g}", ["--size-rel", f"{s:g}"])
            direct[s] = (d.get("remesh_s"), d)
        for k, s in enumerate(sizes):
            step = os.path.join(work, f"{stem}__session.step{k + 1}.mesh")
            sc = score(args, src, step, direct[s][1].get("l") or 1.0, None)
            session.append({"input": label, "step": k + 1, "size_rel": s,
                            "step_s": done[k] if k < len(done) else None,
                            "direct_s": direct[s][0], "tets": sc.get("tets"),
                            "hausdorff": sc.get("hausdorff"), "direct_hausdorff": direct[s][1].get("hausdorff"),
                            "topology": sc.get("topology"),
                            "mavr_topology": eq[k] if k < len(eq) else None,
                            "command": cmd})
    return rows, session


def fmt(v, f):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    try:
        return f.format(v)
    except (ValueError, TypeError):
        return str(v)


def markdown(rows, session):
    out = ["| input | mode | tets | seconds | remesh s | distance s | hausdorff rel | min dih | topology | "
           "edges in [4/5,4/3] local target | tets / uniform | hausdorff / uniform | min dih - uniform | error |",
           "|" + "---|" * 14]
    for r in rows:
        out.append("| " + " | ".join([
            r["input"], r["mode"], fmt(r.get("tets"), "{}"), fmt(r.get("seconds"), "{:.2f}"),
            fmt(r.get("remesh_s"), "{:.2f}"), fmt(r.get("distance_s"), "{:.3f}"),
            fmt(r.get("hausdorff"), "{:.2e}"), fmt(r.get("dihedral_min"), "{:.2f}"), fmt(r.get("topology"), "{}"),
            fmt(r.get("within"), "{:.3f}"), fmt(r.get("tets_ratio"), "{:.3f}"),
            fmt(r.get("hausdorff_ratio"), "{:.2f}"), fmt(r.get("dihedral_delta"), "{:+.2f}"),
            r.get("error", "")]) + " |")
    if session:
        out += ["", "| input | step | size-rel | step s | direct s | tets | hausdorff rel | direct hausdorff rel | "
                "topology (meshcheck) | topology (mavr) |", "|" + "---|" * 10]
        for s in session:
            out.append("| " + " | ".join([
                s["input"], fmt(s.get("step"), "{}"), fmt(s.get("size_rel"), "{:g}"), fmt(s.get("step_s"), "{:.2f}"),
                fmt(s.get("direct_s"), "{:.2f}"), fmt(s.get("tets"), "{}"), fmt(s.get("hausdorff"), "{:.2e}"),
                fmt(s.get("direct_hausdorff"), "{:.2e}"), fmt(s.get("topology"), "{}"),
                s.get("mavr_topology") or s.get("error", "-")]) + " |")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mavr", default=os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                                   "build", "mavr"))
    ap.add_argument("--meshcheck", default=MESHCHECK)
    ap.add_argument("--inputs", nargs="+", default=DEFAULT_INPUTS)
    ap.add_argument("--mesh-sb", type=float, default=1.0)
    ap.add_argument("--image-sb", type=float, default=2.0)
    ap.add_argument("--volume-rel", type=float, default=8.0)
    ap.add_argument("--grid", type=int, default=64)
    ap.add_argument("--gradations", type=lambda t: [float(x) for x in t.split(",") if x], default=[0.0, 1.5],
                    help="extra graded runs with --gradation G (comma list, empty for none)")
    ap.add_argument("--iterations", type=int, default=None,
                    help="passed to every run (default: mavr's own, 5, more for graded fields)")
    ap.add_argument("--liver-downsample", type=int, default=3)
    ap.add_argument("--no-session", dest="session", action="store_false")
    ap.add_argument("--no-graded", dest="graded", action="store_false", help="uniform and session runs only")
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("--workdir")
    ap.add_argument("--json", help="write all rows to this file")
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args()
    work = args.workdir or tempfile.mkdtemp(prefix="mavr_sizing_bench_")
    os.makedirs(work, exist_ok=True)
    rows, session = [], []
    for name in args.inputs:
        r, s = bench_input(args, resolve(name), work)
        rows += r
        session += s
        print(markdown(r, s), file=sys.stderr, flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"rows": rows, "session": session}, f, indent=1)
    print(markdown(rows, session) if args.markdown else json.dumps({"rows": rows, "session": session}, indent=1))


if __name__ == "__main__":
    main()
