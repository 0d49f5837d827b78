#!/usr/bin/env python3
"""Rest mode's static Newton solve against pseudo-time relaxation on eat.json's frames.

    python3 tools/rest_speedup.py [--jawsim build/bin/jawsim] [--scene assets/scenes/eat.json]
                                  [--duration 1.5] [--force-tol 1e-4] [--relax-rk4]

Runs the scene in rest mode (each frame's static equilibrium, render off) with
rest.solver "newton" and "relax" at the same rest.force_tol_N, and once more for a
single frame to measure loading. Prints each solver's CPU time (user + system: this VM's
cores are shared, and wall time moves with the load), the time spent on frames (run
minus loading; it includes the jaw rig, the same in both), their ratio, the solvers'
counters, and how far apart the two equilibria are (RMS over nodes, worst frame; both
stop at the same force tolerance, so they should agree to well under 0.1 mm). It also
runs the scene without its skin (the rig alone) over the same frames and over one, and
prints the solvers' own speed-up: each run's frames minus the rig's frames, so that
neither the rig nor any loading is in either side.

The timed runs write no trace: trace.csv (every node at every frame, about 1 s of
formatting on eat.json) is the same cost for both solvers and no part of either; the
equilibria are compared on separate runs with --trace. Newton's timed run, the short
one and so the one the load disturbs most, is repeated (--repeat, least CPU kept), as
is loading.
"""

import argparse
import csv
import json
import math
import os
import tempfile

from speed_common import machine_line, run_cpu

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def read_trace(path):
    frames = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            frames.setdefault(round(float(row["t"]), 9), []).append(
                (float(row["x"]), float(row["y"]), float(row["z"])))
    return frames


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--jawsim", default=os.path.join(ROOT, "build", "bin", "jawsim"))
    ap.add_argument("--scene", default=os.path.join(ROOT, "assets", "scenes", "eat.json"))
    ap.add_argument("--duration", type=float, default=1.5)
    ap.add_argument("--force-tol", type=float, default=1e-4)
    ap.add_argument("--repeat", type=int, default=3, help="timed runs of loading and newton")
    ap.add_argument("--relax-rk4", action="store_true",
                    help="also relax on RK4 at 0.5 ms (the scenes' integrator before bdf2)")
    args = ap.parse_args()
    print(machine_line())
    tmp = tempfile.mkdtemp(prefix="rest_speedup_")
    base = json.load(open(args.scene))
    scene_dir = os.path.dirname(os.path.abspath(args.scene))
    results = {}
    runs = [("load", 1e-4), ("rig_load", 1e-4), ("rig", args.duration), ("newton", args.duration),
            ("relax", args.duration)]
    if args.relax_rk4:
        runs.append(("relax_rk4", args.duration))

    for name, duration in runs:
        scene = dict(base)
        scene["duration_s"] = duration
        scene["rest"] = {"solver": "relax" if name.startswith("relax") else "newton",
                         "force_tol_N": args.force_tol}
        if name.startswith("rig"):  # the jaw rig alone: no skin to solve
            scene.pop("skin", None)
            scene.pop("rest", None)
            scene.pop("food", None)
        if name == "relax_rk4":  # the pseudo-time relaxation on the explicit RK4 the
            # scenes used before the implicit methods (tests/former_eat_integrator.hpp)
            scene["integrator"] = {"method": "rk4", "adaptive": False, "dt_s": 5e-4}
        path = os.path.join(scene_dir, f".rest_speedup_{name}_tmp.json")
        json.dump(scene, open(path, "w"))
        try:
            repeat = args.repeat if name in ("load", "rig_load", "rig", "newton") else 1
            for k in range(repeat):
                timed = run_cpu(args.jawsim, path, os.path.join(tmp, f"{name}_{k}"))
                if name not in results or timed[0] < results[name][0]:
                    results[name] = timed
            if name in ("newton", "relax"):
                run_cpu(args.jawsim, path, os.path.join(tmp, name), ["--trace"])  # compared below
        finally:
            os.remove(path)
    load = results["load"][0]
    rig_frames = max(results["rig"][0] - results["rig_load"][0], 0.0)
    solvers = [r[0] for r in runs if r[0] not in ("load", "rig_load", "rig")]
    print(f"{args.scene}, {args.duration} s ({results['newton'][1]['frames']} frames), "
          f"rest.force_tol_N {args.force_tol}; loading (one frame) {load:.2f} s CPU; "
          f"the rig alone's frames (no skin) {rig_frames:.2f} s CPU")
    print("| solver | CPU (s) | frames' CPU (s) | solver alone (s) | Newton iterations "
          "| factorizations | force evaluations | pseudo-time steps |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    frames_cpu, solver_cpu = {}, {}
    for name in solvers:
        cpu, s = results[name]
        frames_cpu[name] = max(cpu - load, 1e-9)
        solver_cpu[name] = max(frames_cpu[name] - rig_frames, 1e-9)
        print(f"| {name} | {cpu:.2f} | {frames_cpu[name]:.2f} | {solver_cpu[name]:.2f} "
              f"| {s.get('newton_iterations', 0)} "
              f"| {s.get('factorizations', 0)} | {s.get('force_evals', 0)} "
              f"| {s.get('steps_accepted', 0)} |")
    a = read_trace(os.path.join(tmp, "newton", "trace.csv"))
    b = read_trace(os.path.join(tmp, "relax", "trace.csv"))
    worst = max(math.sqrt(sum(math.dist(p, q) ** 2 for p, q in zip(a[t], b[t])) / len(a[t]))
                for t in a if t in b)
    print(f"speed-up of newton over relax: {frames_cpu['relax'] / frames_cpu['newton']:.1f}x "
          f"on the frames, {results['relax'][0] / results['newton'][0]:.1f}x whole runs; "
          f"equilibria {worst * 1e3:.4f} mm RMS apart (worst frame)")
    print(f"speed-up of the newton solve over the relax one (frames minus the rig's frames): "
          f"{solver_cpu['relax'] / solver_cpu['newton']:.1f}x")
    if args.relax_rk4:
        print(f"speed-up of newton over relax on rk4: "
              f"{frames_cpu['relax_rk4'] / frames_cpu['newton']:.1f}x on the frames, "
              f"{results['relax_rk4'][0] / results['newton'][0]:.1f}x whole runs, "
              f"{solver_cpu['relax_rk4'] / solver_cpu['newton']:.1f}x the solvers alone")
    for name in solvers:
        bad = results[name][1].get("rest_mode", {}).get("frames_not_converged", 0)
        if bad:
            print(f"{name}: {bad} frames not converged")


if __name__ == "__main__":
    main()
