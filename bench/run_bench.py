#!/usr/bin/env python3
"""Run remeshers side by side on the same inputs and score them with meshcheck.

For every (input, target, tool) it runs the tool's remeshing command once, measures its wall
time and the peak RSS of that child process, then runs
`meshcheck compare IN OUT --target L --json` and prints one row.

  bench/run_bench.py --tools mavr,cgal --inputs cgal_sphere,tinyBoxt --targets 1
  bench/run_bench.py --tools cgal --inputs 'cleaver_*' --targets 0.5,1,2 --markdown

Mesh targets are relative to the input's mean edge length (material tets, from
`meshcheck stats`); image targets (--image-targets) are in voxels, a voxel being the cube root
of the voxel volume. Images are first converted with `mavr convert IMAGE naive.mesh` (the
naive 5-tet mesh, background kept) and both tools get that same .mesh.

Python standard library only; meshcheck runs as a subprocess (it needs /usr/bin/python3 with
numpy and scipy, its own shebang).
"""
import argparse
import datetime
import fnmatch
import glob
import gzip
import json
import os
import platform
import re
import shlex
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hausdorff_floor  # noqa: E402  (bench/hausdorff_floor.py)
import score_targets  # noqa: E402  (bench/score_targets.py)

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = "/work/shared/data"
MESH_DIR = os.path.join(DATA, "meshes")
IMAGE_DIR = os.path.join(DATA, "images")
MESHCHECK = "/work/shared/tools/meshcheck"
IMAGE_SUFFIXES = (".inr", ".inr.gz", ".nii", ".nii.gz", ".nrrd", ".nhdr")


# ----------------------------------------------------------------------------- processes

class Run:
    """Outcome of one child process."""

    def __init__(self, rc, seconds, peak_mb, stdout, stderr, timed_out, cpu_seconds=None):
        self.rc, self.seconds, self.peak_mb = rc, seconds, peak_mb
        self.cpu_seconds = cpu_seconds
        self.stdout, self.stderr, self.timed_out = stdout, stderr, timed_out


def run_measured(cmd, timeout, log_prefix=None):
    """Run cmd; wall seconds and peak RSS (MB) of this child only, via os.wait4."""
    # Files, not pipes: a child writing more than a pipe holds would block until killed.
    if log_prefix:
        out_f, err_f = open(log_prefix + ".stdout", "w+b"), open(log_prefix + ".stderr", "w+b")
    else:
        out_f, err_f = tempfile.TemporaryFile(), tempfile.TemporaryFile()
    try:
        t0 = time.monotonic()
        try:
            # Own session, so that a timeout can kill the whole process group.
            proc = subprocess.Popen(cmd, stdout=out_f, stderr=err_f, start_new_session=True)
        except OSError as e:
            return Run(None, 0.0, None, "", f"cannot start {cmd[0]}: {e}", False)
        result = {}

        def reap():
            # wait4 reaps the child and returns ITS rusage (ru_maxrss in KiB on Linux).
            _, status, usage = os.wait4(proc.pid, 0)
            result["t1"] = time.monotonic()
            result["status"] = status
            result["usage"] = usage

        waiter = threading.Thread(target=reap, daemon=True)
        waiter.start()
        waiter.join(timeout)
        timed_out = waiter.is_alive()
        if timed_out:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            waiter.join()
        proc.returncode = os.waitstatus_to_exitcode(result["status"])  # keep Popen quiet
        seconds = result["t1"] - t0
        peak_mb = result["usage"].ru_maxrss / 1024.0
        cpu_seconds = result["usage"].ru_utime + result["usage"].ru_stime
        out_f.seek(0)
        err_f.seek(0)
        stdout = out_f.read().decode(errors="replace")
        stderr = err_f.read().decode(errors="replace")
        return Run(proc.returncode, seconds, peak_mb, stdout, stderr, timed_out, cpu_seconds)
    finally:
        out_f.close()
        err_f.close()


def rss_floor_mb():
    """Peak RSS that any child of this Python process reports, even /bin/true.

    Linux keeps a child's ru_maxrss across exec, so it includes the copy of this interpreter
    it was between fork and exec. Values at or under this floor mean "no more than the floor".
    """
    return run_measured(["/bin/true"], 10).peak_mb or 0.0


