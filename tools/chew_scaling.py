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

The "past frame 1" columns leave out the skin's fixed cost, as chew_realtime.py's "skin
steps" does: the mesh import, the skin's build, the Newton matrix's ordering and
analysis and the start at rest are paid once per run, whatever its length, and grow
faster with the mesh than the steps do (the ordering, and the start's factorizations).
Each face (and the rig alone) also runs over its first frame only, and the skin's cost
past it is (cpu - cpu_1) - (rig - rig_1): the cost per simulated second a longer scene
approaches, whose exponent is printed too.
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
    one_frame = 1.0 / base.get("fps", 30)
    rig_1, _ = least(args.jawsim, dict(rig_scene, duration_s=one_frame), scene_dir, "rig_1",
                     args.repeat, tmp)
    it = base["integrator"]
    print(f"{args.scene}: {it['method']} at dt {it['dt_s']:.4g} s; rig alone {rig_cpu:.3f} s CPU "
          f"(least of {args.repeat})")
    print("| face | nodes | skin CPU (s) | Newton iterations | factorizations "
          "| skin CPU past frame 1 (s) |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    rows = []
    steps = []
    faces = args.meshes.split(",")
    for face in faces:
        scene = json.loads(json.dumps(base))
        scene["skin"]["face"]["mesh"] = "../meshes/" + face
        cpu, s = least(args.jawsim, scene, scene_dir, face.split(".")[0],
                       1 if "fine" in face else args.repeat, tmp)
        skin = cpu - rig_cpu
        cpu_1, _ = least(args.jawsim, dict(scene, duration_s=one_frame), scene_dir,
                         face.split(".")[0] + "_1", 1 if "fine" in face else args.repeat, tmp)
        past = (cpu - cpu_1) - (rig_cpu - rig_1)
        print(f"| {face} | {s['nodes']} | {skin:.3f} | {s.get('newton_iterations')} "
              f"| {s.get('factorizations')} | {past:.3f} |", flush=True)
        if past > 0:
            steps.append((face, s["nodes"], past))
        if skin > 0:
            rows.append((face, s["nodes"], skin))
        else:  # the load's noise exceeds the skin's cost: no exponent from it
            print(f"{face}: the run took no more CPU than the rig alone; use a larger --repeat")
    for i in range(len(rows)):
        for j in range(i + 1, len(rows)):
            (fa, na, ca), (fb, nb, cb) = rows[i], rows[j]
            print(f"{fa} -> {fb}: cost ~ nodes^{math.log(cb / ca) / math.log(nb / na):.2f}")
    for i in range(len(steps)):
        for j in range(i + 1, len(steps)):
            (fa, na, ca), (fb, nb, cb) = steps[i], steps[j]
            print(f"{fa} -> {fb}, past frame 1: cost ~ nodes^"
                  f"{math.log(cb / ca) / math.log(nb / na):.2f}")


if __name__ == "__main__":
    main()
