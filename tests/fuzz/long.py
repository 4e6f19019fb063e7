#!/usr/bin/env python3
"""`make fuzz-long`: every fuzz target for --runs inputs (10^7), seeded from build/fuzz/seeds, then
the scene decoder's coverage (llvm-cov over fuzz_frames' corpus). A crash, a leak or a timeout
fails the run. Writes the figures to --results (tests/fuzz/long_results.tsv, committed; docs/safety.md's
fuzzing section is generated from it by tests/guards/safety_sections.py). --jobs (FUZZ_JOBS) libFuzzer
processes run at a time; once every target has started, a slot that comes free goes to the slowest
target still running (run_all), so a slow target does not run alone on a busy machine while a slot
idles. --deadline HH:MM (UTC)
stops every target still running then (libFuzzer's -max_total_time): its row says how far it got.
The machine's load average is sampled through the run and written to the header; each row has
the CPU seconds its processes used, so inputs per CPU second can be told from a busy machine's
inputs per second."""
import argparse
import datetime
import os
import re
import signal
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


class Target:
    """One target's libFuzzer processes over one corpus (build/fuzz/corpus/<name>): the inputs run
    are the sum of its processes' (each stops at its own -runs), the coverage the best process's."""

    def __init__(self, binary, build, runs, workers, deadline):
        self.binary, self.build, self.runs, self.workers, self.deadline = binary, build, runs, workers, deadline
        self.name = os.path.basename(binary)
        self.corpus = os.path.join(build, "corpus", self.name)
        self.seeds = os.path.join(build, "seeds", self.name)
        os.makedirs(self.corpus, exist_ok=True)
        os.makedirs(self.seeds, exist_ok=True)
        self.max_len = MAX_LEN.get(self.name, 4096)
        self.procs = []  # {"p": Popen, "out": file, "log": path, "rc": exit code or None, "ours": we interrupted it}
        self.cpu, self.t0, self.t1, self.most = 0.0, None, None, 0

    def start(self, n, runs_each):
        """n more processes of runs_each inputs; False when the deadline leaves no time."""
        left = None if self.deadline is None else int(self.deadline - time.time())
        if left is not None and left < 10:
            return False
        args = [self.binary, f"-runs={runs_each}", f"-max_len={self.max_len}", "-print_final_stats=1"]
        if left is not None:
            args.append(f"-max_total_time={left}")
        for _ in range(n):
            k = len(self.procs)
            log = os.path.join(self.build, f"{self.name}.long{'' if k == 0 else f'.{k}'}.log")
            out = open(log, "w")
            p = subprocess.Popen(args + [self.corpus, self.seeds], stdout=out, stderr=subprocess.STDOUT, cwd=self.build)
            self.procs.append({"p": p, "out": out, "log": log, "rc": None, "ours": False})
        self.t0, self.t1 = self.t0 or time.monotonic(), None
        self.most = max(self.most, len(self.running()))
        return True

    def running(self):
        return [q for q in self.procs if q["rc"] is None]

    def reap(self, block=False):
        for q in self.running():
            pid, status, usage = os.wait4(q["p"].pid, 0 if block else os.WNOHANG)
            if pid:
                q["rc"] = q["p"].returncode = os.waitstatus_to_exitcode(status)
                self.cpu += usage.ru_utime + usage.ru_stime
                q["out"].close()
        if not self.running() and self.t1 is None:
            self.t1 = time.monotonic()

    def executed(self):
        """Inputs run by the processes that ended (their final stats)."""
        total = 0
        for q in self.procs:
            if q["rc"] is not None:
                stats = dict(re.findall(r"^stat::(\w+):\s+(\d+)", open(q["log"], errors="replace").read(), re.M))
                total += int(stats.get("number_of_executed_units", "0"))
        return total

    def spread(self, n):
        """An idle job slot: the running processes are interrupted (their final stats count what they
        ran; the corpus stays) and n processes share what is left, so no slot idles while a slow
        target runs on."""
        for q in self.running():
            q["ours"] = True
            q["p"].send_signal(signal.SIGINT)
        self.reap(block=True)
        left = self.runs - self.executed()
        if left > 0:
            self.start(n, -(-left // n))

    def row(self):
        total, cov, ft = self.executed(), 0, 0
        for q in self.procs:
            last = re.findall(r"^#(\d+)\s+\w+\s+cov: (\d+) ft: (\d+) corp:", open(q["log"], errors="replace").read(), re.M)
            if last:
                cov, ft = max(cov, int(last[-1][1])), max(ft, int(last[-1][2]))
        secs = (self.t1 or time.monotonic()) - (self.t0 or time.monotonic())
        # 72: libFuzzer's exit code when interrupted (SIGINT), after its final stats: stopped, no crash
        # (unless this script interrupted it to share the rest between more processes).
        stopped = any(q["rc"] == 72 and not q["ours"] for q in self.procs)
        bad = [f"exit {q['rc']}, {q['log']}" for q in self.procs if q["rc"] not in (0, 72)]
        if not self.procs:
            result = "not run (deadline)"
        else:
            result = ("FAILED (" + "; ".join(bad) + ")") if bad else "stopped, no crash" if stopped else \
                "stopped at the deadline, no crash" if total < self.runs else "ok"  # -max_total_time ended it
        return {"target": self.name, "runs": str(total), "cov": str(cov), "ft": str(ft),
                "corpus": str(len(os.listdir(self.corpus))), "exec_per_s": f"{total / max(secs, 1e-9):.0f}",
                "seconds": f"{secs:.0f}", "workers": str(self.most), "cpu_s": f"{self.cpu:.1f}",
                "max_len": str(self.max_len), "result": result}


def t_deadline_near(active):
    """Less than a minute to the deadline: not worth restarting a target's processes."""
    return any(t.deadline is not None and t.deadline - time.time() < 60 for t in active)


def run_all(targets, jobs):
    """At most `jobs` processes at a time: the targets in order, each with its --workers; once none
    is waiting, a slot that comes free goes to the running target with the most inputs left (one
    with less than a twentieth of its inputs left finishes as it is)."""
    waiting, active = list(targets), []
    while waiting or active:
        for t in active:
            t.reap()
        active = [t for t in active if t.running()]
        free = jobs - sum(len(t.running()) for t in active)
        while free > 0 and waiting:
            t = waiting.pop(0)
            if t.start(t.workers, -(-t.runs // t.workers)):
                active.append(t)
                free -= t.workers
        soon = t_deadline_near(active)
        if free > 0 and not waiting and active and not soon:
            # Progress from the logs' last "#N" lines (a lower bound: libFuzzer prints on new
            # coverage and at powers of two).
            def left(t):
                done = t.executed()
                for q in t.running():
                    marks = re.findall(r"^#(\d+)\s", open(q["log"], errors="replace").read()[-65536:], re.M)
                    done += int(marks[-1]) if marks else 0
                return t.runs - done
            t = max(active, key=left)
            if left(t) > t.runs // 20 and all(q["rc"] in (None, 0) for q in t.procs):
                t.spread(len(t.running()) + free)
        time.sleep(2)
    return [t.row() for t in targets]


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
    ap.add_argument("--jobs", type=int, default=int(os.environ.get("FUZZ_JOBS", "2")),
                    help="libFuzzer processes at a time")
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
    workers = dict(kv.split("=") for kv in a.workers.split(",") if kv)
    rows = run_all([Target(os.path.abspath(b), build, a.runs, int(workers.get(os.path.basename(b), 1)), deadline)
                    for b in a.binaries], a.jobs)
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