def last_json_line(text):
    for line in reversed(text.strip().splitlines()):
        line = line.strip()
        if line.startswith("{"):
            try:
                return json.loads(line)
            except ValueError:
                continue
    return None


def failure_text(run, what):
    """A one-line reason for a failed run."""
    if run.rc is None:
        return run.stderr
    if run.timed_out:
        return f"{what}: timed out after {run.seconds:.0f} s"
    reported = last_json_line(run.stdout)
    if reported and reported.get("error"):
        return f"{what}: {reported['error']}"
    tail = [ln for ln in (run.stderr + "\n" + run.stdout).splitlines() if ln.strip()]
    reason = tail[-1].strip() if tail else ""
    code = f"signal {-run.rc}" if run.rc < 0 else f"exit {run.rc}"
    return f"{what}: {code}" + (f": {reason[:200]}" if reason else "")


# ----------------------------------------------------------------------------- inputs

def is_image(path):
    return path.lower().endswith(IMAGE_SUFFIXES)


def default_inputs():
    meshes = sorted(glob.glob(os.path.join(MESH_DIR, "*.mesh")))
    images = sorted(p for p in glob.glob(os.path.join(IMAGE_DIR, "*")) if is_image(p))
    return meshes + images


def resolve_inputs(specs):
    """Names ('cgal_sphere', 'mickey.inr.gz'), globs ('cleaver_*') or paths."""
    pool = default_inputs()
    found = []
    for spec in specs:
        if os.path.exists(spec):
            found.append(os.path.abspath(spec))
            continue
        hits = glob.glob(spec) if any(c in spec for c in "*?[") else []
        if not hits:
            names = {p: os.path.basename(p) for p in pool}
            pattern = spec if any(c in spec for c in "*?[") else None
            for p, name in names.items():
                stem = strip_suffix(name)
                if pattern:
                    if fnmatch.fnmatch(name, pattern) or fnmatch.fnmatch(stem, pattern):
                        hits.append(p)
                elif spec in (name, stem):
                    hits.append(p)
        if not hits:
            raise SystemExit(f"run_bench: no input matches {spec!r}")
        found.extend(sorted(os.path.abspath(h) for h in hits))
    unique = []
    for p in found:
        if p not in unique:
            unique.append(p)
    return unique


def strip_suffix(name):
    for suf in (".inr.gz", ".nii.gz", ".mesh", ".inr", ".nii", ".nrrd", ".nhdr", ".vtk", ".msh"):
        if name.lower().endswith(suf):
            return name[: -len(suf)]
    return name


def voxel_spacing(path):
    """(vx, vy, vz) from an INR, NIfTI-1 or NRRD header (stdlib only)."""
    opener = gzip.open if path.lower().endswith(".gz") else open
    with opener(path, "rb") as f:
        head = f.read(4096)
    low = path.lower()
    if ".inr" in low:
        text = head.decode("latin-1")
        vals = {k: float(v) for k, v in re.findall(r"\b(V[XYZ])=([-+0-9.eE]+)", text)}
        return tuple(vals.get(k, 1.0) for k in ("VX", "VY", "VZ"))
    if ".nii" in low:
        for endian in "<>":
            if struct.unpack(endian + "i", head[:4])[0] == 348:
                pixdim = struct.unpack(endian + "8f", head[76:108])
                return tuple(abs(x) or 1.0 for x in pixdim[1:4])
        raise ValueError("not a NIfTI-1 header")
    if ".nrrd" in low or ".nhdr" in low:
        text = head.split(b"\n\n", 1)[0].decode("latin-1")
        m = re.search(r"^spacings:\s*(.+)$", text, re.M)
        if m:
            return tuple(float(x) for x in m.group(1).split()[:3])
        m = re.search(r"^space directions:\s*(.+)$", text, re.M)
        if m:
            vecs = re.findall(r"\(([^)]*)\)", m.group(1))
            return tuple(sum(float(c) ** 2 for c in v.split(",")) ** 0.5 for v in vecs[:3])
        return (1.0, 1.0, 1.0)
    raise ValueError(f"unknown image format: {path}")


# ----------------------------------------------------------------------------- meshcheck

def meshcheck(args, meshcheck_path, timeout):
    run = run_measured([meshcheck_path] + args + ["--json"], timeout)
    data = last_json_line(run.stdout)
    # compare exits 3 when the topology differs: that is a result, not a failure.
    if data is None or run.rc not in (0, 3):
        return None, failure_text(run, "meshcheck")
    return data, None


