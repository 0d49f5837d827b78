#!/usr/bin/env python3
"""Real-time factor of chew.json for every skin method at its 0.1 mm setting.

    python3 tools/chew_realtime.py [--jawsim build/bin/jawsim] [--scene assets/scenes/chew.json]
                                   [--mesh-scene SCENE] [--quick]

For each method, tries its candidate fixed steps from the largest down and keeps the
largest whose skin stays within 0.1 mm RMS (over nodes, worst frame) of the converged
reference (rk4 at dt 0.125 ms, no sleeping: 2e-3 mm from rk4 at 0.5 ms, so converged
well below the 0.1 mm asked). Prints, per method: dt, skin error, the CPU time of the
whole run (rig + skin + loading, no render, one thread; CPU, not wall, because this
VM's cores are shared and wall time moves with the load), the real-time factor, and
the skin alone's factor (run CPU minus the rig-only run of the same scene, which is the
scene with its skin removed, as jaw_chew.json is). The Bullet skin runs at the same
steps as the explicit methods. The machine and load are printed first: wall times on
this shared VM move with it. Each timed run is repeated (--repeat, default 5) and its
least CPU kept: on a shared VM the load only ever adds time, so the minimum is the
estimate least disturbed by it (the rig-only run likewise).

The last column, "skin steps", leaves out the skin's fixed cost as well: the mesh import,
the skin's build, the Newton matrix's analysis and the start at rest are paid once per
run, whatever its length, so it times each run (and the rig-only one) over its first
frame too and gives simulated time past that frame over the skin's CPU past it,
(T - 1/fps) / ((cpu - cpu_1) - (rig - rig_1)): the factor a longer scene approaches.
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

from speed_common import machine_line

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

CANDIDATES = {
    "bdf2": [1 / 30, 1 / 60, 1 / 120, 1 / 240],
    "backward_euler": [1 / 30, 1 / 60, 1 / 120, 1 / 240, 1 / 480, 1 / 960],
    "rk4": [5e-4, 2.5e-4, 1.25e-4],
    "midpoint": [3e-4, 1.5e-4, 7.5e-5],
    "euler": [8e-5, 4e-5, 2e-5],
    "bullet": [2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5],
}


def timed(jawsim, scene, out, args, repeat):
    """run() without the trace, `repeat` times; the summary of the run with least CPU."""
    best = None
    for k in range(repeat):
        _, s = run(jawsim, scene, f"{out}_{k}", args, trace=False)
        if best is None or s["cpu_s"] < best["cpu_s"]:
            best = s
    return best


def run(jawsim, scene, out, args, trace=True):
    """Runs jawsim; returns its exit status and summary.json with "cpu_s" (user + system
    CPU time of the process) added."""
    cmd = [jawsim, "run", scene, "--out", out, "--no-render"] + args
    if trace:
        cmd.append("--trace")
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    summary = json.load(open(os.path.join(out, "summary.json")))
    summary["cpu_s"] = usage.ru_utime + usage.ru_stime
    return os.waitstatus_to_exitcode(status), summary


def read_trace(path):
    frames = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            frames.setdefault(float(row["t"]), []).append(
                (float(row["x"]), float(row["y"]), float(row["z"])))
    return frames


def worst_rms_mm(a, b):
    worst = 0.0
    for t, pa in a.items():
        pb = b.get(t)
        if pb is None:
            return math.inf
        s = sum((x - u) ** 2 + (y - v) ** 2 + (z - w) ** 2 for (x, y, z), (u, v, w) in zip(pa, pb))
        worst = max(worst, math.sqrt(s / len(pa)) * 1e3)
    return worst


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--jawsim", default=os.path.join(ROOT, "build", "bin", "jawsim"))
    ap.add_argument("--scene", default=os.path.join(ROOT, "assets", "scenes", "chew.json"))
    ap.add_argument("--methods", default="bdf2,backward_euler,rk4,midpoint,euler,bullet")
    ap.add_argument("--tolerance-mm", type=float, default=0.1)
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per setting (least CPU kept)")
    args = ap.parse_args()
    print(machine_line())
    tmp = tempfile.mkdtemp(prefix="chew_rt_")
    ref_dir = os.path.join(tmp, "ref")
    run(args.jawsim, args.scene, ref_dir, ["--method", "rk4", "--fixed", "--dt", "1.25e-4", "--no-sleep"])
    ref = read_trace(os.path.join(ref_dir, "trace.csv"))
    # The rig alone: the scene without its skin.
    scene = json.load(open(args.scene))
    scene.pop("skin", None)
    scene.pop("rest", None)
    rig_scene = os.path.join(os.path.dirname(os.path.abspath(args.scene)), ".rig_only_tmp.json")
    json.dump(scene, open(rig_scene, "w"))
    one_frame = ["--duration", repr(1.0 / scene["fps"])]
    try:
        rig = timed(args.jawsim, rig_scene, os.path.join(tmp, "rig"), [], args.repeat)
        rig_1 = timed(args.jawsim, rig_scene, os.path.join(tmp, "rig_1"), one_frame, args.repeat)
    finally:
        os.remove(rig_scene)
    rig_cpu = rig["cpu_s"]
    sim = rig["sim_time_s"]
    sim_past_first = sim - rig_1["sim_time_s"]
    rig_past_first = max(rig_cpu - rig_1["cpu_s"], 0.0)
    print(f"CPU: least of {args.repeat} runs each (the Bullet skin: one)")
    print(f"rig alone: {rig_cpu:.3f} s CPU for {sim:.2f} s simulated ({sim / rig_cpu:.2f}x real time)")
    print(f"rig alone past its first frame: {rig_past_first:.3f} s CPU")
    print("| method | dt | skin error (mm RMS, worst frame) | CPU (s) | real-time factor "
          "| skin alone | skin's fixed cost (s) | skin steps |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for method in args.methods.split(","):
        chosen = None
        for dt in CANDIDATES[method]:
            out = os.path.join(tmp, f"{method}_{dt:.3g}")
            extra = ["--skin", "bullet", "--no-sleep", "--method", "rk4"] if method == "bullet" else ["--method", method]
            rc, s = run(args.jawsim, args.scene, out, extra + ["--fixed", "--dt", repr(dt)])
            if rc != 0 or s["status"] != "ok":
                continue
            err = worst_rms_mm(read_trace(os.path.join(out, "trace.csv")), ref)
            if err <= args.tolerance_mm:
                # Timed again without the trace (its writing is not the solver's cost).
                repeat = 1 if method == "bullet" else args.repeat
                s = timed(args.jawsim, args.scene, out + "_t", extra + ["--fixed", "--dt", repr(dt)],
                          repeat)
                s1 = timed(args.jawsim, args.scene, out + "_1",
                           extra + ["--fixed", "--dt", repr(dt)] + one_frame, repeat)
                chosen = (dt, err, s, s1)
                break
        if chosen is None:
            print(f"| {method} | none of {CANDIDATES[method]} within {args.tolerance_mm} mm "
                  "| | | | | | |")
            continue
        dt, err, s, s1 = chosen
        cpu = s["cpu_s"]
        skin = max(cpu - rig_cpu, 1e-9)
        skin_first = max(s1["cpu_s"] - rig_1["cpu_s"], 0.0)  # loading, start at rest, a frame
        skin_steps = max((cpu - s1["cpu_s"]) - rig_past_first, 1e-9)
        print(f"| {method} | {dt:.4g} s | {err:.3g} | {cpu:.3f} | {sim / cpu:.2f}x | {sim / skin:.1f}x "
              f"| {skin_first:.3f} | {sim_past_first / skin_steps:.1f}x |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
