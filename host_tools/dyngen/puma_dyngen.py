#!/usr/bin/python3
"""Closed-form, abbreviated PUMA 560 dynamics, generated the way the dissertation's Maple appendix did.

1. Craig's recursive Newton-Euler (modified DH) is run symbolically over exact rationals: every
   quantity is a polynomial in c_i = cos q_i, s_i = sin q_i, qd_i and qdd_i (SymPy's sparse
   polynomial ring over QQ, so the expansion is exact and the output byte-for-byte reproducible).
2. Each joint torque is rewritten in the harmonic basis, the equivalent of Maple's
   combine(..., trig): a sum of  coefficient * {1, qdd_j, qd_j qd_k} * cos/sin(k . q)  with k an
   integer vector. Products like s2*c3 become (sin(q2+q3) + sin(q2-q3))/2.
3. The abbreviation rule: every coefficient whose magnitude is below 0.01 is set to zero (the
   dissertation's uniform "zero tolerance"). The coefficient is the one multiplying qdd_j (an
   element of H), qd_j qd_k (j <= k, so twice the Christoffel symbol for j != k) or 1 (gravity,
   g = 9.81 folded in).
4. Reflected rotor inertia Jm G^2 (Armstrong's model) is added to the diagonal of H before the
   rule is applied; --no-motor-inertia shows what the rule does without it.
5. C++ is emitted, templated on the scalar: the harmonics are built from the six (sin, cos)
   pairs by angle addition, then H (upper triangle), C(q, qd) qd and G are sums of products.

Usage: puma_dyngen.py --out FILE [--stats] [--no-motor-inertia] [--tolerance 0.01]
"""

import argparse
import hashlib
import sys
import time
from fractions import Fraction

from sympy import QQ
from sympy.polys.rings import ring

N = 6
# ----------------------------------------------------------------------------- parameters
# The Maple appendix, as exact decimals. Mirrored in firmware/control/puma_params.hpp; the
# generated header repeats them and a unit test checks the two agree.
F = Fraction
HALF_PI = "pi/2"
DH = [  # alpha, a, d  (alpha in {0, +pi/2, -pi/2})
    (0, F("0"), F("0")),
    (-1, F("0"), F("0.2435")),
    (0, F("0.4318"), F("-0.0934")),
    (1, F("-0.0203"), F("0.4331")),
    (-1, F("0"), F("0")),
    (1, F("0"), F("0")),
]
MASS = [F("0"), F("17.4"), F("4.8"), F("0.82"), F("0.35"), F("0.63")]
INERTIA = [
    (F("0"), F("0"), F("0.35")),
    (F("0.13"), F("0.524"), F("0.539")),
    (F("0.066"), F("0.0125"), F("0.086")),
    (F("0.0018"), F("0.0018"), F("0.0013")),
    (F("0.0003"), F("0.0003"), F("0.0004")),
    (F("0.00015"), F("0.00015"), F("0.00004")),
]
COM = [
    (F("0"), F("0"), F("0")),
    (F("0.068"), F("0.006"), F("-0.016")),
    (F("0"), F("-0.07"), F("0.014")),
    (F("0"), F("0"), F("-0.019")),
    (F("0"), F("0"), F("0")),
    (F("0"), F("0"), F("0.06")),
]
GRAVITY = F("9.81")
MOTOR_J = [F("291e-6"), F("409e-6"), F("299e-6"), F("35e-6"), F("35e-6"), F("35e-6")]
GEAR = [F("-62.6111"), F("107.815"), F("-53.7063"), F("76.0364"), F("71.923"), F("76.686")]

# ----------------------------------------------------------------------------- symbolic RNE
NAMES = ([f"c{i}" for i in range(1, N + 1)] + [f"s{i}" for i in range(1, N + 1)] +
         [f"qd{i}" for i in range(1, N + 1)] + [f"qdd{i}" for i in range(1, N + 1)])
