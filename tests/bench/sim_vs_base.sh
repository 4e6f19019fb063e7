#!/usr/bin/env bash
# BM_Sim10sImageLockstep (tests/bench/bench_sim.cpp) at a base commit and in this tree, measured
# in the same run on the same machine (issue 15: the sim's speed as a ratio, never an absolute
# figure). The base is built in a temporary git worktree under the build directory (removed
# afterwards); each binary runs from its own tree's root, with its own scenario. The runs
# alternate (base, this, base, this, ...) so that a change of the machine's load hits both.
# Each binary is copied --copies times (default 3) and every copy measured: byte-identical copies
# of one binary keep CPU times up to 5 % apart, each copy the same across rounds (where the
# kernel places its pages: the hot code spans more 4 KiB pages than the instruction TLB holds), so
# one copy of each would give the ratio a layout's luck. A side's figure is the mean over its
# copies of each copy's median over the rounds.
# Prints each run's real-time factor by wall and by CPU time, the figures and their ratios, and
# (when valgrind is installed) the instructions of one 10 s run of each under callgrind and
# their ratio: a figure the machine's load does not move.
#   tests/bench/sim_vs_base.sh [--base COMMIT] [--rounds N] [--copies N] [--min-time S] [--no-callgrind]
# Exit 0 when both were measured (the 8x goal is reported, not enforced: the figure depends on
# the machine's load; the ratio is what docs/sim.md records).
set -euo pipefail

base=c903888
rounds=3
copies=3
min_time=2
callgrind=1
while [ $# -gt 0 ]; do
  case "$1" in
    --base) base=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --copies) copies=$2; shift 2 ;;
    --min-time) min_time=$2; shift 2 ;;
    --no-callgrind) callgrind=0; shift ;;
    *) echo "sim_vs_base: unknown argument '$1'" >&2; exit 2 ;;
  esac
done

