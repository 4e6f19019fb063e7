"""The figure of an experiment with matplotlib: the dissertation's panels, axes and units."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Deterministic SVG (no date, fixed ids) and a plain style that reads like a printed figure.
plt.rcParams.update({"svg.hashsalt": "exohaptics", "font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9,
                     "legend.fontsize": 8, "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.2})


def _series(line, runs):
    run = runs[line["run"]]
    cols = run["cols"]
    x = np.asarray(cols[line["x"]], dtype=float) * line.get("x_scale", 1.0) + line.get("x_offset", 0.0)
    y = np.asarray(cols[line["y"]], dtype=float) * line.get("y_scale", 1.0) + line.get("y_offset", 0.0)
    if "t_s" in line:
        t = np.asarray(cols[line["x"].split(".")[0] + ".time_s"], dtype=float)
        m = (t >= line["t_s"][0]) & (t <= line["t_s"][1])
        x, y = x[m], y[m]
    return x, y


def draw(sp, runs, out):
    """Writes out/<id>.png and .svg; returns their names."""
    fig_spec = sp["figure"]
    panels = fig_spec["panel"]
    cols = fig_spec.get("cols", 1)
    rows = fig_spec.get("rows", (len(panels) + cols - 1) // cols)
    w = fig_spec.get("width_in", 4.2 * cols)
    h = fig_spec.get("height_in", 2.6 * rows)
    fig, axes = plt.subplots(rows, cols, figsize=(w, h), squeeze=False)
    for k, p in enumerate(panels):
        ax = axes[k // cols][k % cols]
        kind = p.get("kind", "lines")
        for line in p.get("line", []):
            try:
                x, y = _series(line, runs)
            except KeyError:
                continue  # a failed run: its verdict says so
            style = line.get("style", "-" if kind == "lines" else "o")
            kw = {"label": line.get("label")}
            if line.get("color"):
                kw["color"] = line["color"]
            if kind == "scatter":
                ax.plot(x, y, style, markersize=2.5, **kw)
            else:
                if line.get("marker"):
                    kw["marker"] = line["marker"]
                ax.plot(x, y, style, markersize=3.5, **kw)
        for j, v in enumerate(p.get("hline", [])):
            # A reference level of the dissertation (a wall, a weight, a limit).
            ax.axhline(v, color="k", linestyle=":", linewidth=1.0, label=p.get("hline_label") if j == 0 else None)
        ax.set_title(p["title"], loc="left")
        ax.set_xlabel(f"{p['x_label']} [{p['x_unit']}]" if p["x_unit"] else p["x_label"])
        ax.set_ylabel(f"{p['y_label']} [{p['y_unit']}]" if p["y_unit"] else p["y_label"])
        if p.get("x_log"):
            ax.set_xscale("log")
        if p.get("y_log"):
            ax.set_yscale("log")
        if "x_lim" in p:
            ax.set_xlim(*p["x_lim"])
        if "y_lim" in p:
            ax.set_ylim(*p["y_lim"])
        if p.get("equal_axes"):
            ax.set_aspect("equal", adjustable="datalim")
        if p.get("text"):
            ax.text(0.02, 0.95, p["text"], transform=ax.transAxes, va="top", fontsize=7.5,
                    bbox={"boxstyle": "round", "fc": "white", "alpha": 0.8, "lw": 0.5})
        if p.get("legend", True) and (any(line.get("label") for line in p.get("line", [])) or p.get("hline_label")):
            ax.legend(loc="best", frameon=True)
    for k in range(len(panels), rows * cols):
        axes[k // cols][k % cols].set_visible(False)
    title = fig_spec.get("title", f"{sp['experiment']['figure']}: {sp['experiment']['title']}")
    import textwrap
    fig.suptitle("\n".join(textwrap.wrap(title + " (exohaptics)", int(w * 13))), fontsize=10)
    fig.tight_layout()
    eid = sp["experiment"]["id"]
    names = [f"{eid}.png", f"{eid}.svg"]
    fig.savefig(os.path.join(out, names[0]), dpi=130)
    fig.savefig(os.path.join(out, names[1]), metadata={"Date": None})
    plt.close(fig)
    return names