R, *GENS = ring(",".join(NAMES), QQ)
C = GENS[0:N]
S = GENS[N:2 * N]
QD = GENS[2 * N:3 * N]
QDD = GENS[3 * N:4 * N]
ZERO = R(0)


def q(x):
    return R(QQ(x.numerator, x.denominator))


def vadd(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def matvec(m, v):
    return [m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2] for r in range(3)]


def transpose(m):
    return [[m[c][r] for c in range(3)] for r in range(3)]


def link(i):
    """Rotation of frame i+1 in frame i and its origin, modified DH (alpha exactly 0 or +-90 deg)."""
    sa, (a, d) = DH[i][0], DH[i][1:]
    ca = 1 if sa == 0 else 0
    ct, st = C[i], S[i]
    rot = [[ct, -st, ZERO], [st * ca, ct * ca, R(-sa)], [st * sa, ct * sa, R(ca)]]
    pos = [q(a), q(-sa * d), q(ca * d)]
    return rot, pos


def rne_symbolic(motor_inertia):
    z = [ZERO, ZERO, R(1)]
    rots, poss = zip(*[link(i) for i in range(N)])
    w, wd, vd = [ZERO] * 3, [ZERO] * 3, [ZERO, ZERO, q(GRAVITY)]
    Fs, Ns = [], []
    for i in range(N):
        rt = transpose(rots[i])
        p = poss[i]
        w_rot = matvec(rt, w)
        w_new = vadd(w_rot, [ZERO, ZERO, QD[i]])
        wd_new = vadd(vadd(matvec(rt, wd), cross(w_rot, [ZERO, ZERO, QD[i]])), [ZERO, ZERO, QDD[i]])
        vd_new = matvec(rt, vadd(vadd(cross(wd, p), cross(w, cross(w, p))), vd))
        pc = [q(x) for x in COM[i]]
        vdc = vadd(vadd(cross(wd_new, pc), cross(w_new, cross(w_new, pc))), vd_new)
        inert = [q(x) for x in INERTIA[i]]
        Iw = [inert[k] * w_new[k] for k in range(3)]
        Iwd = [inert[k] * wd_new[k] for k in range(3)]
        Fs.append([q(MASS[i]) * x for x in vdc])
        Ns.append(vadd(Iwd, cross(w_new, Iw)))
        w, wd, vd = w_new, wd_new, vd_new
    del z
    f, n = [ZERO] * 3, [ZERO] * 3
    tau = [None] * N
    for i in range(N - 1, -1, -1):
        pc = [q(x) for x in COM[i]]
        if i < N - 1:
            f_out, n_out, p_next = matvec(rots[i + 1], f), matvec(rots[i + 1], n), poss[i + 1]
        else:
            f_out, n_out, p_next = f, n, [ZERO] * 3
        fi = vadd(f_out, Fs[i])
        ni = vadd(vadd(vadd(Ns[i], n_out), cross(pc, Fs[i])), cross(p_next, f_out))
        t = ni[2]
        if motor_inertia:
            t = t + q(MOTOR_J[i] * GEAR[i] * GEAR[i]) * QDD[i]
        tau[i] = t
        f, n = fi, ni
    return tau


# ----------------------------------------------------------------------------- harmonic basis
def canon(kind, k):
    """cos(k.q) / sin(k.q) with the first nonzero entry of k positive; returns (sign, kind, k)."""
    for x in k:
        if x != 0:
            if x > 0:
                return 1, kind, k
            neg = tuple(-y for y in k)
            return (1, kind, neg) if kind == "c" else (-1, kind, neg)
    return (1, "c", k) if kind == "c" else (0, "s", k)


