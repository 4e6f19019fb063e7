"""Every shipped scenario (scenarios/*.toml) through the image in lockstep, its [expect] enforced:
the end state, the latched faults (exactly), and each [[expect.figure]] computed from the
telemetry or plant log (docs/sim.md). A scenario without [expect] fails, and so does one that
ends in a fault it does not name. The runs go from a temporary working directory with the
scenario's full path, so every scenario also shows that its paths resolve from its own folder.
The runs are parallel processes (about 0.2 s each)."""
import bisect
import csv
import math
import os
import re
import subprocess
import sys
import tempfile
import tomllib
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from integ import check, finish  # noqa: E402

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


def read_log(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return [], {}
    head = rows[0]
    cols = {h: [] for h in head}
    for r in rows[1:]:
        for h, v in zip(head, r):
            cols[h].append(float(v))
    return head, cols


def differentiate(t, x, order):
    """Central differences, order times (the plant log's truth is smooth enough at 1 kHz)."""
    for _ in range(order):
        if len(x) < 3:
            return [], []
        x = [(x[i + 1] - x[i - 1]) / (t[i + 1] - t[i - 1]) for i in range(1, len(x) - 1)]
        t = t[1:-1]
    return t, x


def smooth(t, x, width):
    """Each sample the mean of those within width / 2 of it in time (a centred moving mean: a
    ripple of period width, or of width / n, averages out; a smooth peak stays where it is)."""
    if width <= 0:
        return x
    s = [0.0]
    for v in x:
        s.append(s[-1] + v)
    lo, hi = bisect.bisect_left, bisect.bisect_right
    return [(s[hi(t, ti + width / 2)] - s[lo(t, ti - width / 2)]) / (hi(t, ti + width / 2) - lo(t, ti - width / 2))
            for ti in t]


def stat(kind, t, x, threshold, min_s=0.0):
    if not x:
        return None
    if kind == "final":
        return x[-1]
    if kind == "max":
        return max(x)
    if kind == "min":
        return min(x)
    if kind == "t_max":
        return t[x.index(max(x))]
    if kind == "t_min":
        return t[x.index(min(x))]
    if kind == "absmax":
        return max(abs(v) for v in x)
    mean = sum(x) / len(x)
    if kind == "mean":
        return mean
    if kind == "rms":
        return math.sqrt(sum(v * v for v in x) / len(x))
    if kind == "std":
        return math.sqrt(sum((v - mean) ** 2 for v in x) / len(x))
    if kind == "p2p":
        return max(x) - min(x)
    if kind == "first_time":
        return next((ti for ti, v in zip(t, x) if abs(v) > threshold), None)
    if kind == "contacts":  # entries into |x| > threshold; one ends when |x| < threshold / 2 and
        n, start = 0, None  # counts when it lasted min_s or longer (an impact's spike does not)
        for ti, v in zip(t, x):
            if start is None and abs(v) > threshold:
                start = ti
            elif start is not None and abs(v) < 0.5 * threshold:
                n, start = n + (ti - start >= min_s), None
        return n + (start is not None and t[-1] - start >= min_s)
    return None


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
        heads, cols = {}, {}
        heads["telemetry"], cols["telemetry"] = read_log(logs[0])
        heads["plant"], cols["plant"] = read_log(logs[1])
        for i, fig in enumerate(exp.get("figure", [])):
            log, col, kind = fig["log"], fig["column"], fig["stat"]
            where = f"{rel}:{figure_line(path, i)}: expect.figure[{i}]"
            if col not in cols[log]:
                check(f"{where}.column: {log} log has '{col}'", False, "columns: " + ",".join(heads[log]))
                continue
            lo, hi = (fig["value"] - fig["tol"], fig["value"] + fig["tol"]) if "value" in fig else \
                (fig.get("at_least", -math.inf), fig.get("at_most", math.inf))
            t0, t1 = fig.get("from_s", -math.inf), fig.get("to_s", math.inf)
            tt, xx = differentiate(cols[log]["time_s"], [fig.get("scale", 1.0) * x for x in cols[log][col]],
                                   fig.get("derivative", 0))
            xx = smooth(tt, xx, fig.get("smooth_s", 0.0))
            sel = [(t, x) for t, x in zip(tt, xx) if t0 <= t <= t1]
            v = stat(kind, [s[0] for s in sel], [s[1] for s in sel], fig.get("threshold", 0.0),
                     fig.get("min_s", 0.0))
            diss = f"; dissertation {fig['dissertation']:g}" if "dissertation" in fig else ""
            src = f", {fig['source']}" if "source" in fig else ""
            span = "" if t0 == -math.inf and t1 == math.inf else f" over {max(t0, 0):g}..{t1:g} s"
            what = fig.get("what", f"{kind} {col}")
            shown = "none" if v is None else f"{v:.6g}"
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
