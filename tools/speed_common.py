"""What the speed tools (chew_realtime, chew_scaling, rest_speedup) share."""

import json
import os
import subprocess


def machine_line():
    """'Machine: <cpu model>, <n> cores, load average [...]': timings on a shared VM move
    with the load, so every table says what it ran under."""
    model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo")
                  if l.startswith("model name")), "")
    return (f"Machine: {model}, {os.cpu_count()} cores, load average "
            f"{open('/proc/loadavg').read().split()[:3]}")


def run_cpu(jawsim, scene, out, extra=()):
    """`jawsim run SCENE --out OUT --no-render EXTRA...`, output discarded; exits with a
    message if jawsim fails. Returns (CPU seconds, user + system, children included;
    summary.json)."""
    cmd = [jawsim, "run", scene, "--out", out, "--no-render", *extra]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(cmd)} failed with exit {os.waitstatus_to_exitcode(status)}")
    return usage.ru_utime + usage.ru_stime, json.load(open(os.path.join(out, "summary.json")))
