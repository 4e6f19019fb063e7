#!/usr/bin/python3
"""docs/frames.png: the rig's kinematic chain at the haptics working pose (issue 12, docs/control.md).

world <- PUMA joints <- frame 6 (the wrist centre: F/T sensor and grip) <- frame E (the exoskeleton
on the flange, its origin the knuckle) <- the linkage's arc, the yoke and the coil; the rendered
axis a and eq. 5.1's three terms. The numbers are read from the sources, not typed here:
firmware/control/puma_params.hpp (DH rows, the payload's centre of mass) and firmware/rig/rig.hpp,
firmware/rig/exo_geometry.hpp (the mounting transform, the coil radius).

Usage: draw_frames.py [--out FILE] [--check FILE]   (--check: exit 1 when FILE differs)
The PNG is byte-for-byte reproducible with one matplotlib (Agg, no metadata); `make frames` writes it.
"""

import argparse
import io
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
POSE = [0.0, 0.3, -0.3, 0.0, 0.6, 0.0]  # the haptics scenarios' start pose (q2 + q3 + q5 = 0.6 rad)


def read(rel):
    with open(os.path.join(ROOT, rel), encoding="utf-8") as f:
        return f.read()


def numbers(text, name):
    """The numbers of `inline constexpr ... name{...};` (a flat initializer)."""
    m = re.search(name + r"\s*\{([^;]*)\};", text)
    if not m:
        sys.exit(f"draw_frames: {name} not found")
    return [float(x) for x in re.findall(r"-?\d+\.?\d*(?:e-?\d+)?", m.group(1))]


def dh_rows(text):
    m = re.search(r"kDh\{\{(.*?)\}\};", text, re.S)
    rows = []
    for r in re.findall(r"\{([^{}]*)\}", m.group(1)):
        parts = [p.strip() for p in r.split(",")]
        alpha = {"0.0": 0.0, "-kPi / 2": -math.pi / 2, "kPi / 2": math.pi / 2}[parts[0]]
        rows.append((alpha, float(parts[1]), float(parts[2])))
    return rows


def mat(a, b):
    return [[sum(a[r][k] * b[k][c] for k in range(3)) for c in range(3)] for r in range(3)]


def vec(a, v):
    return [sum(a[r][k] * v[k] for k in range(3)) for r in range(3)]


