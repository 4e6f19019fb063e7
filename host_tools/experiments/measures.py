"""What an experiment measures: the logs as columns, the measures named in experiment files,
the verdict against the dissertation's value, and the analyses that are more than one column."""
import csv
import json
import math
import re

import numpy as np


def read_csv(path, prefix):
    """A CSV with a header row as {prefix.column: float array} (non-numbers, e.g. the supervisor
    state, as strings)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    head, body = rows[0], rows[1:]
    cols = {}
    for j, name in enumerate(head):
        vals = [r[j] if j < len(r) else "" for r in body]
        try:
            cols[f"{prefix}.{name}"] = np.array([float(v) for v in vals])
        except ValueError:
            cols[f"{prefix}.{name}"] = np.array(vals, dtype=object)
    if f"{prefix}.t_s" in cols and f"{prefix}.time_s" not in cols:
        cols[f"{prefix}.time_s"] = cols[f"{prefix}.t_s"]
    return cols


# The PUMA 560's modified DH (Craig; docs/dynamics.md): (alpha_{i-1}, a_{i-1}, d_i).
_DH = [(0.0, 0.0, 0.0), (-math.pi / 2, 0.0, 0.2435), (0.0, 0.4318, -0.0934), (math.pi / 2, -0.0203, 0.4331),
       (-math.pi / 2, 0.0, 0.0), (math.pi / 2, 0.0, 0.0)]


def puma_tool(q):
    """Frame 6 origin (the wrist centre, where the grip is) in the base frame, for rows of q [n, 6]."""
    n = q.shape[0]
    T = np.tile(np.eye(4), (n, 1, 1))
    for i, (al, a, d) in enumerate(_DH):
        ca, sa = math.cos(al), math.sin(al)
        c, s = np.cos(q[:, i]), np.sin(q[:, i])
        A = np.zeros((n, 4, 4))
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 3] = c, -s, a
        A[:, 1, 0], A[:, 1, 1], A[:, 1, 2], A[:, 1, 3] = s * ca, c * ca, -sa, -sa * d
        A[:, 2, 0], A[:, 2, 1], A[:, 2, 2], A[:, 2, 3] = s * sa, c * sa, ca, ca * d
        A[:, 3, 3] = 1.0
        T = T @ A
    return T[:, :3, 3]


def add_derived(cols):
    """The tool position from the plant's joint angles (plant.tool_{x,y,z}_m) and its motion from
    the first row (plant.tool_d{x,y,z}_m)."""
    qn = [f"plant.puma_q{i}_rad" for i in range(1, 7)]
    if all(k in cols for k in qn) and len(cols[qn[0]]):
        p = puma_tool(np.stack([cols[k] for k in qn], axis=1))
        for j, ax in enumerate("xyz"):
            cols[f"plant.tool_{ax}_m"] = p[:, j]
            cols[f"plant.tool_d{ax}_m"] = p[:, j] - p[0, j]
    if "plant.coil_force_n" in cols:
        cols["plant.coil_force_up_n"] = -cols["plant.coil_force_n"]
    if "tele.force_cmd_n" in cols:
        cols["tele.force_cmd_up_n"] = -cols["tele.force_cmd_n"]
        cols["tele.force_act_up_n"] = -cols["tele.force_act_n"]
    if "tele.finger_pos_m" in cols and "tele.surface_pos_m" in cols:
        # Into the surface along the rendered axis (walls with the solid above the surface).
        cols["tele.penetration_m"] = cols["tele.finger_pos_m"] - cols["tele.surface_pos_m"]


class MeasureError(Exception):
    pass


def _col(cols, name):
    if name not in cols:
        raise MeasureError(f"no column '{name}' (have: {', '.join(sorted(cols))[:300]})")
    return cols[name]


def _time_of(cols, name):
    src = name.split(".")[0]
    return _col(cols, f"{src}.time_s")


def _select(q, cols, name):
    """The column's values in the quantity's window t_s and its `where` filter."""
    y = np.asarray(_col(cols, name), dtype=float)
    mask = np.ones(len(y), dtype=bool)
    if "t_s" in q:
        t = _time_of(cols, name)
        mask &= (t >= q["t_s"][0]) & (t <= q["t_s"][1])
    w = q.get("where")
    if w:
        c = np.asarray(_col(cols, w["column"]), dtype=float)
        if "min" in w:
            mask &= c >= w["min"]
        if "max" in w:
            mask &= c <= w["max"]
    return y, mask


def json_field(obj, path):
    for p in path.split("."):
        if isinstance(obj, list):
            obj = obj[int(p)]
        elif isinstance(obj, dict) and p in obj:
            obj = obj[p]
        else:
            raise MeasureError(f"no field '{path}' in the JSON output")
    return obj


def measure(q, runs, done):
    m = q["measure"]
    if m in ("ratio", "diff"):
        if q["num"] not in done or q["den"] not in done:
            raise MeasureError(f"{m}: num and den name quantities listed before this one")
        return done[q["num"]] / done[q["den"]] if m == "ratio" else done[q["num"]] - done[q["den"]]
    run = runs[q["run"]]
    cols = run["cols"]
    if m == "regex":
        mm = re.search(q["pattern"], run["stdout"], re.M)
        if not mm:
            raise MeasureError(f"pattern {q['pattern']!r} not in the output")
        return float(mm.group(1))
    if m == "json":
        if run["json"] is None:
            raise MeasureError("the run printed no JSON")
        v = json_field(run["json"], q["field"])
        return float(v) if not isinstance(v, bool) else float(v)
    if m == "expect_figure":
        return expect_figure(q["expect_figure"], cols)
    y, mask = _select(q, cols, q["of"])
    if not mask.any():
        raise MeasureError(f"no rows of {q['of']} in the window")
    if m == "mean":
        return float(np.mean(y[mask]))
    if m == "max":
        return float(np.max(y[mask]))
    if m == "min":
        return float(np.min(y[mask]))
    if m == "absmax":
        return float(np.max(np.abs(y[mask])))
    if m == "p2p":
        return float(np.ptp(y[mask]))
    if m == "max_step":
        # The largest change between two consecutive samples (a force's drop at a surface update).
        return float(np.max(np.abs(np.diff(y[mask])))) if np.count_nonzero(mask) > 1 else 0.0
    if m == "rms":
        return float(np.sqrt(np.mean(y[mask] ** 2)))
    if m == "final":
        return float(y[mask][-1])
    if m == "value_at":
        t = _time_of(cols, q["of"])
        return float(np.interp(q["t_s"][0], t, y))
    if m == "at_x":
        # The column's value where the x column equals `value` (linear interpolation; x ascending).
        x = np.asarray(_col(cols, q["x"]), dtype=float)
        return float(np.interp(q["value"], x, y))
    if m == "slope":
        x = np.asarray(_col(cols, q["x"]), dtype=float)[mask]
        if len(x) < 3 or np.ptp(x) == 0:
            raise MeasureError("slope: fewer than 3 distinct points")
        return float(np.polyfit(x, y[mask], 1)[0])
    if m == "osc_p2p":
        # The oscillation: the value minus its centred moving mean (window_s), so a slow drift
        # is left out and a contact oscillation (tens of Hz) is not.
        t = _time_of(cols, q["of"])
        dt = float(np.median(np.diff(t)))
        w = max(1, int(round(q.get("window_s", 0.05) / 2 / dt)))
        kern = np.ones(2 * w + 1) / (2 * w + 1)
        mean = np.convolve(y, kern, mode="same")
        r = y - mean
        valid = np.zeros(len(y), dtype=bool)
        valid[w:len(y) - w] = True
        sel = mask & valid
        return float(np.ptp(r[sel])) if sel.any() else 0.0
    if m == "falls":
        # Times the value drops from above the threshold to at most it (a contact lost).
        a = np.abs(y[mask]) > q.get("threshold", 1e-6)
        return float(np.count_nonzero(a[:-1] & ~a[1:]))
    if m == "first_time":
        t = _time_of(cols, q["of"])[mask]
        hit = np.nonzero(y[mask] >= q["level"])[0]
        return float(t[hit[0]]) if len(hit) else float("nan")
    raise MeasureError(f"measure '{m}' needs more than one column")


def expect_figure(fig, cols):
    """One [[expect.figure]] of a scenario (docs/sim.md) on the run's logs (read_csv's columns,
    plant.* and tele.*): its statistic, nan where it has none (first_time never over the
    threshold); MeasureError for a missing column, an empty window or an unknown stat. The
    experiments' expect_figure measure and tests/integration/scenarios_expect.py both use it."""
    src = {"plant": "plant", "telemetry": "tele"}[fig["log"]]
    t = np.asarray(_col(cols, f"{src}.time_s"), dtype=float)
    x = fig.get("scale", 1.0) * np.asarray(_col(cols, f"{src}.{fig['column']}"), dtype=float)
    for _ in range(fig.get("derivative", 0)):
        x = (x[2:] - x[:-2]) / (t[2:] - t[:-2])
        t = t[1:-1]
    w = fig.get("smooth_s", 0.0)
    if w > 0:  # the centred mean over the samples within w / 2 (a ripple of period w averages out)
        c = np.concatenate(([0.0], np.cumsum(x)))
        lo, hi = np.searchsorted(t, t - w / 2, "left"), np.searchsorted(t, t + w / 2, "right")
        x = (c[hi] - c[lo]) / (hi - lo)
    m = (t >= fig.get("from_s", -np.inf)) & (t <= fig.get("to_s", np.inf))
    t, x = t[m], x[m]
    if not len(x):
        raise MeasureError("no rows in the window")
    k, th = fig["stat"], fig.get("threshold", 0.0)
    simple = {"final": lambda: x[-1], "max": lambda: x.max(), "min": lambda: x.min(), "absmax": lambda: np.abs(x).max(),
              "mean": lambda: x.mean(), "rms": lambda: np.sqrt(np.mean(x ** 2)), "std": lambda: x.std(),
              "p2p": lambda: np.ptp(x), "t_max": lambda: t[np.argmax(x)], "t_min": lambda: t[np.argmin(x)]}
    if k in simple:
        return float(simple[k]())
    above = np.abs(x) > th
    if k == "first_time":
        return float(t[np.argmax(above)]) if above.any() else float("nan")
    if k == "contacts":  # a contact ends when |x| falls below half the threshold (jitter at it is one)
        n, start, min_s = 0, None, fig.get("min_s", 0.0)  # and counts when it lasted min_s or longer
        for ti, a, v in zip(t, above, np.abs(x)):
            if start is None and a:
                start = ti
            elif start is not None and v < 0.5 * th:
                n, start = n + (ti - start >= min_s), None
        return float(n + (start is not None and t[-1] - start >= min_s))
    raise MeasureError(f"unknown [expect] stat '{k}'")


