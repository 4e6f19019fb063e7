"""Experiment files (experiments/*.toml): loading and checking.

An experiment is one figure of the dissertation: the runs it makes (scenarios through the image
binary on the sim board in lockstep, or hapticctl analyses), the quantities it measures with the
dissertation's value, tolerance and reason, and the figure's layout. Errors name the place as
file:line:field (tomllib gives the position of a syntax error; for schema errors the key's line
is looked up in the file).
"""
import os
import re
import tomllib


class SpecError(Exception):
    pass


RUN_KEYS = {"name", "scenario", "args", "set", "scene_set", "plant_rate_hz", "hapticctl", "tool", "expect_rc",
            "analysis", "expect", "stream"}
QUANTITY_KEYS = {"name", "run", "measure", "of", "x", "t_s", "where", "window_s", "pattern", "field",
                 "num", "den", "unit", "scale", "dissertation", "dissertation_text", "source", "tolerance",
                 "why", "threshold", "level", "value", "expect_figure"}
TOLERANCE_KEYS = {"rel", "abs", "min", "max", "equal"}
PANEL_KEYS = {"title", "x_label", "x_unit", "y_label", "y_unit", "line", "kind", "legend", "x_log", "y_log",
              "x_lim", "y_lim", "equal_axes", "text", "hline", "hline_label"}
LINE_KEYS = {"run", "x", "y", "label", "style", "x_scale", "y_scale", "t_s", "marker", "y_offset", "x_offset",
             "color"}
FIGURE_KEYS = {"rows", "cols", "width_in", "height_in", "title", "panel"}
EXPERIMENT_KEYS = {"id", "figure", "title", "source", "summary", "order"}
TOP_KEYS = {"experiment", "run", "quantity", "figure"}
MEASURES = {"mean", "max", "min", "absmax", "p2p", "rms", "final", "slope", "osc_p2p", "falls", "regex", "json",
            "ratio", "diff", "value_at", "expect_figure", "first_time", "not_reproduced", "at_x", "max_step"}


def _key_line(lines, table, index, key):
    """Line (1-based) of `key` inside the index-th [[table]] (or [table] when index is None);
    the table's header line when the key is not written there; 0 if not found."""
    header = re.compile(r"^\s*\[\[\s*%s\s*\]\]" % re.escape(table)) if index is not None else \
        re.compile(r"^\s*\[\s*%s\s*\]" % re.escape(table))
    any_header = re.compile(r"^\s*\[")
    seen, start = -1, None
    for i, ln in enumerate(lines):
        if header.match(ln):
            seen += 1
            if index is None or seen == index:
                start = i
                break
    if start is None:
        return 0
    keyre = re.compile(r"^\s*%s\s*=" % re.escape(key.split(".")[0])) if key else None
    for j in range(start + 1, len(lines)):
        if any_header.match(lines[j]) and not lines[j].lstrip().startswith("[[%s." % table) \
                and not lines[j].lstrip().startswith("[%s." % table):
            break
        if keyre and keyre.match(lines[j]):
            return j + 1
    return start + 1


class Loc:
    """Turns (table, index, key) into file:line:field for messages."""

    def __init__(self, path, text):
        self.path = path
        self.lines = text.splitlines()

    def err(self, table, index, key, what):
        line = _key_line(self.lines, table, index, key)
        field = table + (f"[{index}]" if index is not None else "") + (f".{key}" if key else "")
        return SpecError(f"{self.path}:{line}: {field}: {what}")


def _need(loc, d, table, index, key, types, what=None):
    if key not in d:
        raise loc.err(table, index, key, "missing" + (f" ({what})" if what else ""))
    v = d[key]
    if not isinstance(v, types) or isinstance(v, bool) and bool not in (types if isinstance(types, tuple) else (types,)):
        raise loc.err(table, index, key, f"expected {what or _tname(types)}")
    return v


def _tname(types):
    types = types if isinstance(types, tuple) else (types,)
    names = {str: "a string", int: "a number", float: "a number", list: "an array", dict: "a table", bool: "true/false"}
    return " or ".join(sorted({names.get(t, t.__name__) for t in types}))


def _unknown(loc, d, allowed, table, index):
    for k in d:
        if k not in allowed:
            raise loc.err(table, index, k, f"unknown field (known: {', '.join(sorted(allowed))})")


def _window(loc, q, i, key="t_s"):
    if key in q:
        w = q[key]
        if not (isinstance(w, list) and len(w) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                           for v in w) and w[0] <= w[1]):
            raise loc.err("quantity", i, key, "expected [t0, t1] with t0 <= t1 (seconds)")


