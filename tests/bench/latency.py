"""make latency: the image's wake latency against cyclictest's (Debian rt-tests), back to back on
the same clock settings (1 ms absolute clock_nanosleep on CLOCK_MONOTONIC, SCHED_FIFO at the same
priority, mlockall, the same CPU if given), and their ratio: mean, p99, max, missed ticks.

    latency.py --image IMAGE [--seconds S] [--priority P] [--cpu N]

Both distributions are 1 us histograms; p99 is the upper edge of the bin holding the 99th
percentile (the image's own "p99 <" rule, applied to both). A missed tick is, for the image, a
slot the executive skipped; for cyclictest, the slots a wake L us late would have skipped (L // 1000).
Without real-time privileges both run as ordinary processes (said clearly; the figures then say
nothing about the rig). Speed is compared in the same run only, never against a fixed number.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

PERIOD_US = 1000
HIST_US = 20000  # cyclictest's histogram range; later wakes are counted as overflows


def rt_allowed(prio):
    """(True, "") when SCHED_FIFO at prio and mlockall are allowed here, else (False, why)."""
    probe = ("import ctypes, os\n"
             f"os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param({prio}))\n"
             "libc = ctypes.CDLL(None, use_errno=True)\n"
             "if libc.mlockall(3) != 0: raise OSError(ctypes.get_errno(), os.strerror(ctypes.get_errno()) + ' (mlockall)')\n")
    p = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    if p.returncode == 0:
        return True, ""
    last = (p.stderr.strip().splitlines() or ["refused"])[-1]
    return False, last


def quantile_us(hist, count, q):
    """Upper edge of the 1 us bin holding quantile q; hist maps bin -> samples (overflow at HIST_US)."""
    want, acc = q * count, 0
    for b in sorted(hist):
        acc += hist[b]
        if acc >= want:
            return b + 1
    return max(hist) + 1 if hist else 0


def run_cyclictest(seconds, prio, cpu, rt, tmp):
    out = os.path.join(tmp, "cyclictest.json")
    cmd = ["cyclictest", "--interval", str(PERIOD_US), "--loops", str(int(seconds * 1e6 / PERIOD_US)),
           "--quiet", "--histogram", str(HIST_US), "--json", out]
    cmd += ["--mlockall", "--priority", str(prio)] if rt else ["--policy", "other"]
    if cpu is not None:
        cmd += ["--affinity", str(cpu)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0 or not os.path.exists(out):
        if not rt:  # cyclictest insists on changing the policy even for SCHED_OTHER
            print(f"latency: cyclictest does not run without real-time privileges ({p.stderr.strip().splitlines()[0]}):"
                  " the image's figures alone, no ratio")
            return None
        sys.exit(f"latency: cyclictest failed (exit {p.returncode}): {p.stderr.strip()}")
    with open(out) as f:
        t = json.load(f)["thread"]["0"]
    hist = {int(b): n for b, n in t["histogram"].items()}
    count = int(t["cycles"])
    over = count - sum(hist.values())  # wakes beyond the histogram's range
    if over > 0:
        hist[HIST_US] = hist.get(HIST_US, 0) + over
    missed = sum(n * (b // PERIOD_US) for b, n in hist.items())  # the slots a tick loop would skip
    return {"count": count, "mean_us": float(t["avg"]), "p99_us": quantile_us(hist, count, 0.99),
            "max_us": float(t["max"]), "missed": missed}


def run_image(image, seconds, prio, cpu, rt, tmp):
    out = os.path.join(tmp, "image.json")
    cmd = [image, "--duration", str(seconds), "--stats-json", out, "--rt-priority", str(prio)]
    if not rt:
        cmd += ["--allow-non-rt", "--no-mlock"]
    if cpu is not None:
        cmd += ["--cpu", str(cpu)]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp)
    if p.returncode != 0 or not os.path.exists(out):
        sys.exit(f"latency: the image failed (exit {p.returncode}): {p.stderr.strip()}")
    with open(out) as f:
        d = json.load(f)
    w = d["wake_latency"]
    hist = {(PERIOD_US if b == "overflow" else int(b)): n for b, n in w["hist_us"].items()}
    return {"count": int(w["count"]), "mean_us": float(w["mean_us"]), "p99_us": quantile_us(hist, int(w["count"]), 0.99),
            "max_us": float(w["max_us"]), "missed": int(d["missed_ticks"])}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--image", required=True)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--priority", type=int, default=80)
    ap.add_argument("--cpu", type=int)
    a = ap.parse_args()
    if not shutil.which("cyclictest"):
        sys.exit("latency: cyclictest not found (Debian package rt-tests: make deps installs it)")
    rt, why = rt_allowed(a.priority)
    if rt:
        print(f"latency: SCHED_FIFO {a.priority}, mlockall, 1 ms absolute sleeps, {a.seconds:g} s each"
              + (f", CPU {a.cpu}" if a.cpu is not None else ""))
    else:
        print(f"latency: NO real-time privileges here ({why}).\n"
              "  Both run as ordinary processes (SCHED_OTHER, no mlockall): the figures compare the two\n"
              "  on this machine's scheduler but say nothing about the rig. For real figures run as root,\n"
              "  or with CAP_SYS_NICE and an unlimited memlock (boards/isu_haptic/99-exohaptics.conf).")
    with open("/proc/loadavg") as f:
        print("latency: load average before:", " ".join(f.read().split()[:3]))
    tmp = tempfile.mkdtemp(prefix="exo-latency.")
    try:
        ct = run_cyclictest(a.seconds, a.priority, a.cpu, rt, tmp)
        im = run_image(os.path.abspath(a.image), a.seconds, a.priority, a.cpu, rt, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{'wake latency':<14}{'samples':>9}{'mean us':>10}{'p99 us':>9}{'max us':>10}{'missed':>8}")
    for name, r in (("cyclictest", ct), ("image", im)):
        if r:
            print(f"{name:<14}{r['count']:>9}{r['mean_us']:>10.1f}{r['p99_us']:>9}{r['max_us']:>10.1f}{r['missed']:>8}")
    if not ct:
        return
    ratio = lambda k: f"{im[k] / ct[k]:.2f}x" if ct[k] else ("1.00x" if not im[k] else "inf")
    print(f"{'image/cyclic':<14}{'':>9}{ratio('mean_us'):>10}{ratio('p99_us'):>9}{ratio('max_us'):>10}{ratio('missed'):>8}")
    if ct["p99_us"] and im["p99_us"] > 1.2 * ct["p99_us"]:
        print("latency: the image's p99 is above 1.2x cyclictest's (docs/architecture.md says what costs it)")


if __name__ == "__main__":
    main()
