#!/usr/bin/env python3
"""Charts of `jawsim study` from its CSVs (restyle freely; the CSVs are the data).

    python3 tools/plot_study.py DIR

reads DIR/work_precision.csv, DIR/stability.csv, DIR/scaling.csv and
DIR/study_summary.json (any may be missing) and writes work_precision.png,
stability.png and scaling.png beside them. Needs matplotlib (Debian:
python3-matplotlib); exits 3 with a message naming the package when it is missing.
"""

import csv
import json
import math
import os
import sys

COLORS = {"euler": "tab:blue", "midpoint": "tab:orange", "rk4": "tab:green", "bullet": "tab:red",
          "backward_euler": "tab:purple", "bdf2": "tab:brown"}
ORDER = ["euler", "midpoint", "rk4", "backward_euler", "bdf2", "bullet"]
IMPLICIT = ("backward_euler", "bdf2")


def need_matplotlib():
    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        import matplotlib  # noqa: F401
        import matplotlib.pyplot as plt
    except ImportError:
        sys.stderr.write(
            "plot_study.py: matplotlib is not installed for %s: install Debian's "
            "python3-matplotlib (apt-get install python3-matplotlib) or "
            "'pip install matplotlib', then rerun: %s %s DIR\n"
            % (sys.executable, os.path.basename(sys.executable), sys.argv[0]))
        sys.exit(3)
    return plt


def read_csv(path):
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    try:
        v = float(s)
    except (TypeError, ValueError):
        return float("nan")
    return v


def finite(v):
    return v is not None and not math.isnan(v) and not math.isinf(v)


def loglog_slope(xs, ys):
    pts = [(math.log10(x), math.log10(y)) for x, y in zip(xs, ys) if x > 0 and y > 0]
    if len(pts) < 2:
        return None
    n = len(pts)
    mx = sum(p[0] for p in pts) / n
    my = sum(p[1] for p in pts) / n
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    if sxx == 0:
        return None
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx


def method_key(m):
    return ORDER.index(m) if m in ORDER else len(ORDER)


