#!/usr/bin/env python3
"""Benchmark of the opt-in clean-up (issue 6): remesh with small components removed, and images
with their diagonal contacts fixed, refereed by meshcheck against the CLEANED input.

For every input it runs
  mavr remesh IN -o out.mesh --size L --min-component-size S [--fix-diagonal-contacts] --report r.json
  mavr convert IN cleaned.mesh --min-component-volume V [--fix-diagonal-contacts]
(V = the absolute bound the remesh used, read back from r.json, so both clean-ups are the same),
then `meshcheck compare cleaned.mesh out.mesh --target L` and prints one row: minimum dihedral
angle, tets under 10 and 15 degrees, whether the output keeps the cleaned input's topology, the
volume the clean-up moved (merged components and relabelled voxels), and per material the volume
change of the cleaned input against the input (it must not exceed what the clean-up moved into or
out of that material) and of the output against the cleaned input (the remesher's own drift); and,
for comparison, the minimum dihedral angle of the same remesh without the clean-up.

  bench/run_cleanup_bench.py --markdown
  bench/run_cleanup_bench.py --meshes ircad_tets_labled.mesh --images '' --json out.json

Mesh targets are S_mesh x the input's mean edge length (meshcheck stats, as bench/run_bench.py);
image targets are in voxels (the cube root of the voxel volume). The component bound is
--component-size x target^3. Python standard library only; meshcheck runs as a subprocess.
"""
import argparse
import json
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_bench import (DATA, MESHCHECK, REPO, failure_text, last_json_line, load_line,  # noqa: E402
                       machine_line, run_measured, voxel_spacing)

MESH_DIR = os.path.join(DATA, "meshes")
IMAGE_DIR = os.path.join(DATA, "images")
# Extra image options: Cleaver's mickey has no 0; its label 1 is the ambient.
IMAGE_OPTIONS = {"mickey.inr.gz": ["--background", "1"], "mickey.nrrd": ["--background", "1"]}


def medit_volumes(path):
    """Volume per label (> 0) of a Medit ASCII .mesh (stdlib only)."""
    with open(path) as f:
        tokens = f.read().split()
    points, volumes, k = [], {}, 0
    while k < len(tokens):
        word = tokens[k]
        if word == "Vertices":
            n = int(tokens[k + 1])
            k += 2
            for _ in range(n):
                points.append((float(tokens[k]), float(tokens[k + 1]), float(tokens[k + 2])))
                k += 4
        elif word == "Tetrahedra":
            n = int(tokens[k + 1])
            k += 2
            for _ in range(n):
                a, b, c, d = (points[int(tokens[k + i]) - 1] for i in range(4))
                label = int(tokens[k + 4])
                k += 5
                if label <= 0:
                    continue
                u = [b[i] - a[i] for i in range(3)]
                v = [c[i] - a[i] for i in range(3)]
                w = [d[i] - a[i] for i in range(3)]
                det = (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
                       + u[2] * (v[0] * w[1] - v[1] * w[0]))
                volumes[label] = volumes.get(label, 0.0) + abs(det) / 6.0
        else:
            k += 1
    return volumes


def meshcheck(args, path, timeout):
    run = run_measured([path] + args + ["--json"], timeout)
    data = last_json_line(run.stdout)
    if data is None or run.rc not in (0, 3):
        return None, failure_text(run, "meshcheck")
    return data, None


