"""The docs stand on their own (issue 13): every file README.md and docs/ name - a backticked
repository path or a markdown link - is in the repository, and none names a path of the
development machine. Generated outputs under build/ and links to the web are left alone."""
import os, re, sys

sys.path.insert(0, os.path.join(os.environ.get("EXO_ROOT", os.path.join(os.path.dirname(__file__), "../..")), "tests/support"))
from integ import check, finish  # noqa: E402

root = os.path.abspath(os.environ.get("EXO_ROOT", os.path.join(os.path.dirname(__file__), "../..")))
docs = ["README.md"] + sorted(os.path.join("docs", f) for f in os.listdir(os.path.join(root, "docs")) if f.endswith(".md"))
docs += sorted(os.path.join("docs/hardware", f) for f in os.listdir(os.path.join(root, "docs/hardware")) if f.endswith(".md"))

TOP = ("firmware/", "boards/", "host_tools/", "tests/", "scenes/", "scenarios/", "experiments/", "docs/", "linker/")
# Names of another project's source that a page cites as its source (comedi, CANopenNode).
FOREIGN = ("comedi/", "301/")
PATH = re.compile(r"`([A-Za-z0-9_.][A-Za-z0-9_./-]*/[A-Za-z0-9_.-]+)`")
BARE = re.compile(r"`([A-Za-z0-9_.-]+\.md)`")
LINK = re.compile(r"\]\(([^)#\s]+)(#[^)]*)?\)")
# An absolute path that is not a system one (a checkout, a scratch folder), or the design notes
# kept beside the repository.
MACHINE = re.compile(r"(?<![\w.)\]*>])/(?!dev/|opt/|usr/|proc/|etc/|sys/|lib/)[a-z][\w-]*/[\w./-]*|shared/design")


def exists(doc, p):
    """A path as the docs write them: from the repository root, from the doc's folder, or (a
    scenario's scene) from scenarios/; a name without its extension (firmware/control/puma_rne)
    stands for the .hpp/.cpp pair."""
    for base in (root, os.path.join(root, os.path.dirname(doc)), os.path.join(root, "scenarios")):
        full = os.path.normpath(os.path.join(base, p))
        if os.path.exists(full) or any(os.path.exists(full + e) for e in (".hpp", ".cpp", ".md")):
            return True
    return False


for doc in docs:
    text = open(os.path.join(root, doc), encoding="utf-8").read()
    missing = []
    for m in PATH.finditer(text):
        p = m.group(1).rstrip(".")
        if p.startswith(("build/", "/")) or p.startswith(FOREIGN) or "*" in p:
            continue
        if not (p.startswith(TOP) or p.startswith("../") or p.endswith((".md", ".toml"))):
            continue  # an option value or a benchmark name (BM_X/17), not a file
        if not exists(doc, p):
            missing.append(p)
    for m in BARE.finditer(text):
        if not exists(doc, m.group(1)):
            missing.append(m.group(1))
    for m in LINK.finditer(text):
        p = m.group(1)
        if p.startswith(("http://", "https://", "mailto:")) or "build/" in p:
            continue
        if not exists(doc, p):
            missing.append(p)
    check(f"{doc}: every file it names is in the repository", not missing, ", ".join(sorted(set(missing))))
    bad = sorted(set(m.group(0) for m in MACHINE.finditer(text)))
    check(f"{doc}: names no path of the development machine", not bad, ", ".join(bad))
finish()