# --------------------------------------------------------------------------------------
def plot_work_precision(plt, rows, summary, out):
    target = 0.1
    wp = (summary or {}).get("work_precision", {})
    ref = wp.get("reference", {})
    fig, axes = plt.subplots(1, 3, figsize=(17, 6.4))
    ok = [r for r in rows if r["status"] == "ok" and num(r["error_rms_mm"]) > 0]
    errors = [num(r["error_rms_mm"]) for r in ok]
    top = max(errors) * 10 if errors else 1.0
    bottom = min(errors) / 10 if errors else 1e-6
    if finite(ref.get("change_rms_mm")) and ref.get("change_rms_mm", 0) > 0:
        bottom = min(bottom, ref["change_rms_mm"] / 3)
    fail_y = top  # failed runs have no error: drawn on the top edge
    curves = sorted({(r["method"], r["adaptive"]) for r in rows},
                    key=lambda c: (method_key(c[0]), c[1]))
    panels = [("wall_s", "wall time, s (median of repeats)"),
              ("force_evals", "force evaluations (implicit: one per Newton iteration and "
                              "line-search trial,\nplus solves and factorizations, not counted)"),
              ("setting", "fixed step h, s")]
    failed_labelled = set()
    for ax, (xkey, xlabel) in zip(axes, panels):
        for method, adaptive in curves:
            if xkey == "setting" and adaptive == "1":
                continue
            color = COLORS.get(method, "gray")
            style = "--" if adaptive == "1" else "-"
            marker = "s" if adaptive == "1" else "o"
            label = "%s %s" % (method, "adaptive" if adaptive == "1" else "fixed")
            # In order of the setting (step or rtol, loose to tight): the path a user
            # walks by tightening it, even where the cost does not fall monotonically.
            mine = sorted((r for r in ok if r["method"] == method and r["adaptive"] == adaptive
                           and num(r[xkey]) > 0), key=lambda r: -num(r["setting"]))
            pts = [(num(r[xkey]), num(r["error_rms_mm"])) for r in mine]
            slope_text = None
            if xkey == "setting" and len(pts) >= 2:
                # The order shows at the smallest steps; near the stability limit the
                # error is transient growth, not truncation.
                small = sorted(pts)[:3]
                slope = loglog_slope([p[0] for p in small], [p[1] for p in small])
                if slope is not None:
                    slope_text = "slope %.2f" % slope
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], style, marker=marker,
                        color=color, label=label, ms=5)
                if slope_text:
                    x, y = min(pts)
                    ax.annotate(slope_text, (x, y), textcoords="offset points", xytext=(-6, -14),
                                fontsize=8, color=color, ha="right")
                if adaptive == "1":  # name the loosest and the tightest tolerance
                    for r, (x, y) in [(mine[0], pts[0]), (mine[-1], pts[-1])]:
                        ax.annotate("%.0e" % num(r["setting"]), (x, y), textcoords="offset points",
                                    xytext=(4, 4), fontsize=7, color=color)
            failed = [num(r[xkey]) for r in rows
                      if r["method"] == method and r["adaptive"] == adaptive
                      and r["status"] == "diverged" and num(r[xkey]) > 0]
            if failed:
                key = (ax, "diverged")
                ax.plot(failed, [fail_y] * len(failed), linestyle="none", marker="x", ms=9,
                        mew=2, color=color,
                        label=None if key in failed_labelled
                        else "x on the top edge: diverged (no error; cost until it failed)")
                failed_labelled.add(key)
        ax.axhline(target, color="k", lw=0.8, ls=":")
        ax.text(0.01, target, " %g mm" % target,
                transform=ax.get_yaxis_transform(), va="bottom", fontsize=8)
        if finite(ref.get("change_rms_mm")) and ref.get("change_rms_mm", 0) > 0:
            ax.axhline(ref["change_rms_mm"], color="gray", lw=0.8, ls="-.")
            ax.text(0.01, ref["change_rms_mm"], " reference refinement change",
                    transform=ax.get_yaxis_transform(), va="bottom", fontsize=8, color="gray")
        if xkey == "setting":
            frame = 1.0 / summary["work_precision"]["fps"] if wp.get("fps") else None
            if frame:
                ax.axvline(frame, color="gray", lw=0.8, ls="--")
                ax.text(frame, 0.02, "frame interval ", transform=ax.get_xaxis_transform(),
                        ha="right", fontsize=8, color="gray")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(bottom, top * 3)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("position error, mm (RMS over nodes and frames)")
        ax.grid(True, which="both", alpha=0.25)
    axes[0].set_title("error against cost (wall time)")
    axes[1].set_title("error against cost (force evaluations)")
    axes[2].set_title("fixed steps: error against step (slopes: 3 smallest h)")
    skipped = sorted({"%s %s" % (r["method"], "adaptive" if r["adaptive"] == "1" else "fixed")
                      for r in rows if r["status"] not in ("ok", "diverged")})
    title = "Work-precision: %s" % (summary or {}).get("scene", "")
    if wp:
        title += " (%d nodes, %.3g s simulated, reference RK4 h = %.3g ms)" % (
            summary.get("nodes", 0), wp.get("duration_s", 0), 1e3 * ref.get("dt_s", 0))
        head = (wp.get("at_equal_error") or [{}])[0]
        if head.get("best_implicit_time_over_bullet") is not None:
            title += "\nat %g mm: best implicit (%s) / Bullet skin = %.3g wall, %.3g CPU" % (
                head.get("target_rms_mm", 0.1), head.get("best_implicit_method"),
                head["best_implicit_time_over_bullet"], head["best_implicit_cpu_time_over_bullet"])
    fig.suptitle(title, fontsize=11)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.03),
               ncol=min(len(labels), 5), fontsize=8,
               frameon=False)
    if skipped:
        fig.text(0.01, 0.005, "not run (budget or unavailable, see work_precision.csv): "
                 + ", ".join(skipped), fontsize=8, color="gray")
    fig.tight_layout(rect=(0, 0.11, 1, 0.95))
    fig.savefig(out, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------------------
def plot_stability(plt, rows, summary, out):
    st = (summary or {}).get("stability", {})
    limits = st.get("limits", {})
    methods = sorted({r["method"] for r in rows}, key=method_key)
    fig, ax = plt.subplots(figsize=(12, 2.4 + 1.3 * len(methods)))
    labelled = set()  # each legend entry once, wherever it first appears
    for i, m in enumerate(methods):
        y = len(methods) - 1 - i
        mine = [r for r in rows if r["method"] == m]
        for status, marker, color, label in [("stable", "o", "tab:green", "stable"),
                                             ("failed", "x", "tab:red", "failed"),
                                             ("skipped_budget", "s", "lightgray", "skipped")]:
            xs = [num(r["dt_s"]) for r in mine if r["status"] == status]
            if xs:
                ax.plot(xs, [y] * len(xs), linestyle="none", marker=marker, color=color, ms=8,
                        mew=2, label=label if i == 0 or status == "skipped_budget" else None)
        lim = limits.get(m, {})
        if lim.get("no_failure_up_to_s"):
            v = lim["no_failure_up_to_s"]
            ax.annotate("no failure up to %.3g ms (%.3g frame intervals)" % (
                1e3 * v, lim.get("no_failure_up_to_frame_intervals", 0)),
                (v, y), textcoords="offset points", xytext=(-8, 10), ha="right", fontsize=8,
                color="tab:green")
        marks = [("theory_undamped_step_s", "k", "-", "theory, undamped fastest mode"),
                 ("theory_damped_step_s", "tab:purple", "--", "theory with damping (extremal modes; Euler: a sufficient bound)"),
                 ("measured_failure_step_s", "tab:red", ":", "measured failure step")]
        for key, color, ls, label in marks:
            v = lim.get(key)
            if v:
                ax.plot([v, v], [y - 0.35, y + 0.35], color=color, ls=ls, lw=2,
                        label=None if label in labelled else label)
                labelled.add(label)
                if key == "measured_failure_step_s":
                    ax.text(v, y + 0.38, " %.3g ms" % (1e3 * v), color=color, fontsize=8,
                            va="bottom")
    frame = st.get("frame_interval_s")
    if frame:
        ax.axvline(frame, color="tab:blue", lw=1.2, ls="-.", label="frame interval 1/fps")
        ax.text(frame, len(methods) - 0.35, " frame interval\n %.3g ms" % (1e3 * frame),
                color="tab:blue", fontsize=8, va="top")
    ax.set_yticks(range(len(methods)))
    ax.set_yticklabels(list(reversed(methods)))
    ax.set_ylim(-0.7, len(methods) - 0.2)
    ax.set_xscale("log")
    ax.set_xlabel("fixed step h, s")
    ax.grid(True, axis="x", which="both", alpha=0.25)
    handles, labels = ax.get_legend_handles_labels()
    seen = {}
    for h, l in zip(handles, labels):
        seen.setdefault(l, h)
    ax.legend(seen.values(), seen.keys(), fontsize=8, loc="upper center",
              bbox_to_anchor=(0.5, -0.16), ncol=3, frameon=False)
    omega = (summary or {}).get("spectrum", {}).get("omega_max_rad_s")
    title = "Stability: fixed time %.3g s, failed = diverged or growth beyond x%g" % (
        st.get("duration_s", 0), st.get("growth_factor", 0))
    if omega:
        title += "; omega_max = %.5g rad/s, RK4 theory 2*sqrt(2)/omega_max = %.4g ms" % (
            omega, 1e3 * 2 * math.sqrt(2) / omega)
        sec = ax.secondary_xaxis("top", functions=(lambda h: h * omega, lambda y: y / omega))
        sec.set_xlabel("h * omega_max")
        from matplotlib.ticker import FuncFormatter, LogLocator
        sec.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        sec.xaxis.set_major_formatter(FuncFormatter(lambda v, _: "%g" % v))
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------------------
def plot_scaling(plt, rows, summary, out):
    fig, ax = plt.subplots(figsize=(8, 5.5))
    sc = (summary or {}).get("scaling", {})
    for basis, color, label in [("common", "tab:blue", "RK4, common step h = %.3g ms" % (
                                    1e3 * sc.get("common_dt_s", 0))),
                                ("own", "tab:orange", "RK4, each mesh at its own stable step")]:
        pts = sorted((num(r["nodes"]), num(r["skin_wall_s_per_sim_s"]), num(r["wall_s_per_sim_s"]),
                      r["mesh"]) for r in rows if r["step_basis"] == basis and r["status"] == "ok"
                     and r.get("method", "rk4") == "rk4")
        if not pts:
            continue
        slope = loglog_slope([p[0] for p in pts], [p[1] for p in pts])
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "-o", color=color,
                label="%s: skin, exponent %.2f" % (label, slope if slope is not None else 0))
        ax.plot([p[0] for p in pts], [p[2] for p in pts], ":", marker=".", color=color,
                label="%s: total incl. jaw rig" % basis)
        for n, c, _, mesh in pts:
            ax.annotate(mesh, (n, c), textcoords="offset points", xytext=(5, -12), fontsize=8)
    for method, fit in sorted(sc.get("implicit", {}).items()):
        pts = sorted((num(r["nodes"]), num(r["skin_wall_s_per_sim_s"]), num(r["wall_s_per_sim_s"]))
                     for r in rows if r["step_basis"] == "implicit_common"
                     and r.get("method") == method and r["status"] == "ok")
        if not pts:
            continue
        color = COLORS.get(method, "gray")
        exp = fit.get("exponent_common_step")
        c2f = fit.get("exponent_coarse_to_fine")
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "-s", color=color,
                label="%s at h = %.3g ms: skin, exponent %s (coarse to fine %s)" % (
                    method, 1e3 * fit.get("dt_s", 0), "n/a" if exp is None else "%.2f" % exp,
                    "n/a" if c2f is None else "%.2f" % c2f))
        ax.plot([p[0] for p in pts], [p[2] for p in pts], ":", marker=".", color=color,
                label="%s: total incl. jaw rig" % method)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("skin nodes")
    ax.set_ylabel("wall time per simulated second, s")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=8)
    ax.set_title("Scaling on the face meshes (cost ~ nodes^exponent)\nRK4, and the implicit "
                 "method at one common step", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.stderr.write("usage: plot_study.py DIR\n")
        return 2
    d = sys.argv[1]
    plt = need_matplotlib()
    summary = None
    if os.path.exists(os.path.join(d, "study_summary.json")):
        with open(os.path.join(d, "study_summary.json")) as f:
            summary = json.load(f)
    made = []
    for name, fn in [("work_precision", plot_work_precision), ("stability", plot_stability),
                     ("scaling", plot_scaling)]:
        rows = read_csv(os.path.join(d, name + ".csv"))
        if rows:
            fn(plt, rows, summary, os.path.join(d, name + ".png"))
            made.append(name + ".png")
    print("plot_study.py: wrote %s in %s" % (", ".join(made) if made else "nothing", d))
    return 0


if __name__ == "__main__":
    sys.exit(main())
