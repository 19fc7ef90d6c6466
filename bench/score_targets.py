#!/usr/bin/env python3
"""Score a run_bench.py run against issue 3's measured targets.

  bench/score_targets.py RUN.json        (a run_bench.py --json file)

Per target, the runs that meet it out of those where it can be judged, and the runs that miss
it: topology preserved; a larger minimum dihedral angle than CGAL's; at least 25 degrees on the
smooth inputs; at least 90% of the edges in [4/5, 4/3] of the target; an interface distance
within L/2 of the bounding-box diagonal (bounds under meshcheck's own floor are counted apart:
meshcheck cannot measure below it) and no larger than CGAL's; CGAL's cpu time over mavr's, per
target; peak memory below CGAL's where either is measurable. run_bench.py prints this after its
Markdown table when both tools ran. Python standard library only.
"""
import json
import sys

SMOOTH = {"cgal_sphere.mesh", "quadDomainCube.inr", "cleaver_spheres_argmax.inr.gz"}


def _pairs(rows):
    by = {}
    for r in rows:
        by.setdefault((r["input"], r["target_label"]), {})[r["tool"]] = r
    return [(k, v["mavr"], v.get("cgal")) for k, v in by.items() if "mavr" in v]


def _ok(row, key):
    return row is not None and not row.get("error") and row.get(key) is not None


def _mb(value):
    """Peak MB as a number; '<=N' (under the benchmark's floor) as None."""
    return value if isinstance(value, (int, float)) else None


def score(rows):
    """Lines of text: each target's count and the runs that miss it."""
    lines = []

    def target(name, judged, passed, misses):
        line = f"{name}: {passed}/{judged}"
        if misses:
            line += " (not: " + ", ".join(misses) + ")"
        lines.append(line)

    pairs = _pairs(rows)
    ran = [(k, m, c) for k, m, c in pairs if _ok(m, "hausdorff_rel_max")]
    name = lambda k: f"{k[0]} {k[1]}"  # noqa: E731
    target("topology preserved", len(ran), sum(bool(m["topology_preserved"]) for _, m, _ in ran),
           [name(k) for k, m, _ in ran if not m["topology_preserved"]])
    both = [(k, m, c) for k, m, c in ran if _ok(c, "dihedral_min")]
    target("min dihedral above CGAL's", len(both), sum(m["dihedral_min"] > c["dihedral_min"] for _, m, c in both),
           [name(k) for k, m, c in both if not m["dihedral_min"] > c["dihedral_min"]])
    smooth = [(k, m) for k, m, _ in ran if k[0] in SMOOTH]
    target(">= 25 degrees on smooth inputs", len(smooth), sum(m["dihedral_min"] >= 25 for _, m in smooth),
           [f"{name(k)} {m['dihedral_min']:.1f}" for k, m in smooth if m["dihedral_min"] < 25])
    target(">= 90% of the edges in range", len(ran), sum(m["edges_in_range"] >= 0.9 for _, m, _ in ran),
           [f"{name(k)} {m['edges_in_range']:.3f}" for k, m, _ in ran if m["edges_in_range"] < 0.9])
    measurable = [(k, m) for k, m, _ in ran if m.get("hausdorff_bound") is not None
                  and (not m.get("hausdorff_floor") or m["hausdorff_bound"] >= m["hausdorff_floor"])]
    under_floor = sum(1 for _, m, _ in ran if m.get("hausdorff_bound") is not None) - len(measurable)
    target(f"within L/2/diag ({under_floor} more with the bound under meshcheck's floor)", len(measurable),
           sum(m["hausdorff_rel_max"] <= m["hausdorff_bound"] for _, m in measurable),
           [f"{name(k)} {m['hausdorff_rel_max']:.3g} > {m['hausdorff_bound']:.3g}"
            for k, m in measurable if m["hausdorff_rel_max"] > m["hausdorff_bound"]])
    hboth = [(k, m, c) for k, m, c in ran if _ok(c, "hausdorff_rel_max")]
    target("interface distance <= CGAL's", len(hboth),
           sum(m["hausdorff_rel_max"] <= c["hausdorff_rel_max"] for _, m, c in hboth),
           [f"{name(k)} {m['hausdorff_rel_max']:.3g} > {c['hausdorff_rel_max']:.3g}"
            f" (floor {m.get('hausdorff_floor') or 0:.3g})"
            for k, m, c in hboth if m["hausdorff_rel_max"] > c["hausdorff_rel_max"]])
    speed = {}
    for k, m, c in hboth:
        if m.get("cpu_seconds") and c.get("cpu_seconds"):
            speed.setdefault(k[1], []).append((c["cpu_seconds"] / m["cpu_seconds"], k[0]))
    for label, values in speed.items():
        values.sort()
        lines.append(f"speed {label} (CGAL cpu / mavr cpu): " + ", ".join(f"{x:.1f}x {i}" for x, i in values))
    # What a 10x target leaves mavr: CGAL's whole run / 10, against the time
    # mavr spends before its first iteration (its imaginary layer, features,
    # MLS model), which no remeshing loop can make up for.
    fixed = [(k, m, c) for k, m, c in hboth if m.get("preprocess_seconds") is not None and c.get("cpu_seconds")]
    if fixed:
        over = [(k, m, c) for k, m, c in fixed if m["preprocess_seconds"] > 0.1 * c["cpu_seconds"]]
        lines.append(f"mavr's preprocess alone above CGAL cpu / 10: {len(over)}/{len(fixed)}"
                     + (" (" + ", ".join(f"{name(k)} {m['preprocess_seconds']:.3f} s, layer {m['layer_seconds']:.3f} s"
                                         f" > {0.1 * c['cpu_seconds']:.3f} s" for k, m, c in over) + ")" if over else ""))
    memory = [(k, _mb(m.get("peak_mb")), _mb(c.get("peak_mb"))) for k, m, c in hboth]
    memory = [(k, a, b) for k, a, b in memory if a is not None or b is not None]
    target("peak memory below CGAL's (where measurable)", len(memory),
           sum(b is not None and (a is None or a < b) for _, a, b in memory),
           [f"{name(k)} {a} vs {b} MB" for k, a, b in memory if not (b is not None and (a is None or a < b))])
    return lines


def main(argv):
    if len(argv) != 1:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    with open(argv[0]) as f:
        rows = json.load(f)["rows"]
    print("\n".join(score(rows)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
