#!/usr/bin/env bash
# Reruns the benchmark behind README's "Study" table: `jawsim study` on
# assets/scenes/chew.json (the coarse head, 1512 nodes; the whole scene by default) and
# prints the table of its headline figures with the machine named (lscpu model, cores).
# Extra arguments go to `jawsim study` (e.g. --quick, --repeats 5, --duration 0.6).
#
#   tools/run_study.sh [OUT_DIR] [study options...]     # OUT_DIR default: study_out
#
# Needs a built jawsim (build/bin/jawsim, or $JAWSIM), python3 (table) and, for the
# charts, a Python with matplotlib (Debian: python3-matplotlib).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jawsim="${JAWSIM:-$here/build/bin/jawsim}"
out="${1:-study_out}"
[[ $# -gt 0 ]] && shift
if [[ ! -x "$jawsim" ]]; then
  echo "run_study.sh: no jawsim binary at $jawsim (build first: cmake -S . -B build && cmake --build build -j2)" >&2
  exit 1
fi

"$jawsim" study "$here/assets/scenes/chew.json" --out "$out" "$@"

cpu="$(lscpu | sed -n 's/^Model name: *//p' | head -1)"
cores="$(nproc)"
python3 - "$out/study_summary.json" "$cpu" "$cores" <<'EOF'
import json, sys

summary_path, cpu, cores = sys.argv[1], sys.argv[2], sys.argv[3]
s = json.load(open(summary_path))
wp = s.get("work_precision", {})
st = s.get("stability", {})
sc = s.get("scaling", {})
names = {"euler": "Euler", "midpoint": "midpoint", "rk4": "RK4",
         "backward_euler": "backward Euler", "bdf2": "BDF2", "bullet": "Bullet skin"}
KEYS = ["euler", "midpoint", "rk4", "backward_euler", "bdf2", "bullet"]
IMPLICIT = ("backward_euler", "bdf2")


def fmt(v, unit="", digits=3):
    return "n/a" if v is None else ("%.*g%s" % (digits, v, unit))


print()
print("Machine: %s, %s cores (load average at start %s). Scene: %s, %d nodes, "
      "%.3g s simulated, study wall time %.0f s." % (
          cpu, cores, s["machine"].get("load_average_at_start", "?"), s["scene"], s["nodes"],
          wp.get("duration_s", 0), s.get("wall_time_s", 0)))
print()
# The headline (0.1 mm) and a tight target (1e-4 mm) where the curves differ.
for target in wp.get("at_equal_error", []):
    t = target["target_rms_mm"]
    if t not in (0.1, 1e-4):
        continue
    print("At %g mm RMS error:" % t)
    print()
    print("| method | wall time, s | x fastest (wall) | CPU time, s | x fastest (CPU) | "
          "force evaluations | Newton it. / solves / factorizations | run | how |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for key in KEYS:
        m = target["methods"].get(key)
        if m is None:
            continue
        ratio = target.get("time_over_fastest_lattice_method", {}).get(key)
        cpu_ratio = target.get("cpu_time_over_fastest_lattice_method", {}).get(key)
        evals = m.get("force_evals")
        evals = "n/a" if evals is None else ("%.0f" % evals + (" steps" if key == "bullet" else ""))
        best = m.get(m.get("curve"), {}) if m.get("curve") in ("fixed", "adaptive") else {}
        setting = best.get("setting")
        run = m.get("curve", "none")
        if setting is not None:
            run += (" h %.3g ms" % (1e3 * setting)) if run == "fixed" else (" rtol %.0e" % setting)
        newton = "-"
        if key in IMPLICIT and m.get("newton_iterations") is not None:
            newton = "%.0f / %.0f / %.0f" % (m["newton_iterations"], m["linear_solves"],
                                             m["factorizations"])
        print("| %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            names[key], fmt(m.get("wall_s")), fmt(ratio), fmt(m.get("cpu_s")), fmt(cpu_ratio),
            evals, newton, run, m.get("basis")))
    print()
    if target.get("best_implicit_time_over_bullet") is not None:
        print("Best implicit method (%s) over the Bullet skin at %g mm, same run: %.3g x wall "
              "time, %.3g x CPU time." % (names[target["best_implicit_method"]], t,
                                          target["best_implicit_time_over_bullet"],
                                          target["best_implicit_cpu_time_over_bullet"]))
        print()
ref = wp.get("reference", {})
print("Reference: RK4 h = %s ms; one more halving changes it by %s mm RMS." % (
    fmt(1e3 * ref.get("dt_s", 0)), fmt(ref.get("change_rms_mm"))))
omega = s.get("spectrum", {}).get("omega_max_rad_s")
print()
print("Stability (omega_max = %s rad/s, fixed time %s s):" % (fmt(omega, "", 5),
                                                           fmt(st.get("duration_s"))))
print()
print("| method | measured failure step, ms | theory undamped, ms | theory with damping, ms |")
print("| --- | --- | --- | --- |")
for key in KEYS:
    l = st.get("limits", {}).get(key)
    if l is None:
        continue
    ms = lambda v: "none" if v == 0 else fmt(None if v is None else 1e3 * v, "", 4)
    if l.get("theory_unbounded"):
        up_to = l.get("no_failure_up_to_s")
        failed = ("no failure up to %s ms (%.3g frame intervals, h omega_max %.0f)" % (
            ms(up_to), l.get("no_failure_up_to_frame_intervals", 0), up_to * (omega or 0))
            if up_to else ms(l.get("measured_failure_step_s")))
        print("| %s | %s | unbounded (L-stable) | unbounded |" % (names[key], failed))
        continue
    print("| %s | %s | %s | %s |" % (names[key], ms(l.get("measured_failure_step_s")),
                                     ms(l.get("theory_undamped_step_s")),
                                     ms(l.get("theory_damped_step_s"))))
print()
if "exponent_common_step" in sc:
    print("Scaling: RK4 cost ~ nodes^%.2f per step (common step), nodes^%.2f at each mesh's own "
          "stable step." % (sc["exponent_common_step"], sc["exponent_own_step"]))
for key, f in sorted(sc.get("implicit", {}).items()):
    print("Scaling: %s at a common h = %s ms: cost ~ nodes^%s (coarse to fine alone: %s)." % (
        names.get(key, key), fmt(1e3 * f["dt_s"]), fmt(f.get("exponent_common_step")),
        fmt(f.get("exponent_coarse_to_fine"))))
rows = [r for r in sc.get("rows", []) if r.get("step_basis") == "implicit_common"]
if rows:
    print()
    print("| mesh | nodes | method | h, ms | wall s per simulated s | skin only | Newton it. | "
          "factorizations |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        print("| %s | %d | %s | %s | %s | %s | %d | %d |" % (
            r["mesh"], r["nodes"], r["method"], fmt(1e3 * r["dt_s"]), fmt(r["wall_s_per_sim_s"]),
            fmt(r["skin_wall_s_per_sim_s"]), r.get("newton_iterations", 0),
            r.get("factorizations", 0)))
EOF
