"""What the speed tools (chew_realtime, chew_scaling, rest_speedup) share."""

import os


def machine_line():
    """'Machine: <cpu model>, <n> cores, load average [...]': timings on a shared VM move
    with the load, so every table says what it ran under."""
    model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo")
                  if l.startswith("model name")), "")
    return (f"Machine: {model}, {os.cpu_count()} cores, load average "
            f"{open('/proc/loadavg').read().split()[:3]}")