def fmt(v):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 1e5 or a < 1e-3:
        return f"{v:.3e}"
    s = f"{v:.4g}"
    return s


def verdict(q, v):
    tol = q["tolerance"]
    ok = True
    parts = []
    d = q.get("dissertation")
    if "rel" in tol:
        ok &= abs(v - d) <= tol["rel"] * abs(d)
        parts.append(f"+-{fmt(100 * tol['rel'])} %")
    if "abs" in tol:
        ok &= abs(v - d) <= tol["abs"]
        parts.append(f"+-{fmt(tol['abs'])} {q['unit']}".rstrip())
    if "min" in tol:
        ok &= v >= tol["min"]
        parts.append(f">= {fmt(tol['min'])} {q['unit']}".rstrip())
    if "max" in tol:
        ok &= v <= tol["max"]
        parts.append(f"<= {fmt(tol['max'])} {q['unit']}".rstrip())
    if "equal" in tol:
        ok &= v == tol["equal"]
        parts.append(f"= {fmt(tol['equal'])} {q['unit']}".rstrip())
    return ("PASS" if ok and not math.isnan(v) else "FAIL"), ", ".join(parts)


def quantity(q, runs, sp, done=None):
    """One row of the report."""
    done = sp.setdefault("_done", {}) if done is None else done
    row = {"name": q["name"], "unit": q.get("unit", ""), "dissertation_text": q["dissertation_text"],
           "source": q["source"], "why": q["why"]}
    if q["measure"] == "not_reproduced":
        row.update(measured=None, shown="not reproduced", tolerance_text="-", verdict="n/a")
        return row
    try:
        v = measure(q, runs, done) * q["scale"]
    except (MeasureError, KeyError, ValueError, IndexError) as e:
        row.update(measured=None, shown="error", tolerance_text="-", verdict="FAIL", why=f"{q['why']} (measure: {e})")
        return row
    done[q["name"]] = v / q["scale"]
    vd, tt = verdict(q, v)
    row.update(measured=v, shown=f"{fmt(v)} {q['unit']}".rstrip(), tolerance_text=tt, verdict=vd)
    return row