_UNITS = (("_nspm", "N s/m"), ("_npm", "N/m"), ("_nm", "N m"), ("_mps", "m/s"), ("_radps", "rad/s"), ("_rad", "rad"),
          ("_n", "N"), ("_m", "m"), ("_s", "s"), ("_a", "A"), ("_j", "J"), ("_v", "V"))


def _diss_text(diss, tol):
    if not isinstance(diss, (int, float)):
        return "(no number in the dissertation)"
    if tol.get("min", -1e300) <= diss <= tol.get("max", 1e300):
        return f"{diss:g}"
    # The verdict is the scenario's bound; say so where the dissertation's number lies outside it.
    return f"{diss:g} (outside the scenario's bounds: the run differs, docs/sim.md says how)"


def _expect_quantities(run, root, quantities):
    """The scenario's [[expect.figure]] entries (docs/sim.md) as this experiment's quantities: the
    scenario says what the run must show, with the dissertation's number beside; its image_args
    join the run's arguments."""
    with open(os.path.join(root, run["scenario"]), "rb") as f:
        exp = tomllib.load(f).get("expect", {})
    if not run["args"]:
        run["args"] = list(exp.get("image_args", []))
    for k, fig in enumerate(exp.get("figure", [])):
        col = fig["column"]
        unit = next((u for suf, u in _UNITS if col.endswith(suf)), "")
        d = fig.get("derivative", 0)
        if d and unit:
            unit = f"{unit}/s" if d == 1 else f"{unit}/s^2"
        if fig.get("scale", 1.0) != 1.0 or fig["stat"] in ("contacts",):
            unit = ""
        if fig["stat"] in ("t_max", "t_min", "first_time"):
            unit = "s"
        tol = {"min": fig["value"] - fig["tol"], "max": fig["value"] + fig["tol"]} if "value" in fig else \
            {k2: fig[k1] for k1, k2 in (("at_least", "min"), ("at_most", "max")) if k1 in fig}
        diss = fig.get("dissertation")
        quantities.append({
            "name": f"{run['name']}: {fig.get('what', fig['stat'] + ' ' + col)}", "run": run["name"],
            "measure": "expect_figure", "expect_figure": fig, "unit": unit, "scale": 1.0,
            "dissertation_text": _diss_text(diss, tol),
            "source": fig.get("source", "-"), "tolerance": tol,
            "why": f"the bounds of {run['scenario']}'s [expect] figure {k} (tests/integration/scenarios_expect.py "
                   "enforces the same)"})


