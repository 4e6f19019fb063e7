#!/usr/bin/env python3
"""`make mutate`: every mutation of tests/mutate/mutations.toml applied, one at a time, to a copy of
the committed tree (git archive HEAD into build/mutate/src: the checkout is never touched), the
mutation's test binaries rebuilt there (ccache shares the objects with the checkout's build) and
run; a mutation that no test fails SURVIVED and fails the run. The verdicts go to
tests/mutate/results.tsv (docs/safety.md's mutation section is generated from it).
  run.py --check   only checks the list (each `from` exactly once in its file, tests exist)."""
import argparse
import os
import shutil
import subprocess
import sys
import time
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LIST = os.path.join(ROOT, "tests/mutate/mutations.toml")
FIELDS = ("id", "file", "from", "to", "why", "tests")


def load(root=ROOT):
    with open(os.path.join(root, "tests/mutate/mutations.toml"), "rb") as f:
        return tomllib.load(f)["mutation"]


def check(muts, root=ROOT):
    """Problems of the list against the tree at root (empty: well formed)."""
    errs, ids = [], set()
    for m in muts:
        where = m.get("id", "?")
        for k in FIELDS:
            if not m.get(k):
                errs.append(f"{where}: missing {k}")
        if set(m) - set(FIELDS):
            errs.append(f"{where}: unknown keys {sorted(set(m) - set(FIELDS))}")
        if where in ids:
            errs.append(f"{where}: duplicate id")
        ids.add(where)
        path = os.path.join(root, m.get("file", ""))
        if not os.path.isfile(path):
            errs.append(f"{where}: no file {m.get('file')}")
            continue
        n = open(path).read().count(m.get("from", "\0"))
        if n != 1:
            errs.append(f"{where}: `from` occurs {n} times in {m['file']} (must be exactly once)")
        if m.get("from") == m.get("to"):
            errs.append(f"{where}: `to` equals `from`")
        for t in m.get("tests", []):
            if not os.path.isfile(os.path.join(root, "tests/unit", t + ".cpp")):
                errs.append(f"{where}: no unit test {t}")
    return errs


def run_tests(src, board, tests, env):
    """The first failing test binary and its first failing gtest case, or None (all passed)."""
    for t in tests:
        binary = os.path.join(src, "build", board, "tests", t)
        p = subprocess.run([binary, "--gtest_brief=1", "--gtest_color=no"], cwd=src, env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
        if p.returncode != 0:
            failed = [l.split("]", 1)[1].strip().split(" ")[0] for l in p.stdout.splitlines()
                      if l.startswith("[  FAILED  ]") and "." in l]
            return f"{t}: {failed[0]}" if failed else f"{t} (exit {p.returncode})"
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--board", default="sim")
    ap.add_argument("--work", default=os.path.join(ROOT, "build", "mutate"))
    ap.add_argument("--results", default=os.path.join(ROOT, "tests/mutate/results.tsv"))
    ap.add_argument("--only", default="", help="comma-separated ids")
    ap.add_argument("--jobs", default=str(os.cpu_count() or 2))
    a = ap.parse_args()
    muts = load()
    errs = check(muts)
    if errs or a.check:
        for e in errs:
            print("mutations.toml: " + e)
        print(f"mutations.toml: {len(muts)} mutations, {'well formed' if not errs else f'{len(errs)} problems'}")
        return 1 if errs else 0
    if a.only:
        muts = [m for m in muts if m["id"] in a.only.split(",")]

    src = os.path.join(a.work, "src")
    shutil.rmtree(src, ignore_errors=True)
    os.makedirs(src)
    commit = subprocess.check_output(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], text=True).strip()
    archive = subprocess.Popen(["git", "-C", ROOT, "archive", "HEAD"], stdout=subprocess.PIPE)
    subprocess.check_call(["tar", "-x", "-C", src], stdin=archive.stdout)
    archive.wait()
    env = dict(os.environ, EXO_ROOT=src)
    make = ["make", "-C", src, "--no-print-directory", f"-j{a.jobs}", f"BOARD={a.board}"]
    targets = sorted({f"build/{a.board}/tests/{t}" for m in muts for t in m["tests"]})
    t0 = time.monotonic()
    print(f"mutate: building the {len(targets)} test binaries at {commit} (unmutated) ...", flush=True)
    subprocess.check_call(make + targets, stdout=subprocess.DEVNULL)
    baseline = run_tests(src, a.board, sorted({t for m in muts for t in m["tests"]}), env)
    if baseline:
        print(f"mutate: the unmutated tree fails {baseline}: nothing to measure")
        return 1
    rows = []
    for m in muts:
        path = os.path.join(src, m["file"])
        original = open(path).read()
        t1 = time.monotonic()
        try:
            with open(path, "w") as f:
                f.write(original.replace(m["from"], m["to"], 1))
            b = subprocess.run(make + [f"build/{a.board}/tests/{t}" for t in m["tests"]],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            if b.returncode != 0:
                verdict, by = "BUILD FAILED", (b.stderr.strip().splitlines() or ["?"])[0][:120]
            else:
                killer = run_tests(src, a.board, m["tests"], env)
                verdict, by = ("killed", killer) if killer else ("SURVIVED", "-")
        finally:
            with open(path, "w") as f:  # restored whatever happened (the copy, not the checkout)
                f.write(original)
        secs = time.monotonic() - t1
        rows.append((m["id"], m["file"], verdict, by, m["why"]))
        print(f"mutate: {m['id']}: {verdict} ({by}) {secs:.0f} s", flush=True)
    killed = sum(1 for r in rows if r[2] == "killed")
    total_s = time.monotonic() - t0
    if not a.only:
        with open(a.results, "w") as out:
            out.write(f"# make mutate at {commit}: {killed}/{len(rows)} killed in {total_s / 60:.0f} min "
                      f"(written by tests/mutate/run.py)\n")
            out.write("id\tfile\tverdict\tkilled by\twhy\n")
            for r in rows:
                out.write("\t".join(r) + "\n")
    print(f"mutate: {killed}/{len(rows)} killed in {total_s:.0f} s")
    shutil.rmtree(src, ignore_errors=True)
    return 0 if killed == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