# ----------------------------------------------------------------------------- tools

def tool_command(tool, args, src, dst, size):
    if tool == "mavr":
        return [args.mavr, "remesh", src, "-o", dst, "--size", f"{size:.10g}",
                "--iterations", str(args.iterations)]
    if tool == "cgal":
        cmd = [args.cgal, src, "-o", dst, "--size", f"{size:.10g}",
               "--iterations", str(args.iterations)]
        return cmd + (["--protect-boundaries"] if args.protect_boundaries else [])
    raise SystemExit(f"run_bench: unknown tool {tool!r} (known: mavr, cgal)")


COLUMNS = [  # key, header, format
    ("input", "input", "{}"),
    ("target_label", "target", "{}"),
    ("target", "L", "{:.4g}"),
    ("tool", "tool", "{}"),
    ("seconds", "seconds", "{:.2f}"),
    ("cpu_seconds", "cpu s", "{:.2f}"),
    ("tool_seconds", "own s", "{:.2f}"),
    ("peak_mb", "peak MB", "{:.0f}"),
    ("tets_in", "tets in", "{}"),
    ("tets_out", "tets out", "{}"),
    ("dihedral_min", "min dih", "{:.2f}"),
    ("dihedral_max", "max dih", "{:.1f}"),
    ("tets_below_20", "tets<20deg", "{}"),
    ("edges_in_range", "edges in [4/5,4/3]L", "{:.3f}"),
    ("hausdorff_rel_max", "hausdorff rel", "{:.2e}"),
    ("hausdorff_bound", "bound L/2/diag", "{:.2e}"),
    ("hausdorff_floor", "meshcheck floor", "{:.2e}"),
    ("topology_preserved", "topology", "{}"),
    ("error", "error", "{}"),
]


# mavr's "preprocess: ... imaginary layer ... in X s, ..., Y s" progress line.
PREPROCESS_LINE = re.compile(r"^preprocess: .* in ([0-9.]+) s, projection .*, ([0-9.]+) s$", re.M)


def cell(row, key, fmt):
    v = row.get(key)
    if v is None:
        return "" if key == "error" else "-"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    try:
        return fmt.format(v)
    except (ValueError, TypeError):
        return str(v)


def bench_one(args, tool, src, label, size, tets_in, workdir, floor_info=None):
    stem = f"{strip_suffix(os.path.basename(src))}__{label}__{tool}"
    dst = os.path.join(workdir, stem + ".mesh")
    if os.path.exists(dst):
        os.remove(dst)
    row = {"input": os.path.basename(src), "target_label": label, "target": size,
           "tool": tool, "tets_in": tets_in}
    if floor_info:
        row["hausdorff_bound"] = 0.5 * size / floor_info["diagonal"]
        row["hausdorff_floor"] = floor_info["floor"]
    cmd = tool_command(tool, args, src, dst, size)
    row["command"] = " ".join(shlex.quote(c) for c in cmd)
    floor = rss_floor_mb()
    run = run_measured(cmd, args.timeout, os.path.join(workdir, stem))
    row["seconds"] = run.seconds
    row["cpu_seconds"] = run.cpu_seconds
    row["peak_mb"] = run.peak_mb
    row["peak_mb_floor"] = floor
    if run.peak_mb is not None and run.peak_mb <= floor + 1.0:
        row["peak_mb"] = f"<={floor:.0f}"  # the tool used less than the measurable floor
    if tool == "mavr":  # its fixed cost, from the progress line (issue 3's speed target)
        pre = PREPROCESS_LINE.search(run.stderr)
        if pre:
            row["layer_seconds"], row["preprocess_seconds"] = float(pre.group(1)), float(pre.group(2))
    reported = last_json_line(run.stdout) or {}
    if isinstance(reported.get("seconds"), (int, float)):
        row["tool_seconds"] = reported["seconds"]  # the tool's own remeshing-only time
    if run.rc != 0 or run.timed_out:
        row["error"] = failure_text(run, tool)
        return row
    if not os.path.exists(dst):
        row["error"] = f"{tool}: exit 0 but no output file {dst}"
        return row
    if reported.get("tets_out") == 0:
        row["tets_out"] = 0
        row["error"] = f"{tool}: empty output (0 tets)"
        return row
    data, err = meshcheck(["compare", src, dst, "--target", f"{size:.10g}"],
                          args.meshcheck, args.check_timeout)
    if err:
        row["error"] = err
        return row
    out = data["output"]
    row.update({
        "tets_out": out["tets"],
        "dihedral_min": out["dihedral_min"],
        "dihedral_max": out["dihedral_max"],
        "tets_below_20": out["tets_min_dihedral_below"]["20"],
        "edges_in_range": out.get("edges_within_4/5_4/3_of_target"),
        "hausdorff_rel_max": data.get("hausdorff_rel_max"),
        "topology_preserved": data["topology_preserved"],
        "inverted_out": out["inverted_or_flat"],
    })
    if out["inverted_or_flat"]:
        row["error"] = f"{out['inverted_or_flat']} inverted or flat tets in the output"
    if not data["topology_preserved"]:
        row["signature_differences"] = data.get("signature_differences")
    return row