def add(a, b):
    return [x + y for x, y in zip(a, b)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out")
    ap.add_argument("--check")
    args = ap.parse_args()
    params, rig, geo = read("firmware/control/puma_params.hpp"), read("firmware/rig/rig.hpp"), read(
        "firmware/rig/exo_geometry.hpp")
    dh = dh_rows(params)
    payload_z = numbers(params, r"kExoPayload")[3]  # mass, com x, y, z, inertia
    knuckle = numbers(rig, r"kExoKnuckleInFrame6M")
    e = numbers(rig, r"kExoMountRot6E")
    E = [e[0:3], e[3:6], e[6:9]]
    r_coil = float(re.search(r"kExoCoilRadiusM\s*=\s*([0-9.]+)", geo).group(1))

    # Forward kinematics (Craig's modified DH): the frame origins and frame 6.
    R = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    p = [0.0, 0.0, 0.0]
    origins = [p]
    for (al, a, d), t in zip(dh, POSE):
        ca, sa, ct, st = math.cos(al), math.sin(al), math.cos(t), math.sin(t)
        Ri = [[ct, -st, 0], [st * ca, ct * ca, -sa], [st * sa, ct * sa, ca]]
        p = add(p, vec(R, [a, -sa * d, ca * d]))
        R = mat(R, Ri)
        origins.append(p)
    p6, R6 = p, R
    RE = mat(R6, E)
    k_w = add(p6, vec(R6, knuckle))

    def arc_point(arc):
        ang = arc / r_coil
        return add(k_w, vec(RE, [r_coil * math.cos(ang), r_coil * math.sin(ang), 0.0]))

    coil = arc_point(0.0)
    axis = vec(RE, [0.0, 1.0, 0.0])
    com = add(p6, vec(R6, [0.0, 0.0, payload_z]))

    plt.rcParams.update({"font.size": 8, "svg.hashsalt": "exohaptics"})
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 5), dpi=100, gridspec_kw={"width_ratios": [1, 1.2]})
    xs = [o[0] for o in origins]
    zs = [o[2] for o in origins]

    def triad(ax, o, Rm, length, names, cols=(0, 2)):
        for c, nm, colr in zip(cols, names, ("tab:red", "tab:blue")):
            d = [Rm[0][c], Rm[1][c], Rm[2][c]]
            ax.annotate("", xy=(o[0] + length * d[0], o[2] + length * d[2]), xytext=(o[0], o[2]),
                        arrowprops=dict(arrowstyle="->", color=colr, lw=1.2))
            ax.text(o[0] + 1.1 * length * d[0], o[2] + 1.1 * length * d[2], nm, color=colr)

    # Left: the whole arm, side view (base x-z).
    ax1.plot(xs, zs, "-o", color="0.3", lw=2, ms=3)
    for i, o in enumerate(origins[1:], 1):
        if i in (2, 3, 4):
            ax1.text(o[0] + 0.01, o[2] - 0.03, f"{i}", color="0.3")
    triad(ax1, [0, 0, 0], [[1, 0, 0], [0, 1, 0], [0, 0, 1]], 0.12, ("x0", "z0"))
    triad(ax1, p6, R6, 0.06, ("x6", "z6"))
    ax1.plot([p6[0], k_w[0]], [p6[2], k_w[2]], "-", color="tab:green", lw=2)
    ax1.plot(coil[0], coil[2], "o", color="tab:orange", ms=5)
    ax1.set_title(f"PUMA 560 at q = {tuple(POSE)} rad (base x-z plane)")
    ax1.set_xlabel("base x [m]")
    ax1.set_ylabel("base z [m]")
    ax1.set_aspect("equal")
    ax1.grid(True, color="0.9")

    # Right: the flange, the exoskeleton and eq. 5.1's frame.
    ax2.plot(xs[-3:], zs[-3:], "-o", color="0.3", lw=2, ms=3)
    triad(ax2, p6, R6, 0.04, ("x6", "z6"))
    ax2.text(p6[0] - 0.01, p6[2] - 0.045, "frame 6: wrist centre,\nF/T sensor and grip (palm)", ha="left")
    ax2.plot([p6[0], k_w[0]], [p6[2], k_w[2]], "-", color="tab:green", lw=2, label="mounting transform (rig.hpp)")
    triad(ax2, k_w, RE, 0.03, ("x_E", "y_E"), cols=(0, 1))
    ax2.text(k_w[0] - 0.004, k_w[2] - 0.016, "E: knuckle\n(virtual pivot)", ha="right")
    arc = [arc_point(s) for s in [i * 0.002 - 0.03 for i in range(31)]]
    ax2.plot([a[0] for a in arc], [a[2] for a in arc], "--", color="tab:orange", lw=1,
             label=f"the coil's arc, r = {r_coil} m")
    ax2.plot(coil[0], coil[2], "o", color="tab:orange", ms=6, label="coil and yoke at home")
    ax2.plot(com[0], com[2], "s", color="tab:purple", ms=5, label="payload centre of mass (1.3 kg)")
    ax2.annotate("", xy=(coil[0] + 0.035 * axis[0], coil[2] + 0.035 * axis[2]),
                 xytext=(coil[0] - 0.01 * axis[0], coil[2] - 0.01 * axis[2]),
                 arrowprops=dict(arrowstyle="->", color="k", lw=1.5))
    ax2.text(coil[0] + 0.004, coil[2] + 0.03, "rendered axis a\n(fixed in the world; y0 at the\ncoil's home at start)")
    ax2.text(0.02, 0.03, "eq. 5.1:  y = y_puma + y_exo + e_PSD\n"
             "y_puma = a . (p6 + R6 c_home) - y0\ny_exo = a . R6 (c(theta1) - c_home)\n"
             "e_PSD = (a . R6 t(theta1)) e", transform=ax2.transAxes, family="monospace",
             bbox=dict(facecolor="white", edgecolor="0.7"))
    ax2.set_xlim(p6[0] - 0.05, coil[0] + 0.09)
    ax2.set_ylim(p6[2] - 0.09, coil[2] + 0.07)
    ax2.set_aspect("equal")
    ax2.grid(True, color="0.9")
    ax2.set_title("the exoskeleton on the flange (base x-z plane)")
    ax2.set_xlabel("base x [m]")
    ax2.legend(loc="lower right", fontsize=7)
    fig.tight_layout()

    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    data = buf.getvalue()
    if args.out:
        with open(args.out, "wb") as f:
            f.write(data)
    if args.check:
        with open(args.check, "rb") as f:
            if f.read() != data:
                print(f"frames: {args.check} is STALE; run `make frames`")
                return 1
        print(f"frames: {os.path.relpath(args.check, ROOT)} is up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