def bench_one(args, src, target, extra, workdir):
    name = os.path.basename(src)
    row = {"input": name, "target": target, "error": ""}
    stem = name.split(".")[0]
    out, cleaned, report = (os.path.join(workdir, f"{stem}_{s}") for s in ("out.mesh", "cleaned.mesh", "report.json"))
    fix = ["--fix-diagonal-contacts"] if args.is_image(src) else []
    cmd = ([args.mavr, "remesh", src, "-o", out, "--size", f"{target:.10g}", "--min-component-size",
            f"{args.component_size:g}", "--report", report, "-q"] + fix + extra)
    row["command"] = " ".join(c.replace(workdir, "$WORK") if c.startswith(workdir)
                              else os.path.relpath(c, REPO) if os.path.isabs(c) else c for c in cmd)
    run = run_measured(cmd, args.timeout)
    row["seconds"] = run.seconds
    if run.rc != 0:
        row["error"] = failure_text(run, "mavr remesh")
        return row
    with open(report) as f:
        cleanup = json.load(f)["cleanup"]
    bound = cleanup["min_component_volume"]
    row.update({"bound": bound, "components_merged": cleanup["components_merged"],
                "voxels_relabelled": len(cleanup["relabelled_voxels"]),
                "contacts_remaining": cleanup["diagonal_contacts_remaining"],
                "moved_volume": sum(c["volume"] for c in cleanup["merged"])})
    conv = run_measured([args.mavr, "convert", src, cleaned, "--min-component-volume", json.dumps(bound)]
                        + fix + extra, args.timeout)
    if conv.rc != 0:
        row["error"] = failure_text(conv, "mavr convert")
        return row
    data, err = meshcheck(["compare", cleaned, out, "--target", f"{target:.10g}"], args.meshcheck,
                          args.check_timeout)
    if err:
        row["error"] = err
        return row
    o = data["output"]
    row.update({"tets_in": data["input"]["tets"], "tets_out": o["tets"], "dihedral_min": o["dihedral_min"],
                "dihedral_max": o["dihedral_max"], "below_10": o["tets_min_dihedral_below"]["10"],
                "below_15": o["tets_min_dihedral_below"]["15"], "inverted": o["inverted_or_flat"],
                "topology_preserved": data["topology_preserved"],
                "hausdorff_rel_max": data.get("hausdorff_rel_max")})
    if not data["topology_preserved"]:
        row["signature_differences"] = data.get("signature_differences")
    # Volumes: the input as remeshed without clean-up (for images: the naive mesh), the cleaned
    # input, the output.
    reference = src
    if args.is_image(src):
        reference = os.path.join(workdir, f"{stem}_naive.mesh")
        naive = run_measured([args.mavr, "convert", src, reference] + extra, args.timeout)
        if naive.rc != 0:
            row["error"] = failure_text(naive, "mavr convert (naive)")
            return row
    v_in, v_clean, v_out = medit_volumes(reference), medit_volumes(cleaned), medit_volumes(out)
    moved = {}  # volume the clean-up moved into or out of each material

    def move(frm, to, volume):
        for label in (frm, to):
            if label > 0:
                moved[label] = moved.get(label, 0.0) + volume

    for c in cleanup["merged"]:
        move(c["from"], c["to"], c["volume"])
    if args.is_image(src):
        vx, vy, vz = voxel_spacing(src)
        for v in cleanup["relabelled_voxels"]:
            move(v["from"], v["to"], vx * vy * vz)
        row["moved_volume"] += len(cleanup["relabelled_voxels"]) * vx * vy * vz
    labels = sorted(set(v_in) | set(v_clean) | set(v_out))
    excess = [abs(v_clean.get(l, 0.0) - v_in.get(l, 0.0)) - moved.get(l, 0.0) for l in labels]
    drift = [abs(v_out.get(l, 0.0) - v_clean.get(l, 0.0)) / v_clean[l] for l in labels if v_clean.get(l)]
    row["volume_excess_max"] = max(excess) if excess else 0.0  # <= 0 (rounding): nothing else moved
    row["remesh_drift_max"] = max(drift) if drift else 0.0
    total = sum(v_clean.values())
    row["remesh_drift_total"] = sum(abs(v_out.get(l, 0.0) - v_clean.get(l, 0.0)) for l in labels) / total
    row["per_label"] = {str(l): {"input": v_in.get(l, 0.0), "cleaned": v_clean.get(l, 0.0),
                                 "output": v_out.get(l, 0.0), "moved": moved.get(l, 0.0)} for l in labels}
    if o["inverted_or_flat"]:
        row["error"] = f"{o['inverted_or_flat']} inverted or flat tets"
    if args.baseline:  # the same remesh without the clean-up
        plain = os.path.join(workdir, f"{stem}_plain.mesh")
        base = run_measured([args.mavr, "remesh", src, "-o", plain, "--size", f"{target:.10g}", "-q"] + extra,
                            args.timeout)
        if base.rc == 0:
            stats, err = meshcheck(["stats", plain], args.meshcheck, args.check_timeout)
            if stats:
                row["plain_dihedral_min"] = stats["dihedral_min"]
                row["plain_below_10"] = stats["tets_min_dihedral_below"]["10"]
    return row