# ------------------------------------------------------------------------------------ analyses
def analysis(run, outdir, tools, data):
    """[[run]] analysis = { fn = NAME, ... }: a computation over earlier runs' logs whose result
    is columns (an.<name>) for the quantities and the panels."""
    a = run["analysis"]
    fn = ANALYSES.get(a.get("fn"))
    if fn is None:
        raise MeasureError(f"unknown analysis {a.get('fn')!r} (known: {', '.join(sorted(ANALYSES))})")
    data["cols"].update({f"an.{k}": np.asarray(v, dtype=float) for k, v in fn(a, tools["runs"], tools).items()})
    data["stdout"] = json.dumps({k: (list(map(float, v)) if np.ndim(v) else float(v))
                                 for k, v in data["cols"].items()}, sort_keys=True)
    return data


def frequency_response(a, runs, tools):
    """Gain and phase of a measured sine against the commanded one, one run per frequency:
    a = { fn = "frequency_response", runs = [..], freqs_hz = [..], amp = A, column = "plant.x",
    from_s = settle time, tau_s = the coil's L/R, dt_s = the loop's period }. The complex amplitude
    at f is the projection onto exp(-j 2 pi f t) over the whole periods after from_s. Beside it the
    model of a 1 kHz loop: the zero-order hold (sinc(f T), half a period of delay) times the
    coil's first-order lag, and the -3 dB frequency of both."""
    freqs, gains, phases = [], [], []
    for name, f in zip(a["runs"], a["freqs_hz"]):
        c = runs[name]["cols"]
        t, y = np.asarray(c["plant.time_s"]), np.asarray(c[a["column"]])
        m = t >= a["from_s"]
        t, y = t[m], y[m]
        n = int(np.floor((t[-1] - t[0]) * f))  # whole periods
        m = t < t[0] + n / f
        ph = np.exp(-2j * np.pi * f * t[m])
        amp = 2 * np.mean(y[m] * ph) / (-1j)  # relative to amp * sin(2 pi f t)
        freqs.append(f)
        gains.append(20 * np.log10(abs(amp) / a["amp"]))
        phases.append(np.degrees(np.angle(amp)))
    fm = np.linspace(1.0, 1.0 / (2 * a["dt_s"]), 500)
    w = 2 * np.pi * fm
    H = np.sinc(fm * a["dt_s"]) * np.exp(-1j * np.pi * fm * a["dt_s"]) / (1 + 1j * w * a["tau_s"])
    g = np.array(gains)
    f3 = float("nan")
    below = np.nonzero(g <= -3.0)[0]
    if len(below) and below[0] > 0:
        i = below[0]
        f3 = float(np.interp(-3.0, [g[i], g[i - 1]], [freqs[i], freqs[i - 1]]))
    gm = 20 * np.log10(np.abs(H))
    return {"freq_hz": freqs, "gain_db": gains, "phase_deg": phases, "model_freq_hz": fm, "model_gain_db": gm,
            "model_phase_deg": np.degrees(np.unwrap(np.angle(H))), "f3db_hz": [f3],
            "model_f3db_hz": [float(np.interp(-3.0, gm[::-1], fm[::-1]))],
            "nyquist_x_hz": [0.5 / a["dt_s"]] * 2, "nyquist_gain_y_db": [-12.0, 3.0], "nyquist_phase_y_deg": [-180.0, 0.0]}


