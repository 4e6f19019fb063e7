#!/usr/bin/env python3
"""The standing guards stay usable: every mutation of tests/mutate/mutations.toml still applies
(its `from` text exactly once in its file, its tests exist), the committed results name the same
mutations, and docs/safety.md's mutation and fuzzing sections match the committed results
(tests/guards/safety_sections.py). Cheap: no build."""
import os
import subprocess
import sys

root = os.environ.get("EXO_ROOT") or os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(root, "tests", "mutate"))
import run as mutate  # noqa: E402

muts = mutate.load(root)
errs = mutate.check(muts, root)
res = os.path.join(root, "tests/mutate/results.tsv")
if os.path.isfile(res):
    ids = [l.split("\t")[0] for l in open(res).read().splitlines()[2:] if l]
    if ids != [m["id"] for m in muts]:
        errs.append("tests/mutate/results.tsv names other mutations than mutations.toml: rerun make mutate")
r = subprocess.run([sys.executable, os.path.join(root, "tests/guards/safety_sections.py"), "--check",
                    os.path.join(root, "docs/safety.md")], capture_output=True, text=True)
if r.returncode != 0:
    errs.append(r.stdout.strip() or r.stderr.strip())
for e in errs:
    print("FAIL: " + e)
print(f"guards: {len(muts)} mutations well formed, docs/safety.md fresh" if not errs else f"guards: {len(errs)} problems")
sys.exit(1 if errs else 0)