def prepare_input(args, path, workdir):
    """(mesh to remesh, [(label, absolute target)], material tets, error)."""
    if is_image(path):
        try:
            spacing = voxel_spacing(path)
        except (OSError, ValueError, struct.error) as e:
            return path, [], None, f"cannot read the image header: {e}"
        voxel = (spacing[0] * spacing[1] * spacing[2]) ** (1.0 / 3.0)
        targets = [(f"{t:g}vox", t * voxel) for t in args.image_targets]
        naive = os.path.join(workdir, strip_suffix(os.path.basename(path)) + "__naive.mesh")
        if not os.path.exists(naive) or args.reconvert:
            run = run_measured([args.mavr, "convert", path, naive], args.timeout,
                               os.path.join(workdir, strip_suffix(os.path.basename(path)) +
                                            "__convert"))
            if run.rc != 0 or run.timed_out:
                if os.path.exists(naive):
                    os.remove(naive)
                return path, targets, None, failure_text(run, "mavr convert")
            if not os.path.exists(naive):
                return path, targets, None, "mavr convert: exit 0 but no output mesh"
        src = naive
        stats, err = meshcheck(["stats", src], args.meshcheck, args.check_timeout)
    else:
        src = path
        stats, err = meshcheck(["stats", src], args.meshcheck, args.check_timeout)
        if stats:
            mean = stats["edge_length_mean"]
            targets = [(f"{t:g}x", t * mean) for t in args.targets]
        else:
            targets = []
    if err:
        return src, targets, None, err
    return src, targets, stats["tets"], None


def machine_line():
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            m = re.search(r"^model name\s*:\s*(.+)$", f.read(), re.M)
            if m:
                cpu = m.group(1).strip()
    except OSError:
        pass
    mem = ""
    try:
        with open("/proc/meminfo") as f:
            kb = int(re.search(r"MemTotal:\s*(\d+)", f.read()).group(1))
            mem = f", {kb / 1024 / 1024:.0f} GiB"
    except (OSError, AttributeError):
        pass
    return f"{os.cpu_count()} cores ({cpu}){mem}, {platform.platform()}"


def load_line():
    return "load average %.2f %.2f %.2f" % os.getloadavg()


def markdown(rows):
    keys = [c for c in COLUMNS]
    lines = ["| " + " | ".join(h for _, h, _ in keys) + " |",
             "|" + "|".join("---" for _ in keys) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(cell(r, k, f).replace("|", "\\|") for k, _, f in keys)
                     + " |")
    return "\n".join(lines)


def text_header():
    return "  ".join(h for _, h, _ in COLUMNS)


def text_row(row):
    return "  ".join(cell(row, k, f) for k, _, f in COLUMNS)