def _phasor(t, y, f, t0):
    """The complex amplitude of y at f over the whole periods after t0 (relative to cos)."""
    m = t >= t0
    t, y = t[m], y[m]
    n = int(np.floor((t[-1] - t[0]) * f))
    m = t < t[0] + n / f
    return 2 * np.mean((y[m] - np.mean(y[m])) * np.exp(-2j * np.pi * f * t[m]))


def impedance_fit(a, runs, tools):
    """The hand's impedance along one axis from sine runs of the PUMA (Fig. 3-6): Z(f) = -F / X
    with X the wrist's motion and F the hand's force on the grip along the axis, both from the
    plant log; then the least-squares mass-spring-damper Re Z = k - m w^2, Im Z = b w + m tau w^3.
    The last term is the inertia force's lag tau: -m a(t - tau) adds m w^2 sin(w tau) ~ m tau w^3
    to Im Z. The sim's hand takes its acceleration over the previous arm step (1 ms late,
    plant.hpp), and a rig's force and motion channels are never sampled at one instant either;
    without the term the fit reads it as damping, +4.7 % on x at m w^2 tau / b = 0.4 at 10 Hz.
    a = { fn = "impedance_fit", axis = "x", runs = [..], freqs_hz = [..], from_s = t0 }."""
    ax = a["axis"]
    f_hz, Z = [], []
    for name, f in zip(a["runs"], a["freqs_hz"]):
        c = runs[name]["cols"]
        t = np.asarray(c["plant.time_s"])
        X = _phasor(t, np.asarray(c[f"plant.puma_wrist_{ax}_m"]), f, a["from_s"])
        F = _phasor(t, np.asarray(c[f"plant.grip_f{ax}_n"]), f, a["from_s"])
        f_hz.append(f)
        Z.append(-F / X)
    w = 2 * np.pi * np.array(f_hz)
    Z = np.array(Z)
    # Unknowns k, m, b, c = m tau: rows Re Z = k - m w^2 and Im Z = b w + c w^3, each row scaled
    # by 1/|Z| so that every frequency counts alike (relative error).
    wt = 1.0 / np.abs(Z)
    A = np.zeros((2 * len(w), 4))
    rhs = np.zeros(2 * len(w))
    A[: len(w), 0], A[: len(w), 1] = wt, -w ** 2 * wt
    A[len(w):, 2], A[len(w):, 3] = w * wt, w ** 3 * wt
    rhs[: len(w)], rhs[len(w):] = Z.real * wt, Z.imag * wt
    k, m, b, c = np.linalg.lstsq(A, rhs, rcond=None)[0]
    fm = np.logspace(np.log10(0.3), np.log10(15.0), 300)
    wm = 2 * np.pi * fm
    Zm = k - m * wm ** 2 + 1j * b * wm
    return {"freq_hz": f_hz, "w_radps": w, "log10_w": np.log10(w), "mag_db": 20 * np.log10(np.abs(Z)), "phase_deg": np.degrees(np.angle(Z)),
            "fit_w_radps": wm, "fit_mag_db": 20 * np.log10(np.abs(Zm)), "mass_kg": [m], "damping_nspm": [b],
            "stiffness_npm": [k], "inertia_lag_ms": [1e3 * c / m]}


