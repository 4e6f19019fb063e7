"""Every shipped scenario (scenarios/*.toml) through the image in lockstep, its [expect] enforced:
the end state, the latched faults (exactly), and each [[expect.figure]] computed from the
telemetry or plant log (docs/sim.md). A scenario without [expect] fails, and so does one that
ends in a fault it does not name. The runs go from a temporary working directory with the
scenario's full path, so every scenario also shows that its paths resolve from its own folder.
The runs are parallel processes (about 0.2 s each)."""
import math
import os
import re
import subprocess
import sys
import tempfile
import tomllib
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "host_tools", "experiments"))
from integ import check, finish  # noqa: E402
# The experiments' own computation of an [expect] figure (one implementation: the experiments'
# expect_figure measures and this test agree by construction).
from measures import MeasureError, expect_figure, read_csv  # noqa: E402

root = os.path.abspath(os.environ.get("EXO_ROOT", os.path.join(os.path.dirname(__file__), "..", "..")))
image = os.path.abspath(os.path.join(os.environ.get("EXO_BUILD", os.path.join(root, "build", "sim")), "exohaptics"))
if os.environ.get("EXO_BOARD", "sim") != "sim":
    print("skip: board", os.environ["EXO_BOARD"], "is not sim")
    sys.exit(0)

# Scenarios whose [expect] is written as they must end but which do not yet; each entry is the
# scenario's name and the issue that makes it hold. Nothing else is skipped.
PENDING = {}

scenario_dir = os.path.join(root, "scenarios")
files = sorted(os.path.join(scenario_dir, f) for f in os.listdir(scenario_dir) if f.endswith(".toml"))
check("the shipped scenarios are found", len(files) >= 10, f"{len(files)} in {scenario_dir}")


def figure_line(path, index):
    """The line of the index-th [[expect.figure]] header (tomllib gives no positions)."""
    n = -1
    with open(path) as f:
        for i, line in enumerate(f, 1):
            if re.match(r"\s*\[\[\s*expect\.figure\s*\]\]", line):
                n += 1
                if n == index:
                    return i
    return 0


def run(path, tmp):
    name = os.path.splitext(os.path.basename(path))[0]
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    exp = doc.get("expect")
    if exp is None:
        return name, path, None, None, None
    tl, pl = os.path.join(tmp, name + ".tl.csv"), os.path.join(tmp, name + ".pl.csv")
    args = [image, "--lockstep", "--scenario", path, "--log", tl, "--plant-log", pl, *exp.get("image_args", [])]
    p = subprocess.run(args, cwd=tmp, capture_output=True, text=True, timeout=120)
    return name, path, exp, p, (tl, pl)


with tempfile.TemporaryDirectory() as tmp:
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        results = list(pool.map(lambda f: run(f, tmp), files))
    for name, path, exp, p, logs in results:
        rel = os.path.relpath(path, root)
        if exp is None:
            check(f"{rel}: has an [expect] table", False, "a shipped scenario says what it must show")
            continue
        out = p.stdout + p.stderr
        check(f"{name}: the image runs it from another directory (exit {p.returncode})", p.returncode == 0, out.strip()[-400:])
        if p.returncode != 0:
            continue
        m = re.search(r"state (\w+), faults 0x([0-9a-f]+)", p.stdout)
        state = m.group(1) if m else "?"
        lm = re.search(r"^exohaptics: latched: (.*)$", p.stdout, re.M)
        latched = sorted(lm.group(1).split("; ")) if lm else []
        want = sorted(exp.get("faults", []))
        pending = PENDING.get(name)
        ok_end = state == exp.get("state") and latched == want
        if pending and not ok_end:
            print(f"pend {name}: ends {state} {latched}, must end {exp.get('state')} {want} ({pending})")
        else:
            check(f"{name}: ends {exp.get('state')} with faults {want}", ok_end, f"ends {state} with {latched}")
        logs_cols = {"telemetry": read_csv(logs[0], "tele"), "plant": read_csv(logs[1], "plant")}
        cols = {**logs_cols["telemetry"], **logs_cols["plant"]}
        prefix = {"telemetry": "tele.", "plant": "plant."}
        for i, fig in enumerate(exp.get("figure", [])):
            log, col, kind = fig["log"], fig["column"], fig["stat"]
            where = f"{rel}:{figure_line(path, i)}: expect.figure[{i}]"
            if prefix[log] + col not in cols:
                have = [c[len(prefix[log]):] for c in logs_cols[log]]
                check(f"{where}.column: {log} log has '{col}'", False, "columns: " + ",".join(have))
                continue
            lo, hi = (fig["value"] - fig["tol"], fig["value"] + fig["tol"]) if "value" in fig else \
                (fig.get("at_least", -math.inf), fig.get("at_most", math.inf))
            t0, t1 = fig.get("from_s", -math.inf), fig.get("to_s", math.inf)
            try:
                v, err = expect_figure(fig, cols), ""
            except MeasureError as e:
                v, err = None, f" ({e})"
            if v is not None and math.isnan(v):
                v = None
            diss = f"; dissertation {fig['dissertation']:g}" if "dissertation" in fig else ""
            src = f", {fig['source']}" if "source" in fig else ""
            span = "" if t0 == -math.inf and t1 == math.inf else f" over {max(t0, 0):g}..{t1:g} s"
            what = fig.get("what", f"{kind} {col}")
            shown = f"none{err}" if v is None else f"{v:.6g}"
            ok = v is not None and lo <= v <= hi
            of = {0: col, 1: f"d/dt {col}", 2: f"d2/dt2 {col}"}.get(fig.get("derivative", 0), col)
            if fig.get("scale", 1.0) != 1.0:
                of = f"{fig['scale']:g} x {of}"
            line = f"{name}: {what}: {kind} {of}{span} = {shown} (within {lo:.6g} .. {hi:.6g}{diss}{src})"
            if pending and not ok:
                print("pend " + line)
            else:
                check(line, ok)
finish()
