#!/usr/bin/env python3
"""How chew.json's skin cost grows with the mesh: coarse, default and fine face.

    python3 tools/chew_scaling.py [--jawsim build/bin/jawsim] [--scene assets/scenes/chew.json]
                                  [--repeat 3]

Runs the scene (its own method and step, no render, one thread) with skin.face.mesh
switched to each bundled face, and once without its skin (the rig alone). The skin's
cost is the run's CPU (user + system, children included) minus the rig-only run's; each
is the least of --repeat runs (the fine face: one), since on a shared VM the load only
adds time. Prints nodes, the skin's CPU, Newton iterations and factorizations per face,
and the exponent p of cost ~ nodes^p between each pair of faces.
"""

import argparse
import json
import math
import os
import subprocess
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FACES = ["face_coarse.glb", "face.glb", "face_fine.glb"]


def run(jawsim, scene_path, out):
    p = subprocess.Popen([jawsim, "run", scene_path, "--out", out, "--no-render"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{scene_path}: exit {os.waitstatus_to_exitcode(status)}")
    return usage.ru_utime + usage.ru_stime, json.load(open(os.path.join(out, "summary.json")))


def least(jawsim, scene, name, repeat, tmp):
    path = os.path.join(os.path.dirname(os.path.abspath(SCENE[0])), f".scaling_{name}_tmp.json")
    json.dump(scene, open(path, "w"))
    try:
        runs = [run(jawsim, path, os.path.join(tmp, f"{name}_{k}")) for k in range(repeat)]
    finally:
        os.remove(path)
    return min(runs, key=lambda r: r[0])


SCENE = [None]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--jawsim", default=os.path.join(ROOT, "build", "bin", "jawsim"))
    ap.add_argument("--scene", default=os.path.join(ROOT, "assets", "scenes", "chew.json"))
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    SCENE[0] = args.scene
    model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo")
                  if l.startswith("model name")), "")
    print(f"Machine: {model}, {os.cpu_count()} cores, load average "
          f"{open('/proc/loadavg').read().split()[:3]}")
    tmp = tempfile.mkdtemp(prefix="chew_scaling_")
    base = json.load(open(args.scene))
    rig_scene = {k: v for k, v in base.items() if k not in ("skin", "rest")}
    rig_cpu, _ = least(args.jawsim, rig_scene, "rig", args.repeat, tmp)
    it = base["integrator"]
    print(f"{args.scene}: {it['method']} at dt {it['dt_s']:.4g} s; rig alone {rig_cpu:.3f} s CPU "
          f"(least of {args.repeat})")
    print("| face | nodes | skin CPU (s) | Newton iterations | factorizations |")
    print("| --- | ---: | ---: | ---: | ---: |")
    rows = []
    for face in FACES:
        scene = json.loads(json.dumps(base))
        scene["skin"]["face"]["mesh"] = "../meshes/" + face
        cpu, s = least(args.jawsim, scene, face.split(".")[0], 1 if "fine" in face else args.repeat,
                       tmp)
        skin = max(cpu - rig_cpu, 1e-9)
        rows.append((face, s["nodes"], skin))
        print(f"| {face} | {s['nodes']} | {skin:.3f} | {s.get('newton_iterations')} "
              f"| {s.get('factorizations')} |", flush=True)
    for i in range(len(rows)):
        for j in range(i + 1, len(rows)):
            (fa, na, ca), (fb, nb, cb) = rows[i], rows[j]
            print(f"{fa} -> {fb}: cost ~ nodes^{math.log(cb / ca) / math.log(nb / na):.2f}")


if __name__ == "__main__":
    main()