def circle_reference(a, runs, tools):
    """The desired path of Fig. 2-14 for the panels: a = { fn = "circle_reference", radius_m = r }:
    the circle through the start, centre r below it in y (CircleTrajectory)."""
    ph = np.linspace(0.0, 2 * np.pi, 361)
    r = a["radius_m"]
    return {"dy_m": r * np.cos(ph) - r, "dz_m": r * np.sin(ph)}


def abbrev_accuracy(a, runs, tools):
    """The abbreviated model's torque error along a run's joint trajectory (section 2.3.2):
    a = { fn = "abbrev_accuracy", run = NAME, from_s, to_s, every = N }: every N-th plant-log row,
    qd and qdd by central differences of the logged angles, `hapticctl dynamics --json` for the
    full RNE's and the generated abbreviated model's torques. Per joint: the largest |tau| and
    the largest error, also as % of that joint's and of the overall largest torque."""
    import subprocess
    c = runs[a["run"]]["cols"]
    t = np.asarray(c["plant.time_s"])
    q = np.stack([np.asarray(c[f"plant.puma_q{i}_rad"]) for i in range(1, 7)], axis=1)
    qd = np.gradient(q, t, axis=0)
    qdd = np.gradient(qd, t, axis=0)
    rows = np.nonzero((t >= a["from_s"]) & (t <= a["to_s"]))[0][:: a.get("every", 1)]
    full, abbr = [], []
    for i in rows:
        arg = lambda v: ",".join(f"{x:.9g}" for x in v)  # noqa: E731
        out = subprocess.run([tools["hapticctl"], "dynamics", "--q", arg(q[i]), "--qd", arg(qd[i]), "--qdd", arg(qdd[i]),
                              "--json"], capture_output=True, text=True, check=True).stdout
        d = json.loads(out)
        full.append(d["full"]["tau"])
        abbr.append(d["abbrev"]["tau"])
    full, abbr = np.array(full), np.array(abbr)
    tmax = np.max(np.abs(full), axis=0)
    err = np.max(np.abs(full - abbr), axis=0)
    res = {"joint": np.arange(1, 7), "tau_max_nm": tmax, "err_max_nm": err, "err_pct_joint": 100 * err / tmax,
           "err_pct_overall": 100 * err / np.max(tmax), "states": [len(rows)]}
    res["err_pct_overall_max"] = [float(np.max(res["err_pct_overall"]))]
    return res