root=$(git rev-parse --show-toplevel)
cd "$root"
# This tree's build directory as make knows it (relative: the dependency files name their targets
# with it) and as an absolute path for the runs below.
build_rel=${BUILD:-build}
case "$build_rel" in /*) build="$build_rel" ;; *) build="$root/$build_rel" ;; esac
python=${PYTHON:-python3}
# The base's make must see none of this tree's make settings (an outer make's jobserver, BUILD).
unset BUILD MAKEFLAGS MFLAGS MAKELEVEL
jobs=$(nproc 2>/dev/null || echo 2)
base_sha=$(git rev-parse --verify "$base^{commit}")
wt="$build/bench-base-${base_sha:0:12}"

cleanup() {
  if [ -d "$wt" ]; then git worktree remove --force "$wt" >/dev/null 2>&1 || rm -rf "$wt"; fi
  git worktree prune >/dev/null 2>&1 || true
}
trap cleanup EXIT

# ccache when installed: the base's Makefile may predate it. Relative compile lines and no
# directory in the hash let the temporary tree share the cache with this one.
cxx=g++
if command -v ccache >/dev/null 2>&1; then cxx="ccache g++"; export CCACHE_NOHASHDIR=1; fi

echo "sim_vs_base: building ${base_sha:0:12} (base) in a temporary worktree"
cleanup
mkdir -p "$build"
out_log_base="$build/sim_vs_base.base.log"
git worktree add --detach "$wt" "$base_sha" >/dev/null 2>&1
make -C "$wt" -j"$jobs" --no-print-directory BOARD=sim CXX="$cxx" build/sim/bench/bench_sim >"$out_log_base" 2>&1 ||
  { tail -30 "$out_log_base" >&2; echo "sim_vs_base: the base did not build" >&2; exit 1; }
echo "sim_vs_base: building this tree ($(git rev-parse --short HEAD)$(git diff --quiet HEAD -- . 2>/dev/null || echo ', with local changes'))"
make -j"$jobs" --no-print-directory BOARD=sim BUILD="$build_rel" "$build_rel/sim/bench/bench_sim" >"$build/sim_vs_base.log" 2>&1 ||
  { tail -30 "$build/sim_vs_base.log" >&2; echo "sim_vs_base: this tree did not build" >&2; exit 1; }

out="$build/sim_vs_base"
rm -rf "$out" && mkdir -p "$out"
run() {  # run NAME TREE BINARY: one measurement, JSON into $out
  (cd "$2" && "$3" --benchmark_filter='^BM_Sim10sImageLockstep' \
     --benchmark_min_time="$min_time" --benchmark_format=json >"$out/$1.json" 2>"$out/$1.err") ||
    { cat "$out/$1.err" >&2; echo "sim_vs_base: $1 failed" >&2; exit 1; }
}
mkdir -p "$out/bin"
for ((c = 1; c <= copies; ++c)); do
  cp "$wt/build/sim/bench/bench_sim" "$out/bin/base_$c"
  cp "$build/sim/bench/bench_sim" "$out/bin/head_$c"
done
for ((r = 1; r <= rounds; ++r)); do
  for ((c = 1; c <= copies; ++c)); do
    run "base_${c}_$r" "$wt" "$out/bin/base_$c"
    run "head_${c}_$r" "$root" "$out/bin/head_$c"
  done
done
# Instructions: one iteration of the benchmark (it runs one when an iteration outlasts its 1 s
# minimum, as every one does under callgrind; the count is divided by the iterations run).
count_ir() {  # count_ir NAME TREE BINARY
  (cd "$2" && valgrind --tool=callgrind --callgrind-out-file="$out/$1.cg" "$3" --benchmark_filter='^BM_Sim10sImageLockstep' \
     --benchmark_min_time=0.01 >/dev/null 2>"$out/$1.cg.err") || { echo "sim_vs_base: callgrind of $1 failed" >&2; return 1; }
  callgrind_annotate --inclusive=yes --tree=caller "$out/$1.cg" >"$out/$1.cg.txt" 2>/dev/null
}
if [ "$callgrind" = 1 ] && command -v valgrind >/dev/null 2>&1 && command -v callgrind_annotate >/dev/null 2>&1; then
  echo "sim_vs_base: counting instructions under callgrind (one run each)"
  count_ir base_ir "$wt" "$wt/build/sim/bench/bench_sim" && count_ir head_ir "$root" "$build/sim/bench/bench_sim" || true
fi
"$python" - "$out" "$rounds" "$copies" "${base_sha:0:12}" <<'PY'
import json, os, re, statistics, sys
out, rounds, copies, base = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
def fig(name):
    b = [x for x in json.load(open(f"{out}/{name}.json"))["benchmarks"] if x["name"].startswith("BM_Sim10sImageLockstep")][0]
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b["time_unit"]]
    return 10.0 / (b["real_time"] * scale), 10.0 / (b["cpu_time"] * scale)  # 10 simulated s per iteration
rows = {k: [[fig(f"{k}_{c}_{r}") for r in range(1, rounds + 1)] for c in range(1, copies + 1)] for k in ("base", "head")}
print(f"BM_Sim10sImageLockstep: simulated s per s (real-time factor), by wall and by CPU time; {copies} copies of each binary x {rounds} rounds")
for k, label in (("base", f"base {base}"), ("head", "this tree")):
    for c, runs in enumerate(rows[k], 1):
        print(f"  {label:16s} copy {c} " + "  ".join(f"{w:7.1f} wall {cpu:7.1f} cpu" for w, cpu in runs))
# Per copy the median over its rounds, then the mean over the copies.
med = {k: (statistics.mean(statistics.median(w for w, _ in runs) for runs in v),
           statistics.mean(statistics.median(cpu for _, cpu in runs) for runs in v)) for k, v in rows.items()}
print(f"  base (mean of the copies' medians)  {med['base'][0]:7.1f} wall {med['base'][1]:7.1f} cpu")
print(f"  head (mean of the copies' medians)  {med['head'][0]:7.1f} wall {med['head'][1]:7.1f} cpu")
rw, rc = med["head"][0] / med["base"][0], med["head"][1] / med["base"][1]
print(f"  ratio head/base: {rw:.2f}x wall, {rc:.2f}x cpu (issue 15 asks >= 8x)")

def instructions(name):
    # callgrind_annotate's caller tree: the lockstep run is Executive::run, inlined into the
    # benchmark (its lines attributed to executive.hpp) or not (its own function); iterations are
    # the calls of exo::app::init.
    path = f"{out}/{name}.cg.txt"
    if not os.path.exists(path):
        return None
    run, iters, block = 0, 0, []
    for line in open(path):
        if not line.strip():
            block = []
            continue
        block.append(line)
        m = re.match(r"\s*([\d,]+) .*\*  (.*)", line)
        if not m:
            continue
        ir, fn = int(m.group(1).replace(",", "")), m.group(2)
        if ("executive.hpp:" in fn and "BM_Sim10sImageLockstep" in fn) or re.search(r"Executive<.*>::run\(", fn):
            run = max(run, ir)
        if re.search(r"exo::app::init\(exo::app::App&", fn):
            iters = max(iters, sum(int(c) for b in block[:-1] for c in re.findall(r"\((\d+)x\)", b)))
    return run / iters if run and iters else None
ib, ih = instructions("base_ir"), instructions("head_ir")
if ib and ih:
    print("BM_Sim10sImageLockstep: instructions per 10 s run (callgrind, the executive's run loop)")
    print(f"  base {base}  {ib / 1e6:8.1f} M\n  this tree    {ih / 1e6:8.1f} M")
    print(f"  ratio base/head: {ib / ih:.2f}x fewer instructions")
elif os.path.exists(f"{out}/head_ir.cg.txt"):
    print("BM_Sim10sImageLockstep: instructions not found in the callgrind output")
PY