COLUMNS = [("input", "input", "{}"), ("target_text", "target", "{}"), ("bound", "bound V", "{:.4g}"),
           ("components_merged", "comps merged", "{}"), ("voxels_relabelled", "voxels relabelled", "{}"),
           ("moved_volume", "moved vol", "{:.4g}"), ("tets_out", "tets out", "{}"),
           ("dihedral_min", "min dih", "{:.2f}"), ("below_10", "tets<10deg", "{}"),
           ("below_15", "tets<15deg", "{}"), ("topology_preserved", "topology (cleaned = out)", "{}"),
           ("volume_excess_max", "max(abs dV clean) - moved", "{:.2g}"),
           ("remesh_drift_total", "remesh sum abs dV / V", "{:.2%}"),
           ("plain_dihedral_min", "min dih w/o clean-up", "{:.2f}"),
           ("plain_below_10", "tets<10deg w/o clean-up", "{}"), ("seconds", "seconds", "{:.1f}"),
           ("error", "error", "{}")]


def cell(row, key, fmt):
    v = row.get(key)
    if v is None or v == "":
        return "-" if key != "error" else ""
    if key == "topology_preserved":
        return "yes" if v else "NO"
    return fmt.format(v)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--mavr", default=os.path.join(REPO, "build", "mavr"))
    p.add_argument("--meshcheck", default=MESHCHECK)
    p.add_argument("--meshes", default="ircad_tets_labled.mesh,cleaver_mickey.mesh",
                   help="comma-separated files of ../shared/data/meshes")
    p.add_argument("--images", default="quadDomainCube.inr,cleaver_spheres_argmax.inr.gz,mickey.inr.gz",
                   help="comma-separated files of ../shared/data/images")
    p.add_argument("--mesh-target", type=float, default=1.0, help="x the mean edge length (default 1)")
    p.add_argument("--image-target", type=float, default=2.0, help="voxels (default 2)")
    p.add_argument("--component-size", type=float, default=1.0,
                   help="components below this x target^3 are removed (default 1)")
    p.add_argument("--no-baseline", dest="baseline", action="store_false",
                   help="skip the remesh without clean-up (the comparison columns)")
    p.add_argument("--timeout", type=float, default=1800.0)
    p.add_argument("--check-timeout", type=float, default=1800.0)
    p.add_argument("--workdir", default=None)
    p.add_argument("--markdown", action="store_true")
    p.add_argument("--json", metavar="OUT.json")
    args = p.parse_args(argv)
    args.is_image = lambda path: os.path.dirname(path) == IMAGE_DIR

    workdir = args.workdir or tempfile.mkdtemp(prefix="mavr_cleanup_bench_")
    os.makedirs(workdir, exist_ok=True)
    jobs = []
    for name in filter(None, args.meshes.split(",")):
        src = os.path.join(MESH_DIR, name)
        stats, err = meshcheck(["stats", src], args.meshcheck, args.check_timeout)
        if err:
            jobs.append((src, None, err))
            continue
        jobs.append((src, args.mesh_target * stats["edge_length_mean"], f"{args.mesh_target:g}x"))
    for name in filter(None, args.images.split(",")):
        src = os.path.join(IMAGE_DIR, name)
        vx, vy, vz = voxel_spacing(src)
        jobs.append((src, args.image_target * (vx * vy * vz) ** (1.0 / 3.0), f"{args.image_target:g}vox"))

    rows = []
    if not args.markdown:
        print("  ".join(h for _, h, _ in COLUMNS), flush=True)
    for src, target, text in jobs:
        if target is None:
            row = {"input": os.path.basename(src), "error": text}
        else:
            extra = IMAGE_OPTIONS.get(os.path.basename(src), [])
            row = bench_one(args, src, target, extra, workdir)
            row["target_text"] = f"{text} = {target:.4g}"
        rows.append(row)
        if not args.markdown:
            print("  ".join(cell(row, k, f) for k, _, f in COLUMNS), flush=True)
    if args.markdown:
        print(f"<!-- {machine_line()}; {load_line()} -->")
        print("| " + " | ".join(h for _, h, _ in COLUMNS) + " |")
        print("|" + "|".join("---" for _ in COLUMNS) + "|")
        for r in rows:
            print("| " + " | ".join(cell(r, k, f).replace("|", "\\|") for k, _, f in COLUMNS) + " |")
        print()
        for r in rows:
            if r.get("command"):
                print(f"- `{r['command']}`")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"machine": machine_line(), "rows": rows}, f, indent=1)
    return 0 if all(not r.get("error") for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
