"""The end of make bench: the tick's compute per task next to its budget (the image in lockstep on
a scenario that renders and moves the arm; task times are on the real clock even in lockstep), and
the PUMA torque models side by side as ratios of the abbreviated closed form, all in this run.

    summary.py --image IMAGE --bench-puma BENCH_PUMA [--scenario FILE] [--seconds S]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile


def tasks(image, scenario, seconds):
    with tempfile.TemporaryDirectory(prefix="exo-bench.") as tmp:
        out = os.path.join(tmp, "stats.json")
        p = subprocess.run([image, "--lockstep", "--duration", str(seconds), "--scenario", os.path.abspath(scenario),
                            "--stats-json", out], capture_output=True, text=True, cwd=tmp)
        if p.returncode != 0 or not os.path.exists(out):
            sys.exit(f"bench: the image failed (exit {p.returncode}): {p.stderr.strip()}")
        with open(out) as f:
            d = json.load(f)
    print(f"== tick compute per task ({os.path.basename(scenario)}, {seconds:g} s in lockstep)")
    print(f"{'task':<16}{'runs':>7}{'mean us':>9}{'p99 us':>8}{'max us':>9}{'budget':>8}{'mean/budget':>12}{'over':>6}")
    for t in d["tasks"]:
        share = t["mean_us"] / t["budget_us"] if t["budget_us"] else 0.0
        print(f"{t['name']:<16}{t['count']:>7}{t['mean_us']:>9.2f}{t['p99_us']:>8}{t['max_us']:>9.1f}{t['budget_us']:>8}"
              f"{share:>11.0%} {t['over_budget']:>6}")
    mean_tick = sum(t["mean_us"] * t["count"] for t in d["tasks"]) / max(1, d["ticks_run"])
    print(f"mean tick compute {mean_tick:.1f} us of the {d['period_ns'] / 1000:.0f} us period")


def torque_models(bench_puma):
    names = ["BM_PumaAbbrevTorqueDouble", "BM_PumaAbbrevTorqueQ16", "BM_PumaRneFull", "BM_PumaKdlRne"]
    p = subprocess.run([bench_puma, "--benchmark_filter=^(" + "|".join(names) + ")$", "--benchmark_format=json",
                        "--benchmark_min_time=0.2"], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"bench: {bench_puma} failed: {p.stderr.strip()}")
    ns = {b["name"]: b["cpu_time"] * {"ns": 1, "us": 1e3, "ms": 1e6}[b["time_unit"]] for b in json.loads(p.stdout)["benchmarks"]}
    base = ns[names[0]]
    print("== PUMA torque, same 64 states (ratio to the abbreviated closed form in double)")
    for n, label in zip(names, ["abbreviated (double)", "abbreviated (q16_16)", "full RNE (Eigen)", "KDL ChainIdSolver_RNE"]):
        print(f"{label:<24}{ns[n]:>10.1f} ns{ns[n] / base:>8.2f}x")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--image", required=True)
    ap.add_argument("--bench-puma", required=True)
    ap.add_argument("--scenario", default="scenarios/puma_wall.toml")
    ap.add_argument("--seconds", type=float, default=5.0)
    a = ap.parse_args()
    tasks(os.path.abspath(a.image), a.scenario, a.seconds)
    torque_models(a.bench_puma)


if __name__ == "__main__":
    main()
