#!/usr/bin/env python3
"""`make fuzz-long`: every fuzz target for --runs inputs (10^7), seeded from build/fuzz/seeds, then
the scene decoder's coverage (llvm-cov over fuzz_frames' corpus). A crash, a leak or a timeout
fails the run. Writes the figures to --results (tests/fuzz/long_results.tsv, committed; docs/safety.md's
fuzzing section is generated from it by tests/guards/safety_sections.py). --deadline HH:MM (UTC)
stops every target still running then (libFuzzer's -max_total_time): its row says how far it got.
The machine's load average is sampled through the run and written to the header; each row has
the CPU seconds its processes used, so inputs per CPU second can be told from a busy machine's
inputs per second."""
import argparse
import concurrent.futures
import datetime
import os
import re
import subprocess
import sys
import threading
import time

# Each target's longest input (-max_len), rather than libFuzzer's default of the longest seed or
# 4096 bytes, so that a run's inputs do not depend on the seeds and grow no longer than what the
# code under test can take whole:
#   fuzz_frames: one CAN frame (11 bytes) or a scene blob; the largest blob is kSceneMaxBytes
#     (1262), and a little beyond it reaches the decoder's length refusal.
#   fuzz_sdo: 9 bytes per request; 113 requests hold every segmented transfer into its 64-byte
#     buffer several times over (the seeds read the whole table in 45).
#   fuzz_slcan, fuzz_link_rx: a host's byte stream; the seeds' sessions (scene uploads, every
#     object read) are at most 1020 bytes; 4096 holds the upload of a 1200-byte scene blob (seven
#     bytes in each 22-byte SDO segment line), nearly the largest.
#   fuzz_scene_toml: a scene file; the seeds are at most 722 bytes (the parser refuses none by
#     size below 64 KiB, text_file.hpp).
MAX_LEN = {"fuzz_frames": 1280, "fuzz_sdo": 1024, "fuzz_slcan": 4096, "fuzz_link_rx": 4096,
           "fuzz_scene_toml": 4096}

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def run_target(binary, build, runs, workers, deadline):
    """runs inputs in all: `workers` libFuzzer processes of runs/workers each over one corpus (a
    slow target on a shared machine: the inputs are the sum, the coverage the best worker's)."""
    name = os.path.basename(binary)
    corpus = os.path.join(build, "corpus", name)
    seeds = os.path.join(build, "seeds", name)
    os.makedirs(corpus, exist_ok=True)
    os.makedirs(seeds, exist_ok=True)
    each = -(-runs // workers)
    logs = [os.path.join(build, f"{name}.long{'' if workers == 1 else f'.{w}'}.log") for w in range(workers)]
    max_len = MAX_LEN.get(name, 4096)
    row = {"target": name, "runs": "0", "cov": "0", "ft": "0", "corpus": str(len(os.listdir(corpus))),
           "exec_per_s": "0", "seconds": "0", "workers": str(workers), "cpu_s": "0", "max_len": str(max_len)}
    left = None if deadline is None else int(deadline - time.time())
    if left is not None and left < 10:
        return dict(row, result="not run (deadline)")
    args = [binary, f"-runs={each}", f"-max_len={max_len}", "-print_final_stats=1"]
    if left is not None:
        args.append(f"-max_total_time={left}")
    t0 = time.monotonic()
    procs = []
    for log in logs:
        out = open(log, "w")
        procs.append((subprocess.Popen(args + [corpus, seeds], stdout=out, stderr=subprocess.STDOUT, cwd=build), out))
    rcs, cpu = [], 0.0
    for p, out in procs:
        _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        rcs.append(p.returncode)
        cpu += usage.ru_utime + usage.ru_stime
        out.close()
    secs = time.monotonic() - t0
    total, cov, ft = 0, 0, 0
    for log in logs:
        text = open(log, errors="replace").read()
        stats = dict(re.findall(r"^stat::(\w+):\s+(\d+)", text, re.M))
        total += int(stats.get("number_of_executed_units", "0"))
        last = re.findall(r"^#(\d+)\s+\w+\s+cov: (\d+) ft: (\d+) corp:", text, re.M)
        if last:
            cov, ft = max(cov, int(last[-1][1])), max(ft, int(last[-1][2]))
    # 72: libFuzzer's exit code when interrupted (SIGINT), after its final stats: stopped, no crash.
    stopped = any(rc == 72 for rc in rcs)
    bad = [f"exit {rc}, {log}" for rc, log in zip(rcs, logs) if rc not in (0, 72)]
    short = total < runs  # -max_total_time ended it before its inputs
    return dict(row, runs=str(total), cov=str(cov), ft=str(ft), corpus=str(len(os.listdir(corpus))),
                exec_per_s=f"{total / max(secs, 1e-9):.0f}", seconds=f"{secs:.0f}", cpu_s=f"{cpu:.1f}",
                result=("FAILED (" + "; ".join(bad) + ")") if bad else
                "stopped, no crash" if stopped else "stopped at the deadline, no crash" if short else "ok")


class LoadSampler:
    """The 1-minute load average every `period` seconds while the targets run."""

    def __init__(self, period=30.0):
        self.samples, self._stop, self._period = [os.getloadavg()[0]], threading.Event(), period
        self._t = threading.Thread(target=self._run, daemon=True)
        self._t.start()

    def _run(self):
        while not self._stop.wait(self._period):
            self.samples.append(os.getloadavg()[0])

    def stop(self):
        self._stop.set()
        self._t.join()
        s = self.samples
        return f"load average (1 min, {os.cpu_count()} CPUs) {min(s):.1f}-{max(s):.1f}, mean {sum(s) / len(s):.1f}"


def scene_decoder_coverage(build):
    """Line, region and function coverage of firmware/link/scene_codec.cpp over fuzz_frames' corpus."""
    cov_bin = os.path.join(build, "cov", "fuzz_frames")
    raw = os.path.join(build, "cov", "frames.profraw")
    data = os.path.join(build, "cov", "frames.profdata")
    env = dict(os.environ, LLVM_PROFILE_FILE=raw)
    subprocess.check_call([cov_bin, "-runs=0", os.path.join(build, "corpus", "fuzz_frames"),
                           os.path.join(build, "seeds", "fuzz_frames")], env=env,
                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=build)
    subprocess.check_call(["llvm-profdata", "merge", "-sparse", raw, "-o", data])
    rep = subprocess.check_output(["llvm-cov", "report", cov_bin, f"-instr-profile={data}",
                                   os.path.join(ROOT, "firmware/link/scene_codec.cpp")], text=True)
    total = [l for l in rep.splitlines() if l.startswith("TOTAL")][0].split()
    # TOTAL regions missed cover% functions missed cover% lines missed cover% [branches ...]
    regions, rmiss, _, funcs, fmiss, _, lines, lmiss = total[1:9]
    pct = lambda n, m: f"{int(n) - int(m)}/{n} ({100.0 * (int(n) - int(m)) / int(n):.1f} %)"
    return {"file": "firmware/link/scene_codec.cpp", "lines": pct(lines, lmiss), "regions": pct(regions, rmiss),
            "functions": pct(funcs, fmiss)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--runs", type=int, default=10_000_000)
    ap.add_argument("--results", required=True)
    ap.add_argument("--jobs", type=int, default=int(os.environ.get("FUZZ_JOBS", "2")))
    ap.add_argument("--workers", default="", help="NAME=N,...: N processes for a slow target")
    ap.add_argument("--deadline", default=os.environ.get("FUZZ_DEADLINE", ""),
                    help="HH:MM UTC: stop every target still running then")
    ap.add_argument("binaries", nargs="+")
    a = ap.parse_args()
    build = os.path.abspath(a.build)
    deadline = None
    if a.deadline:
        now = datetime.datetime.now(datetime.timezone.utc)
        hh, mm = (int(x) for x in a.deadline.split(":"))
        at = now.replace(hour=hh, minute=mm, second=0, microsecond=0)
        deadline = (at if at > now else at + datetime.timedelta(days=1)).timestamp()
    # The commit the binaries were built from: taken before the run, which may outlast a checkout's HEAD.
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip() or "?"
    load = LoadSampler()
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        workers = dict(kv.split("=") for kv in a.workers.split(",") if kv)
        rows = list(ex.map(lambda b: run_target(os.path.abspath(b), build, a.runs,
                                                int(workers.get(os.path.basename(b), 1)), deadline), a.binaries))
    load_text = load.stop()
    for r in rows:
        print(f"fuzz-long: {r['target']}: {r['runs']} runs, cov {r['cov']} ft {r['ft']}, {r['seconds']} s "
              f"({r['cpu_s']} s of CPU): {r['result']}")
    cov = scene_decoder_coverage(build)
    print(f"fuzz-long: {cov['file']}: lines {cov['lines']}, regions {cov['regions']}, functions {cov['functions']}")
    failed = [r for r in rows if r["result"] != "ok" or int(r["runs"]) < a.runs]
    with open(a.results, "w") as out:
        out.write(f"# make fuzz-long at {commit}: {a.runs} inputs per target, {a.jobs} at a time at nice {os.nice(0)}, "
                  f"{load_text} (written by tests/fuzz/long.py)\n")
        keys = ("target", "runs", "cov", "ft", "corpus", "exec_per_s", "seconds", "workers", "cpu_s", "max_len",
                "result")
        out.write("\t".join(keys) + "\n")
        for r in rows:
            out.write("\t".join(r[k] for k in keys) + "\n")
        out.write(f"coverage\t{cov['file']}\tlines {cov['lines']}\tregions {cov['regions']}\tfunctions {cov['functions']}\n")
    if failed:
        print("fuzz-long: FAILED: " + ", ".join(r["target"] for r in failed))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