def trig_mul(t1, t2):
    """Product of two harmonic sums {(kind, k): coef}."""
    out = {}
    for (ka, a), ca in t1.items():
        for (kb, b), cb in t2.items():
            s = tuple(x + y for x, y in zip(a, b))
            d = tuple(x - y for x, y in zip(a, b))
            c = ca * cb / 2
            if ka == "c" and kb == "c":
                terms = [("c", d, c), ("c", s, c)]
            elif ka == "s" and kb == "s":
                terms = [("c", d, c), ("c", s, -c)]
            elif ka == "s" and kb == "c":
                terms = [("s", s, c), ("s", d, c)]
            else:  # cos a sin b
                terms = [("s", s, c), ("s", d, -c)]
            for kind, k, cc in terms:
                sign, kind, k = canon(kind, k)
                if sign == 0:
                    continue
                key = (kind, k)
                out[key] = out.get(key, 0) + sign * cc
    return {k: v for k, v in out.items() if v != 0}


UNIT = {}
for _j in range(N):
    e = tuple(1 if i == _j else 0 for i in range(N))
    UNIT[("c", _j)] = {("c", e): Fraction(1)}
    UNIT[("s", _j)] = {("s", e): Fraction(1)}
ONE = {("c", (0,) * N): Fraction(1)}
_trig_cache = {}


def trig_of(cexp, sexp):
    key = (cexp, sexp)
    if key in _trig_cache:
        return _trig_cache[key]
    t = ONE
    for j in range(N):
        for _ in range(cexp[j]):
            t = trig_mul(t, UNIT[("c", j)])
        for _ in range(sexp[j]):
            t = trig_mul(t, UNIT[("s", j)])
    _trig_cache[key] = t
    return t


def to_harmonics(poly):
    """{(rate monomial, kind, k): Fraction}; rate monomial = exponents of (qd1..6, qdd1..6)."""
    out = {}
    for mono, coef in poly.terms():
        cexp, sexp, rate = mono[0:N], mono[N:2 * N], mono[2 * N:]
        cf = Fraction(int(coef.numerator), int(coef.denominator))
        for (kind, k), tc in trig_of(cexp, sexp).items():
            key = (rate, kind, k)
            out[key] = out.get(key, 0) + cf * tc
    return {k: v for k, v in out.items() if v != 0}


def classify(rate):
    """('G',), ('H', j) or ('C', j, k) for a rate monomial."""
    qd, qdd = rate[:N], rate[N:]
    if sum(qdd) == 1 and sum(qd) == 0:
        return ("H", qdd.index(1))
    if sum(qdd) == 0 and sum(qd) == 2:
        idx = [i for i in range(N) for _ in range(qd[i])]
        return ("C", idx[0], idx[1])
    if sum(rate) == 0:
        return ("G",)
    raise ValueError(f"unexpected rate monomial {rate}")


def derive(motor_inertia):
    taus = rne_symbolic(motor_inertia)
    return [to_harmonics(t) for t in taus]


def abbreviate(model, tol):
    return [{k: v for k, v in tau.items() if abs(v) >= tol} for tau in model]


def count(model):
    counts = {"H": 0, "C": 0, "G": 0}
    for tau in model:
        for (rate, _kind, _k) in tau:
            counts[classify(rate)[0]] += 1
    counts["total"] = sum(counts.values())
    return counts


# ----------------------------------------------------------------------------- C++ emission
def fmt(x):
    return repr(float(x))


def harmonic_name(kind, k):
    if sum(abs(v) for v in k) == 0:
        return None
    parts = []
    for i, v in enumerate(k):
        if v:
            parts.append(("m" if v < 0 else "") + (str(abs(v)) if abs(v) != 1 else "") + f"q{i + 1}")
    return kind + "_" + "_".join(parts)