def parse_floats(s):
    return [float(x) for x in s.split(",") if x.strip()]


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--tools", default="mavr,cgal", help="comma-separated: mavr, cgal")
    p.add_argument("--mavr", default=os.path.join(REPO, "build", "mavr"), help="mavr binary")
    p.add_argument("--cgal", default=os.path.join(REPO, "build-bench", "bench", "cgal_remesh"),
                   help="CGAL baseline binary")
    p.add_argument("--meshcheck", default=MESHCHECK)
    p.add_argument("--inputs", nargs="+", default=None,
                   help="names, globs or paths (default: all meshes and images of shared/data); "
                        "commas also separate")
    p.add_argument("--targets", type=parse_floats, default=[0.5, 1.0, 2.0],
                   help="mesh targets, times the input's mean edge length (default 0.5,1,2)")
    p.add_argument("--image-targets", type=parse_floats, default=[2.0, 4.0],
                   help="image targets in voxels (default 2,4)")
    p.add_argument("--iterations", type=int, default=5)
    p.add_argument("--protect-boundaries", action="store_true",
                   help="pass --protect-boundaries to cgal_remesh")
    p.add_argument("--timeout", type=float, default=1800.0,
                   help="seconds per tool run (and per mavr convert); default 1800")
    p.add_argument("--check-timeout", type=float, default=1800.0,
                   help="seconds per meshcheck call; default 1800")
    p.add_argument("--workdir", default=None,
                   help="where outputs and logs go (default: a new /tmp/mavr-bench-*)")
    p.add_argument("--reconvert", action="store_true",
                   help="convert images again even if the workdir has the naive mesh")
    p.add_argument("--markdown", action="store_true",
                   help="print a Markdown table on stdout at the end (rows go to stderr)")
    p.add_argument("--json", metavar="OUT.json", help="write all rows and the setup as JSON")
    p.add_argument("--no-floor", action="store_true",
                   help="do not measure meshcheck's Hausdorff floor per input "
                        "(bench/hausdorff_floor.py: the input against its 1-to-8 refinement)")
    args = p.parse_args(argv)

    tools = [t.strip() for t in args.tools.split(",") if t.strip()]
    for t in tools:
        tool_command(t, args, "IN", "OUT", 1.0)  # unknown tool names fail here
    specs = None
    if args.inputs:
        specs = [s for arg in args.inputs for s in arg.split(",") if s]
    inputs = resolve_inputs(specs) if specs else default_inputs()
    workdir = args.workdir or f"/tmp/mavr-bench-{time.strftime('%Y%m%d-%H%M%S')}"
    os.makedirs(workdir, exist_ok=True)

    live = sys.stderr if args.markdown else sys.stdout
    load_at_start = load_line()
    started = datetime.datetime.now().astimezone()
    print(f"# run_bench {started:%Y-%m-%d %H:%M %Z} on {machine_line()}; {load_line()}; "
          f"outputs in {workdir}", file=live)
    print(text_header(), file=live, flush=True)
    rows = []
    for path in inputs:
        src, targets, tets_in, err = prepare_input(args, path, workdir)
        if err:
            labels = targets or [("-", None)]
            for label, size in labels:
                for tool in tools:
                    row = {"input": os.path.basename(path), "target_label": label,
                           "target": size, "tool": tool, "error": err}
                    rows.append(row)
                    print(text_row(row), file=live, flush=True)
            continue
        floor_info = None
        if not args.no_floor:
            try:  # in a child process: this one's size is every tool run's peak-memory floor
                run = subprocess.run([sys.executable, hausdorff_floor.__file__, src, "--meshcheck",
                                      args.meshcheck], capture_output=True, text=True,
                                     timeout=args.check_timeout)
                if run.returncode != 0:
                    raise RuntimeError(run.stderr.strip()[-300:])
                floor_info = json.loads(run.stdout.strip().splitlines()[-1])
            except (OSError, ValueError, RuntimeError, subprocess.TimeoutExpired) as e:
                print(f"# {os.path.basename(path)}: no meshcheck floor: {e}", file=live, flush=True)
        for label, size in targets:
            for tool in tools:
                row = bench_one(args, tool, src, label, size, tets_in, workdir, floor_info)
                row["input"] = os.path.basename(path)
                rows.append(row)
                print(text_row(row), file=live, flush=True)

    if args.markdown:
        print(markdown(rows))
        if "mavr" in tools and "cgal" in tools:  # issue 3's targets, counted
            print("\n" + "\n".join("- " + line for line in score_targets.score(rows)))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"date": started.isoformat(timespec="seconds"),
                       "machine": machine_line(),
                       "load_at_start_and_end": [load_at_start, load_line()],
                       "command": " ".join(shlex.quote(a) for a in [sys.argv[0]] + argv),
                       "iterations": args.iterations, "tools": tools, "workdir": workdir,
                       "rows": rows}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