def load(path, root):
    """Parses and checks one experiment file; returns the dict with defaults filled in."""
    with open(path, "rb") as f:
        raw = f.read()
    rel = os.path.relpath(path, root)
    try:
        text = raw.decode("utf-8")
        spec = tomllib.loads(text)
    except UnicodeDecodeError as e:
        raise SpecError(f"{rel}:1: not UTF-8 ({e})")
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"\(at line (\d+), column (\d+)\)", str(e))
        where = f"{m.group(1)}:{m.group(2)}" if m else "1"
        msg = re.sub(r"\s*\(at line \d+, column \d+\)", "", str(e))
        raise SpecError(f"{rel}:{where}: TOML syntax: {msg}")
    loc = Loc(rel, text)
    _unknown(loc, spec, TOP_KEYS, "", None)
    ex = spec.get("experiment")
    if not isinstance(ex, dict):
        raise SpecError(f"{rel}:1: experiment: missing [experiment] table")
    _unknown(loc, ex, EXPERIMENT_KEYS, "experiment", None)
    for k in ("id", "figure", "title", "source"):
        _need(loc, ex, "experiment", None, k, str)
    if not re.fullmatch(r"[a-z0-9_]+", ex["id"]):
        raise loc.err("experiment", None, "id", "expected lower-case letters, digits and _ (it names the pictures)")
    base = os.path.splitext(os.path.basename(path))[0]
    if ex["id"] != base:
        raise loc.err("experiment", None, "id", f"must equal the file name '{base}'")
    # The report follows the dissertation: chapter, then figure (or equation) number.
    m = re.search(r"(\d+)[-.](\d+)", ex["figure"])
    ex.setdefault("order", int(m.group(1)) * 1000 + int(m.group(2)) * 10 if m else 99999)
    runs = spec.get("run", [])
    if not isinstance(runs, list):
        raise SpecError(f"{rel}:1: run: expected [[run]] tables")
    names = set()
    for i, r in enumerate(runs):
        _unknown(loc, r, RUN_KEYS, "run", i)
        _need(loc, r, "run", i, "name", str)
        if r["name"] in names:
            raise loc.err("run", i, "name", f"duplicate run '{r['name']}'")
        names.add(r["name"])
        kinds = [k for k in ("scenario", "hapticctl", "tool", "analysis") if k in r]
        if len(kinds) != 1:
            raise loc.err("run", i, "scenario", "give exactly one of scenario, hapticctl, tool, analysis")
        if "scenario" in r:
            _need(loc, r, "run", i, "scenario", str)
            if not os.path.isfile(os.path.join(root, r["scenario"])):
                raise loc.err("run", i, "scenario", f"no such file '{r['scenario']}'")
        if "stream" in r and "scenario" not in r:
            raise loc.err("run", i, "stream", "a stream runs beside a scenario's image (give scenario too)")
        for key in ("hapticctl", "args", "stream"):
            if key in r and not (isinstance(r[key], list) and all(isinstance(a, str) for a in r[key])):
                raise loc.err("run", i, key, "expected an array of strings")
        if "tool" in r and not (isinstance(r["tool"], list) and r["tool"] and all(isinstance(a, str) for a in r["tool"])):
            raise loc.err("run", i, "tool", "expected an array of strings: the host tool under the host build, its arguments")
        if "analysis" in r:
            from measures import ANALYSES
            an = r["analysis"]
            if not isinstance(an, dict) or an.get("fn") not in ANALYSES:
                raise loc.err("run", i, "analysis", f"expected {{ fn = NAME, .. }} with NAME one of {', '.join(sorted(ANALYSES))}")
        for key in ("set", "scene_set"):
            if key in r and not isinstance(r[key], dict):
                raise loc.err("run", i, key, "expected a table of dotted keys")
        if "plant_rate_hz" in r and not (isinstance(r["plant_rate_hz"], (int, float)) and 0 < r["plant_rate_hz"] <= 1e6):
            raise loc.err("run", i, "plant_rate_hz", "expected a rate in (0, 1e6] Hz")
        r.setdefault("args", [])
        r.setdefault("expect_rc", 0)
        if r.get("expect"):
            if "scenario" not in r:
                raise loc.err("run", i, "expect", "only a scenario run has the scenario's [expect]")
            _expect_quantities(r, root, spec.setdefault("quantity", []))
    quants = spec.get("quantity", [])
    if not quants:
        raise SpecError(f"{rel}:1: quantity: an experiment measures at least one [[quantity]]")
    for i, q in enumerate(quants):
        _unknown(loc, q, QUANTITY_KEYS, "quantity", i)
        _need(loc, q, "quantity", i, "name", str)
        _need(loc, q, "quantity", i, "measure", str)
        if q["measure"] not in MEASURES:
            raise loc.err("quantity", i, "measure", f"unknown measure '{q['measure']}' (known: {', '.join(sorted(MEASURES))})")
        _need(loc, q, "quantity", i, "source", str, "where the dissertation states it: figure, section or equation")
        _need(loc, q, "quantity", i, "dissertation_text", str, "the dissertation's value as it states it")
        _need(loc, q, "quantity", i, "why", str, "why this tolerance (or why it cannot be reproduced)")
        if q["measure"] == "not_reproduced":
            continue
        _need(loc, q, "quantity", i, "unit", str)
        if q["measure"] not in ("ratio", "diff") and "run" not in q:
            raise loc.err("quantity", i, "run", "missing (which run it measures)")
        if "run" in q:
            rn = q["run"]
            ok = isinstance(rn, str) and (rn in names or any(r["name"] == rn for r in runs)) or \
                isinstance(rn, list) and all(isinstance(x, str) for x in rn)
            if not ok:
                raise loc.err("quantity", i, "run", f"no run named {rn!r}")
        _window(loc, q, i)
        tol = _need(loc, q, "quantity", i, "tolerance", dict)
        _unknown(loc, tol, TOLERANCE_KEYS, "quantity", i)
        if not tol:
            raise loc.err("quantity", i, "tolerance", "give rel, abs, min, max or equal")
        for k, v in tol.items():
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                raise loc.err("quantity", i, "tolerance", f"{k}: expected a number")
        if ("rel" in tol or "abs" in tol) and not isinstance(q.get("dissertation"), (int, float)):
            raise loc.err("quantity", i, "dissertation", "a rel/abs tolerance needs the dissertation's number")
        q.setdefault("scale", 1.0)
    fig = spec.get("figure", {})
    _unknown(loc, fig, FIGURE_KEYS, "figure", None)
    for i, p in enumerate(fig.get("panel", [])):
        _unknown(loc, p, PANEL_KEYS, "figure.panel", i)
        for k in ("title", "x_label", "x_unit", "y_label", "y_unit"):
            _need(loc, p, "figure.panel", i, k, str, "the dissertation's axes carry units: give them")
        for j, ln in enumerate(p.get("line", [])):
            _unknown(loc, ln, LINE_KEYS, "figure.panel.line", None)
            for k in ("run", "x", "y"):
                _need(loc, ln, "figure.panel.line", None, k, str)
    spec["_path"] = rel
    return spec