def emit_trig_table(needed):
    """Lines computing every needed canonical (cos, sin) harmonic by angle addition."""
    have = set()
    lines = []

    def ref(kind, k):
        sign, kind2, kc = canon(kind, k)
        name = harmonic_name(kind2, kc)
        return ("-" if sign < 0 else "") + name

    def ensure(k):
        if k in have:
            return
        nz = [i for i, v in enumerate(k) if v != 0]
        if len(nz) == 1 and abs(k[nz[0]]) == 1:
            j = nz[0]
            lines.append(f"  const T {harmonic_name('c', k)} = c[{j}];")
            lines.append(f"  const T {harmonic_name('s', k)} = s[{j}];")
            have.add(k)
            return
        j = nz[-1]
        step = 1 if k[j] > 0 else -1
        parent = list(k)
        parent[j] -= step
        parent = tuple(parent)
        _, _, pc = canon("c", parent)
        ensure(pc)
        cp, sp = ref("c", parent), ref("s", parent)
        # cos(p + b) = cp cb - sp sb ; sin(p + b) = sp cb + cp sb with b = step * q_j
        if step > 0:
            lines.append(f"  const T {harmonic_name('c', k)} = {cp} * c[{j}] - {sp} * s[{j}];".replace("- -", "+ "))
            lines.append(f"  const T {harmonic_name('s', k)} = {sp} * c[{j}] + {cp} * s[{j}];".replace("+ -", "- "))
        else:
            lines.append(f"  const T {harmonic_name('c', k)} = {cp} * c[{j}] + {sp} * s[{j}];".replace("+ -", "- "))
            lines.append(f"  const T {harmonic_name('s', k)} = {sp} * c[{j}] - {cp} * s[{j}];".replace("- -", "+ "))
        have.add(k)

    for k in sorted(needed, key=lambda k: (sum(abs(v) for v in k), k)):
        ensure(k)
    return lines, have


def fix_leading(expr):
    return expr.replace("(-", "(-").replace("- -", "+ ").replace("+ -", "- ")


def sum_expr(terms):
    """terms: sorted list of ((kind, k), coef) -> a C++ sum."""
    parts = []
    for (kind, k), coef in terms:
        name = harmonic_name(kind, k)
        cst = f"K<T>({fmt(coef)})"
        parts.append(cst if name is None else f"{cst} * {name}")
    if not parts:
        return "T(0)"
    return " +\n      ".join(parts)


