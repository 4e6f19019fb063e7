#!/usr/bin/env python3
"""docs/safety.md's generated guard sections, from committed results files: the mutation run
(tests/mutate/results.tsv, written by `make mutate`) and the long fuzz run
(tests/fuzz/long_results.tsv, written by `make fuzz-long`). Each goes between its markers, so
`make safety-doc` (which also rewrites the fault table from test_fault_matrix) stays byte for byte
reproducible.  --write DOC rewrites them; --check DOC fails while DOC is stale."""
import argparse
import os
import sys
import textwrap

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def read_tsv(rel):
    path = os.path.join(ROOT, rel)
    if not os.path.isfile(path):
        return None, []
    lines = open(path).read().splitlines()
    head = lines[0].lstrip("# ").strip() if lines and lines[0].startswith("#") else ""
    rows = [l.split("\t") for l in lines[1:] if l and not l.startswith("#")]
    return head, rows


def cell(s):
    return s.replace("|", "\\|")


def mutate_md():
    head, rows = read_tsv("tests/mutate/results.tsv")
    if head is None:
        return "`make mutate` has not been run on this tree yet.\n"
    out = [f"Last run: {cell(head)}.", "", "| mutation | file | what it breaks | verdict | failed first |",
           "|---|---|---|---|---|"]
    for r in rows[1:]:
        mid, path, verdict, by, why = r
        out.append(f"| {cell(mid)} | `{cell(path)}` | {cell(why)} | {cell(verdict)} | {cell(by)} |")
    return "\n".join(out) + "\n"


def fuzz_md():
    head, rows = read_tsv("tests/fuzz/long_results.tsv")
    if head is None:
        return "`make fuzz-long` has not been run on this tree yet.\n"
    out = [f"Last run: {cell(head)}.", "",
           "| target | inputs run | edges (cov) | features (ft) | corpus units | inputs/s | seconds | processes "
           "| CPU seconds | inputs per CPU second | -max_len | result |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    cov = []
    for r in rows[1:]:
        if r[0] == "coverage":
            cov.append(r)
            continue
        if len(r) == 9:  # written before the CPU time and -max_len were
            r = r[:8] + ["", ""] + r[8:]
        target, runs, c, ft, corp, eps, secs, workers, cpu, max_len, result = r
        per_cpu = f"{int(runs) / float(cpu):.0f}" if cpu and float(cpu) > 0 else ""
        out.append(f"| {target} | {int(runs):,} | {c} | {ft} | {corp} | {eps} | {secs} | {workers} | {cpu} | {per_cpu} "
                   f"| {max_len} | {cell(result)} |")
    for r in cov:
        out += ["", f"Scene decoder coverage over fuzz_frames' corpus and seeds (llvm-cov, `{r[1]}`): "
                + ", ".join(r[2:]) + "."]
    return "\n".join(out) + "\n"


SECTIONS = (("mutate-results", "## Mutation testing (`make mutate`)", mutate_md,
             "Each safety-relevant mutation of `tests/mutate/mutations.toml` (every detector disabled in "
             "turn, each SAFE_STOP output left out, the clamps loosened, the environments' contact guards "
             "and damping signs broken, the task table's PUMA phase moved) applied alone to a copy of the "
             "tree; its unit tests must fail. `tests/integration/guards_fresh.py` checks in `make test` "
             "that every `from` text is still in its file exactly once."),
            ("fuzz-results", "## Fuzzing (`make fuzz-long`)", fuzz_md,
             "Every libFuzzer target of `tests/fuzz/` for 10^7 inputs, seeded with what the codecs make "
             "of `scenes/*.toml` (valid scene blobs, SLCAN sessions, SDO requests of the whole object "
             "table; `tests/fuzz/seeds/make_seeds.cpp`), under AddressSanitizer and "
             "UndefinedBehaviorSanitizer. `make test` runs each for 1 s."))


def wrap(text):
    """Lines of at most 100 characters, never broken inside a `code span`."""
    parts = text.split("`")
    glued = "`".join(p.replace(" ", "\x00") if i % 2 else p for i, p in enumerate(parts))
    return textwrap.fill(glued, 100, break_on_hyphens=False).replace("\x00", " ")


def render(doc):
    for tag, title, body, intro in SECTIONS:
        b, e = f"<!-- {tag}:begin -->\n", f"<!-- {tag}:end -->"
        if b not in doc or e not in doc:
            doc = doc.rstrip("\n") + f"\n\n{title}\n\n{wrap(intro)}\n\n{b}{e}\n"
        i, j = doc.index(b) + len(b), doc.index(e)
        doc = doc[:i] + body() + doc[j:]
    return doc


def main():
    ap = argparse.ArgumentParser()
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write")
    g.add_argument("--check")
    a = ap.parse_args()
    path = a.write or a.check
    doc = open(path).read()
    fresh = render(doc)
    if a.write:
        if fresh != doc:
            open(path, "w").write(fresh)
        return 0
    if fresh != doc:
        print(f"{path}: the mutation/fuzzing sections are stale: make safety-doc")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
