#!/usr/bin/env python3
"""Every shipped scenario through two images in lockstep, their logs compared byte for byte.

A speed-up that claims to change no result (docs/sim.md, "Speed") is checked with this: each
scenarios/*.toml runs through this tree's image and through a base commit's (built in a temporary
git worktree under the build directory, removed afterwards), each from its own tree with its own
scenario file and the scenario's expect.image_args, with --log and --plant-log. Prints one line per
scenario: `same`, or `DIFFERENT` with the first differing row and the largest difference per
column, so a change that moves the arithmetic says by how much.
  tests/bench/logs_same.py [--base REV] [--image-a IMAGE --image-b IMAGE]
Exit 0 when every scenario both trees ship gives the same logs, 1 when one differs, 2 on a build
or usage error."""
import argparse, csv, glob, hashlib, os, shutil, subprocess, sys, tempfile, tomllib
from concurrent.futures import ThreadPoolExecutor

ap = argparse.ArgumentParser()
ap.add_argument("--base", default="HEAD", help="the commit to compare against (default HEAD)")
ap.add_argument("--image-a", help="a base image already built (skips the worktree)")
ap.add_argument("--image-b", help="this tree's image (default build/sim/exohaptics)")
args = ap.parse_args()

root = subprocess.run(["git", "rev-parse", "--show-toplevel"], capture_output=True, text=True, check=True).stdout.strip()
build = os.path.join(root, os.environ.get("BUILD", "build"))
image_b = os.path.abspath(args.image_b or os.path.join(build, "sim", "exohaptics"))
if not os.access(image_b, os.X_OK):
    sys.exit(f"logs_same: {image_b} not built (make BOARD=sim image)")

wt = None
if args.image_a:
    image_a, tree_a = os.path.abspath(args.image_a), root
else:
    sha = subprocess.run(["git", "rev-parse", "--verify", args.base + "^{commit}"], cwd=root,
                         capture_output=True, text=True).stdout.strip()
    if not sha:
        print(f"logs_same: unknown commit '{args.base}'", file=sys.stderr)
        sys.exit(2)
    wt = os.path.join(build, "logs-base-" + sha[:12])
    subprocess.run(["git", "worktree", "remove", "--force", wt], cwd=root, capture_output=True)
    subprocess.run(["git", "worktree", "add", "--detach", wt, sha], cwd=root, check=True, capture_output=True)
    env = {k: v for k, v in os.environ.items() if k not in ("BUILD", "MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    cxx = "ccache g++" if shutil.which("ccache") else "g++"
    env["CCACHE_NOHASHDIR"] = "1"
    print(f"logs_same: building {sha[:12]} (base) in a temporary worktree", flush=True)
    p = subprocess.run(["make", "-C", wt, f"-j{os.cpu_count() or 2}", "--no-print-directory", "BOARD=sim",
                        f"CXX={cxx}", "image"], env=env, capture_output=True, text=True)
    if p.returncode != 0:
        print((p.stdout + p.stderr)[-3000:], file=sys.stderr)
        print("logs_same: the base did not build", file=sys.stderr)
        subprocess.run(["git", "worktree", "remove", "--force", wt], cwd=root, capture_output=True)
        sys.exit(2)
    image_a, tree_a = os.path.join(wt, "build", "sim", "exohaptics"), wt


def run(image, path, tmp, tag):
    name = os.path.splitext(os.path.basename(path))[0]
    with open(path, "rb") as f:
        extra = tomllib.load(f).get("expect", {}).get("image_args", [])
    tl, pl = os.path.join(tmp, f"{name}.{tag}.tl.csv"), os.path.join(tmp, f"{name}.{tag}.pl.csv")
    p = subprocess.run([image, "--lockstep", "--scenario", path, "--log", tl, "--plant-log", pl, *extra],
                       cwd=tmp, capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout + p.stderr, tl, pl


def digest(path):
    if not os.path.exists(path):
        return None
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def difference(fa, fb):
    with open(fa) as a, open(fb) as b:
        ra, rb = list(csv.reader(a)), list(csv.reader(b))
    if ra[:1] != rb[:1]:
        return "the columns differ"
    worst, first = {}, None
    for i, (x, y) in enumerate(zip(ra, rb)):
        if x == y:
            continue
        first = i if first is None else first
        for k, (u, v) in enumerate(zip(x, y)):
            if u != v:
                try:
                    d = abs(float(u) - float(v))
                except ValueError:
                    d = float("inf")
                worst[ra[0][k]] = max(worst.get(ra[0][k], 0.0), d)
    top = sorted(worst.items(), key=lambda kv: -kv[1])[:6]
    rows = f"rows {len(ra) - 1} vs {len(rb) - 1}; " if len(ra) != len(rb) else ""
    return rows + f"first row {first}; largest: " + ", ".join(f"{c} {d:.3g}" for c, d in top)


try:
    names = lambda tree: {os.path.basename(f): f for f in glob.glob(os.path.join(tree, "scenarios", "*.toml"))}
    sa, sb = names(tree_a), names(root)
    both = sorted(set(sa) & set(sb))
    with tempfile.TemporaryDirectory() as tmp:
        jobs = [(image_a, sa[n], "a") for n in both] + [(image_b, sb[n], "b") for n in both]
        with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
            res = list(pool.map(lambda j: run(j[0], j[1], tmp, j[2]), jobs))
        ra, rb = res[:len(both)], res[len(both):]
        differ = 0
        for n, (ca, oa, tla, pla), (cb, ob, tlb, plb) in zip(both, ra, rb):
            why = []
            if ca != cb:
                why.append(f"exit {ca} vs {cb}")
            if oa != ob:
                why.append("the console output differs")
            for kind, x, y in (("telemetry", tla, tlb), ("plant", pla, plb)):
                dx, dy = digest(x), digest(y)
                if dx != dy:
                    why.append(f"{kind}: " + (difference(x, y) if dx and dy else "a log is missing"))
            differ += bool(why)
            print(("same       " if not why else "DIFFERENT  ") + n[:-5] + (": " + "; ".join(why) if why else ""))
        only = sorted(set(sa) ^ set(sb))
        if only:
            print("in one tree only (not compared): " + ", ".join(only))
        print(f"logs_same: {len(both) - differ} same, {differ} different")
finally:
    if wt:
        subprocess.run(["git", "worktree", "remove", "--force", wt], cwd=root, capture_output=True)
        subprocess.run(["git", "worktree", "prune"], cwd=root, capture_output=True)
sys.exit(1 if differ else 0)