def emit_cpp(model, tol, motor_inertia, stats_full, stats_abbr, ops):
    needed = set()
    for tau in model:
        for (rate, kind, k) in tau:
            if any(k):
                needed.add(k)
    trig_lines, have = emit_trig_table(needed)
    used_trig = len(have)

    H = {}
    Cq = {}
    G = {}
    for i, tau in enumerate(model):
        for (rate, kind, k), v in tau.items():
            cls = classify(rate)
            if cls[0] == "H":
                H.setdefault((i, cls[1]), []).append(((kind, k), v))
            elif cls[0] == "C":
                Cq.setdefault(i, {}).setdefault((cls[1], cls[2]), []).append(((kind, k), v))
            else:
                G.setdefault(i, []).append(((kind, k), v))

    def key_sort(lst):
        return sorted(lst, key=lambda t: (t[0][0], t[0][1]))

    out = []
    w = out.append
    w("// GENERATED by host_tools/dyngen/puma_dyngen.py (`make dyngen`). Do not edit: a test fails when")
    w("// this file differs from the generator's output (`make check-generated`).")
    w("//")
    w("// Abbreviated closed-form dynamics of the PUMA 560 (dissertation appendix parameters, Craig's")
    w("// modified DH), tau = H(q) qdd + C(q, qd) qd + G(q), harmonic basis, every coefficient with")
    w(f"// |c| < {fmt(tol)} set to zero. Reflected rotor inertia on the diagonal of H: "
      f"{'yes' if motor_inertia else 'no'}.")
    w(f"// Terms (coefficient x harmonic) before -> after the rule: H {stats_full['H']} -> {stats_abbr['H']}, "
      f"C {stats_full['C']} -> {stats_abbr['C']}, G {stats_full['G']} -> {stats_abbr['G']}, "
      f"total {stats_full['total']} -> {stats_abbr['total']}.")
    w(f"// Harmonics evaluated: {used_trig} (cos, sin) pairs. Multiplications: {ops['mul']}, additions: {ops['add']}.")
    w("// Templated on the scalar T: needs T + T, T - T, T * T, unary -, and K<T>(double) (puma_scalar.hpp).")
    w("#pragma once")
    w("#include \"firmware/control/puma_scalar.hpp\"")
    w("")
    w("namespace exo::control::puma::abbrev {")
    w("")
    w("// The parameters this file was generated from (checked against puma_params.hpp by a test).")
    w("inline constexpr double kGenMass_kg[6] = {" + ", ".join(fmt(m) for m in MASS) + "};")
    w("inline constexpr double kGenDh[6][3] = {" + ", ".join(
        "{" + ", ".join([fmt(F(r[0]) * F(1, 1)), fmt(r[1]), fmt(r[2])]) + "}" for r in DH) + "};  // alpha/(pi/2), a, d")
    w("inline constexpr double kGenInertia_kgm2[6][3] = {" + ", ".join(
        "{" + ", ".join(fmt(x) for x in r) + "}" for r in INERTIA) + "};")
    w("inline constexpr double kGenCom_m[6][3] = {" + ", ".join(
        "{" + ", ".join(fmt(x) for x in r) + "}" for r in COM) + "};")
    w(f"inline constexpr double kGenTolerance = {fmt(tol)};")
    w(f"inline constexpr bool kGenMotorInertia = {'true' if motor_inertia else 'false'};")
    w(f"inline constexpr int kTermsBefore = {stats_full['total']};")
    w(f"inline constexpr int kTermsAfter = {stats_abbr['total']};")
    w("")
    w("// The (cos, sin) harmonics of the joint angles, from s[i] = sin q_i, c[i] = cos q_i.")
    w("template <class T>")
    w("struct Harmonics {")
    names = []
    for k in sorted(have, key=lambda k: (sum(abs(v) for v in k), k)):
        names += [harmonic_name("c", k), harmonic_name("s", k)]
    for nm in names:
        w(f"  T {nm};")
    w("};")
    w("")
    w("template <class T>")
    w("inline Harmonics<T> harmonics(const T (&s)[6], const T (&c)[6]) {")
    w("  (void)s;")
    w("  (void)c;")
    body = [ln for ln in trig_lines]
    for ln in body:
        w(ln)
    w("  return Harmonics<T>{" + ", ".join(names) + "};")
    w("}")
    w("")

    def unpack(used):
        for nm in names:
            if nm in used:
                w(f"  const T& {nm} = h.{nm};")

    def used_names(exprs):
        s = set()
        for e in exprs:
            for nm in names:
                if nm in e.replace("(", " ").replace(")", " ").replace(";", " ").split():
                    s.add(nm)
        return s

    # Gravity
    g_exprs = [sum_expr(key_sort(G.get(i, []))) for i in range(N)]
    w("// G(q) [N m].")
    w("template <class T>")
    w("inline void gravity(const Harmonics<T>& h, T (&g)[6]) {")
    w("  (void)h;")
    unpack(used_names(g_exprs))
    for i in range(N):
        w(f"  g[{i}] = {g_exprs[i]};")
    w("}")
    w("")
    # Mass matrix (upper triangle, mirrored)
    h_exprs = {}
    for i in range(N):
        for j in range(i, N):
            # H is symmetric; the RNE gives both (i, j) and (j, i) identically.
            h_exprs[(i, j)] = sum_expr(key_sort(H.get((i, j), [])))
    w("// H(q) [kg m^2], symmetric.")
    w("template <class T>")
    w("inline void mass_matrix(const Harmonics<T>& h, T (&H)[6][6]) {")
    w("  (void)h;")
    unpack(used_names(h_exprs.values()))
    for (i, j), e in sorted(h_exprs.items()):
        w(f"  H[{i}][{j}] = {e};")
        if i != j:
            w(f"  H[{j}][{i}] = H[{i}][{j}];")
    w("}")
    w("")
    # Coriolis
    c_parts = {}
    for i in range(N):
        parts = []
        for (j, k), terms in sorted(Cq.get(i, {}).items()):
            parts.append(f"(qd[{j}] * qd[{k}]) * ({sum_expr(key_sort(terms))})")
        c_parts[i] = " +\n      ".join(parts) if parts else "T(0)"
    w("// C(q, qd) qd [N m].")
    w("template <class T>")
    w("inline void coriolis(const Harmonics<T>& h, const T (&qd)[6], T (&cqd)[6]) {")
    w("  (void)h;")
    w("  (void)qd;")
    unpack(used_names(c_parts.values()))
    for i in range(N):
        w(f"  cqd[{i}] = {c_parts[i]};")
    w("}")
    w("")
    w("// tau = H qdd + C qd + G [N m].")
    w("template <class T>")
    w("inline void torque(const T (&s)[6], const T (&c)[6], const T (&qd)[6], const T (&qdd)[6], T (&tau)[6]) {")
    w("  const Harmonics<T> h = harmonics(s, c);")
    w("  T H[6][6];")
    w("  T cqd[6];")
    w("  T g[6];")
    w("  mass_matrix(h, H);")
    w("  coriolis(h, qd, cqd);")
    w("  gravity(h, g);")
    w("  for (int i = 0; i < 6; ++i) {")
    w("    T acc = cqd[i] + g[i];")
    w("    for (int j = 0; j < 6; ++j) acc = acc + H[i][j] * qdd[j];")
    w("    tau[i] = acc;")
    w("  }")
    w("}")
    w("")
    w("}  // namespace exo::control::puma::abbrev")
    return "\n".join(out) + "\n"


