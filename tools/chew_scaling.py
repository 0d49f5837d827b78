#!/usr/bin/env python3
"""How chew.json's skin cost grows with the mesh: coarse, default and fine head (or face).

    python3 tools/chew_scaling.py [--jawsim build/bin/jawsim] [--scene assets/scenes/chew.json]
                                  [--repeat 3] [--meshes head_coarse.glb,head.glb,head_fine.glb]

Runs the scene (its own method and step, no render, one thread) with skin.face.mesh
switched to each of --meshes (assets/meshes; default the closed heads chew.json's own
mesh is one of; `--meshes face_coarse.glb,face.glb,face_fine.glb` for the open face
sheets chew.json used until session 11), and once without its skin (the rig alone). The skin's
cost is the run's CPU (user + system, children included) minus the rig-only run's; each
is the least of --repeat runs (the fine mesh: one), since on a shared VM the load only
adds time. Prints nodes, the skin's CPU, Newton iterations and factorizations per face,
and the exponent p of cost ~ nodes^p between each pair of faces. The coarse face's skin
costs about a third of the rig alone, so its figure, and every exponent from it, moves
with the load by several hundredths between runs.
"""

import argparse
import json
import math
import os
import tempfile

from speed_common import machine_line, run_cpu

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HEADS = "head_coarse.glb,head.glb,head_fine.glb"


def least(jawsim, scene, scene_dir, name, repeat, tmp):
    """Runs `scene` (written beside the original, so its relative paths hold) `repeat`
    times; the (CPU, summary) of the run with least CPU."""
    path = os.path.join(scene_dir, f".scaling_{name}_tmp.json")
    json.dump(scene, open(path, "w"))
    try:
        runs = [run_cpu(jawsim, path, os.path.join(tmp, f"{name}_{k}")) for k in range(repeat)]
    finally:
        os.remove(path)
    return min(runs, key=lambda r: r[0])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--jawsim", default=os.path.join(ROOT, "build", "bin", "jawsim"))
    ap.add_argument("--scene", default=os.path.join(ROOT, "assets", "scenes", "chew.json"))
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--meshes", default=HEADS, help="comma-separated, coarse to fine")
    args = ap.parse_args()
    scene_dir = os.path.dirname(os.path.abspath(args.scene))
    print(machine_line())
    tmp = tempfile.mkdtemp(prefix="chew_scaling_")
    base = json.load(open(args.scene))
    rig_scene = {k: v for k, v in base.items() if k not in ("skin", "rest")}
    rig_cpu, _ = least(args.jawsim, rig_scene, scene_dir, "rig", args.repeat, tmp)
    it = base["integrator"]
    print(f"{args.scene}: {it['method']} at dt {it['dt_s']:.4g} s; rig alone {rig_cpu:.3f} s CPU "
          f"(least of {args.repeat})")
    print("| face | nodes | skin CPU (s) | Newton iterations | factorizations |")
    print("| --- | ---: | ---: | ---: | ---: |")
    rows = []
    faces = args.meshes.split(",")
    for face in faces:
        scene = json.loads(json.dumps(base))
        scene["skin"]["face"]["mesh"] = "../meshes/" + face
        cpu, s = least(args.jawsim, scene, scene_dir, face.split(".")[0],
                       1 if "fine" in face else args.repeat, tmp)
        skin = cpu - rig_cpu
        print(f"| {face} | {s['nodes']} | {skin:.3f} | {s.get('newton_iterations')} "
              f"| {s.get('factorizations')} |", flush=True)
        if skin > 0:
            rows.append((face, s["nodes"], skin))
        else:  # the load's noise exceeds the skin's cost: no exponent from it
            print(f"{face}: the run took no more CPU than the rig alone; use a larger --repeat")
    for i in range(len(rows)):
        for j in range(i + 1, len(rows)):
            (fa, na, ca), (fb, nb, cb) = rows[i], rows[j]
            print(f"{fa} -> {fb}: cost ~ nodes^{math.log(cb / ca) / math.log(nb / na):.2f}")


if __name__ == "__main__":
    main()