def sine_reference(a, runs, tools):
    """The desired motion of a --puma-sine run and how the tool followed it (Fig. 3-7, 3-8):
    a = { fn = "sine_reference", run = NAME, axis = "x", amp_m = A, freq_hz = F, ramp_s = 0.5,
    from_s = t0 }. The reference is the image's (CircleTrajectory's ramped phase) from the start
    time the image prints at exit; beside it the actual amplitude over the commanded one and the
    actual motion's delay at F (from the phase of the two at F over whole periods after t0)."""
    r = runs[a["run"]]
    mm = re.search(r"started at ([0-9.]+) s", r["stdout"])
    if not mm:
        raise MeasureError("the run printed no start time")
    t0 = float(mm.group(1))
    c = r["cols"]
    t = np.asarray(c["plant.time_s"])
    act = np.asarray(c[f"plant.tool_d{a['axis']}_m"])
    w, T = 2 * np.pi * a["freq_hz"], a.get("ramp_s", 0.5)
    tt = np.clip(t - t0, 0.0, None)
    ph = np.where(tt < T, 0.5 * w * tt ** 2 / T, w * (tt - 0.5 * T))
    des = a["amp_m"] * np.sin(ph)
    pa, pd = _phasor(t, act, a["freq_hz"], a["from_s"]), _phasor(t, des, a["freq_hz"], a["from_s"])
    lag = -np.angle(pa / pd)
    return {"time_s": t, "desired_m": des, "actual_m": act, "amplitude_ratio": [abs(pa) / abs(pd)],
            "delay_ms": [1e3 * lag / w], "start_s": [t0]}


ANALYSES = {"sine_reference": sine_reference, "frequency_response": frequency_response, "impedance_fit": impedance_fit,
            "circle_reference": circle_reference, "abbrev_accuracy": abbrev_accuracy}
