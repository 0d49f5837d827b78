#!/usr/bin/env python3
"""CPU time of jaw-rig runs, two binaries interleaved, and how far their jaw.csv differ.

    python3 tools/rig_speed.py --before OLD/jawsim [--after build/bin/jawsim]
                               [--scenes assets/scenes/jaw_chew.json,assets/scenes/chew.json]
                               [--repeats 7] [--rig-only]

Each scene runs with --no-render, REPEATS times per binary, the two binaries taking turns
(A B A B ...), so a slow spell of this shared VM hits both alike; printed per scene and
binary: the median and the spread (min-max) of the process's CPU time (user + system,
the importer child's included: it is reaped before jawsim exits), and the ratio of the
medians. --rig-only also runs each scene that has a skin with the skin removed (what chew_realtime.py
calls the rig alone). Then tools/jaw_csv_diff.py compares the two binaries' jaw.csv
(the mandible's incisal point and condyles, mm) and their smallest teeth gaps. The
machine and the load average are printed first and last.

--identical instead runs every scene once per binary, with its skin removed, and
compares the rig's outputs (jaw.csv, bodies.csv, bodies.obj, food.csv, food_trace.csv)
byte for byte: the check that a change is a pure speed-up. E.g. all jaw scenes:
    python3 tools/rig_speed.py --before OLD/jawsim --identical --scenes \
      $(grep -l '"jaw"' assets/scenes/*.json | paste -sd,)
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cpu_of_run(jawsim, scene, out):
    p = subprocess.Popen([jawsim, "run", scene, "--no-render", "--out", out],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"rig_speed: {jawsim} run {scene} failed")
    return usage.ru_utime + usage.ru_stime


def machine():
    model = ""
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            model = line.split(":", 1)[1].strip()
            break
    return f"{model}, {os.cpu_count()} cores"


def load():
    return " ".join(open("/proc/loadavg").read().split()[:3])


def before_scene(args, scene):
    """The scene the BEFORE binary runs: the same file, or its namesake in --before-scenes."""
    if args.before_scenes is None:
        return scene
    return os.path.join(args.before_scenes, os.path.basename(scene))


def rig_only(scene, tmp):
    """The scene without its skin, written beside it (mesh paths stay relative)."""
    s = json.load(open(scene))
    s.pop("skin", None)
    s.pop("rest", None)
    path = os.path.join(os.path.dirname(os.path.abspath(scene)),
                        f".rig_only_{os.getpid()}_{len(os.listdir(tmp))}_{os.path.basename(scene)}")
    open(os.path.join(tmp, os.path.basename(path) + ".made"), "w").close()
    json.dump(s, open(path, "w"))
    return path


def check_identical(args, tmp):
    """Every scene once per binary (rig only, full duration); the rig's outputs compared
    byte for byte. Returns the number of scenes that differ."""
    differ = 0
    for scene in args.scenes.split(","):
        path = rig_only(scene, tmp) if "skin" in json.load(open(scene)) else scene
        try:
            outs = [os.path.join(tmp, f"id_{os.path.basename(scene)}_{w}") for w in ("b", "a")]
            cpu = [cpu_of_run(b, path, o) for b, o in zip((args.before, args.after), outs)]
        finally:
            if path != scene:
                os.remove(path)
        files = [f for f in ("jaw.csv", "food.csv", "bodies.csv", "bodies.obj", "food_trace.csv")
                 if os.path.exists(os.path.join(outs[0], f))]
        same = [f for f in files
                if open(os.path.join(outs[0], f), "rb").read() ==
                open(os.path.join(outs[1], f), "rb").read()]
        differ += len(same) != len(files)
        verdict = "identical" if len(same) == len(files) else \
            "DIFFERENT: " + ", ".join(f for f in files if f not in same)
        print(f"{scene}: {', '.join(files)} {verdict} (CPU {cpu[0]:.3f} s before, {cpu[1]:.3f} s after)")
        sys.stdout.flush()
    return differ


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", required=True)
    ap.add_argument("--after", default=os.path.join(ROOT, "build", "bin", "jawsim"))
    ap.add_argument("--scenes", default="assets/scenes/jaw_chew.json,assets/scenes/chew.json")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--before-scenes", help="folder holding BEFORE's versions of the scenes "
                    "(same file names), when a change edited them; default: the same files")
    ap.add_argument("--rig-only", action="store_true")
    ap.add_argument("--identical", action="store_true",
                    help="only compare the rig's outputs byte for byte (exit 1 if any differ)")
    args = ap.parse_args()
    print(f"Machine: {machine()}, load average {load()}")
    tmp = tempfile.mkdtemp(prefix="rig_speed_")
    if args.identical:
        return 1 if check_identical(args, tmp) else 0
    scenes = [((before_scene(args, s), s), s) for s in args.scenes.split(",")]
    made = []
    if args.rig_only:
        for (b, a), label in list(scenes):
            if "skin" not in json.load(open(a)):
                continue  # already the rig alone
            made += [rig_only(b, tmp), rig_only(a, tmp)]
            scenes.append(((made[-2], made[-1]), label + " (rig only)"))
    try:
        print("| scene | before: CPU median (min-max) s | after | after / before | jaw.csv |")
        print("| --- | --- | --- | --- | --- |")
        for k, (scene, label) in enumerate(scenes):
            cpu = {"before": [], "after": []}
            outs = {w: os.path.join(tmp, f"{k}_{w}") for w in cpu}
            for _ in range(args.repeats):
                for i, (which, binary) in enumerate((("before", args.before), ("after", args.after))):
                    cpu[which].append(cpu_of_run(binary, scene[i], outs[which]))
            med = {w: statistics.median(v) for w, v in cpu.items()}
            diff = subprocess.run(
                [sys.executable, os.path.join(ROOT, "tools", "jaw_csv_diff.py"),
                 os.path.join(outs["before"], "jaw.csv"), os.path.join(outs["after"], "jaw.csv"),
                 "--scene", scene[1]], capture_output=True, text=True).stdout.splitlines()
            worst = max(float(line.split("distance ")[1].split(" mm")[0])
                        for line in diff if "largest distance" in line)
            gaps = [line for line in diff if line.startswith("teeth_gap_m")][0]
            gap = gaps.split("smallest gap ")[1]
            spread = {w: f"{med[w]:.3f} ({min(v):.3f}-{max(v):.3f})" for w, v in cpu.items()}
            print(f"| {label} | {spread['before']} | {spread['after']} | "
                  f"{med['after'] / med['before']:.3f} | {worst:.4f} mm; gaps {gap} |")
            sys.stdout.flush()
    finally:
        for path in made:
            os.remove(path)
    print(f"load average at the end {load()}")


if __name__ == "__main__":
    sys.exit(main())