def op_counts(model):
    """Multiplications/additions of the emitted evaluation (trig table + sums + H qdd)."""
    needed = set()
    mul = add = 0
    for tau in model:
        for (rate, kind, k) in tau:
            if any(k):
                needed.add(k)
    _, have = emit_trig_table(needed)
    singles = sum(1 for k in have if sum(abs(v) for v in k) == 1)
    mul += 4 * (len(have) - singles)
    add += 2 * (len(have) - singles)
    cgroups = set()
    for i, tau in enumerate(model):
        for (rate, kind, k), v in tau.items():
            cls = classify(rate)
            if cls[0] == "H" and cls[1] < i:
                continue  # mirrored
            mul += 0 if not any(k) else 1
            add += 1
            if cls[0] == "C":
                cgroups.add((i, cls[1], cls[2]))
    mul += 2 * len(cgroups) + 36
    add += 36
    return {"mul": mul, "add": add}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", help="header to write")
    ap.add_argument("--tolerance", type=str, default="0.01")
    ap.add_argument("--no-motor-inertia", action="store_true")
    ap.add_argument("--stats", action="store_true", help="print term counts to stderr")
    args = ap.parse_args()
    t0 = time.time()
    tol = Fraction(args.tolerance)
    motor = not args.no_motor_inertia
    full = derive(motor)
    abbr = abbreviate(full, tol)
    sf, sa = count(full), count(abbr)
    text = emit_cpp(abbr, tol, motor, sf, sa, op_counts(abbr))
    if args.stats:
        print(f"motor inertia {motor}, tolerance {float(tol)}: terms before {sf}, after {sa}; "
              f"ops {op_counts(abbr)}; full-model ops {op_counts(full)}; "
              f"{time.time() - t0:.1f} s", file=sys.stderr)
        for i, tau in enumerate(full):
            hs = [(rate, kind, k) for (rate, kind, k) in tau if classify(rate) == ("H", i)]
            kept = [x for x in hs if x in abbr[i]]
            print(f"  H{i + 1}{i + 1}: {len(hs)} terms, {len(kept)} kept, constant part "
                  f"{float(tau.get(((0,) * 6 + tuple(1 if j == i else 0 for j in range(6)), 'c', (0,) * 6), 0)):.6g}",
                  file=sys.stderr)
    if args.out:
        with open(args.out, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
