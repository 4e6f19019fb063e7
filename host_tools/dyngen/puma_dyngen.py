#!/usr/bin/python3
"""Closed-form, abbreviated PUMA 560 dynamics, generated the way the dissertation's Maple appendix did.

1. Craig's recursive Newton-Euler (modified DH) is run symbolically over exact rationals: every
   quantity is a polynomial in c_i = cos q_i, s_i = sin q_i, qd_i and qdd_i (SymPy's sparse
   polynomial ring over QQ, so the expansion is exact and the output byte-for-byte reproducible).
2. Each joint torque is rewritten in the product basis: a sum of coefficient * {1, qdd_j,
   qd_j qd_k} * a product of powers of c1, s1, c2, s2, c23, s23, c4 .. s6 (q2 + q3 as one angle,
   Armstrong's S23/C23), with s^2 = 1 - c^2 applied until no sine is squared: a unique form.
   (Expanding products into harmonics first, as Maple's combine(..., trig) does, splits a product
   term into pieces that each fall under the threshold and are deleted.)
3. The abbreviation rule: every coefficient whose magnitude is below 0.01 is set to zero (the
   dissertation's uniform "zero tolerance"). The coefficient is the one multiplying qdd_j (an
   element of H), qd_j qd_k (j <= k, so twice the Christoffel symbol for j != k) or 1 (gravity,
   g = 9.81 folded in).
4. Reflected rotor inertia Jm G^2 (Armstrong's model) is added to the diagonal of H before the
   rule is applied; --no-motor-inertia shows what the rule does without it. The exoskeleton's
   1.3 kg is merged into link 6 (the rig's arm); --no-payload gives the bare arm.
5. C++ is emitted, templated on the scalar: c23, s23 by angle addition, then H (upper triangle),
   C(q, qd) qd and G, each sum factored over the variables (multivariate Horner).

Usage: puma_dyngen.py --out FILE [--stats] [--no-motor-inertia] [--no-payload] [--tolerance 0.01]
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
# The payload: the exoskeleton on the flange (puma_params.hpp kExoPayload [A]), merged into link 6
# (both centres on z6, so the merged inertia stays diagonal). --no-payload: the bare arm.
PAYLOAD_MASS = F("1.3")
PAYLOAD_COM_Z = F("0.08")
PAYLOAD_INERTIA = (F("0.0023"), F("0.0023"), F("0.0031"))


def with_payload(mass, com, inertia):
    m6, c6 = mass[5], com[5][2]
    m = m6 + PAYLOAD_MASS
    c = (m6 * c6 + PAYLOAD_MASS * PAYLOAD_COM_Z) / m
    shift = m6 * (c6 - c) ** 2 + PAYLOAD_MASS * (PAYLOAD_COM_Z - c) ** 2
    i6 = inertia[5]
    return (mass[:5] + [m], com[:5] + [(F(0), F(0), c)],
            inertia[:5] + [(i6[0] + PAYLOAD_INERTIA[0] + shift, i6[1] + PAYLOAD_INERTIA[1] + shift,
                            i6[2] + PAYLOAD_INERTIA[2])])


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


# ----------------------------------------------------------------------------- product basis
# The trigonometric variables: (cos, sin) of q1, q2, q2 + q3 (one angle, as Armstrong writes S23,
# C23: joints 2 and 3 have parallel axes), q4, q5, q6. A term is coefficient * {1, qdd_j, qd_j qd_k}
# * a product of powers of these, reduced so that no sine appears squared (s^2 = 1 - c^2): a unique
# form, so the rule below sees each product term whole.
TRIG = ["c1", "s1", "c2", "s2", "c23", "s23", "c4", "s4", "c5", "s5", "c6", "s6"]
NT = len(TRIG)


def _unit(i):
    return tuple(1 if j == i else 0 for j in range(NT))


def tmul(a, b):
    out = {}
    for ea, ca in a.items():
        for eb, cb in b.items():
            e = tuple(x + y for x, y in zip(ea, eb))
            out[e] = out.get(e, 0) + ca * cb
    return {k: v for k, v in out.items() if v != 0}


T_ONE = {(0,) * NT: Fraction(1)}
# q3 = (q2 + q3) - q2: c3 = c23 c2 + s23 s2, s3 = s23 c2 - c23 s2.
def _pair(i, j):
    return tuple(a + b for a, b in zip(_unit(i), _unit(j)))


T_C3 = {_pair(4, 2): Fraction(1), _pair(5, 3): Fraction(1)}
T_S3 = {_pair(5, 2): Fraction(1), _pair(4, 3): Fraction(-1)}
# ring index of c_i / s_i -> TRIG index (joint 3 goes through T_C3 / T_S3)
C_IDX = {0: 0, 1: 2, 3: 6, 4: 8, 5: 10}
S_IDX = {0: 1, 1: 3, 3: 7, 4: 9, 5: 11}


def reduce_sines(poly):
    """s^2 -> 1 - c^2 for each (c, s) pair, until every sine has degree <= 1."""
    out = {}
    todo = list(poly.items())
    while todo:
        e, c = todo.pop()
        for pair in range(0, NT, 2):
            if e[pair + 1] >= 2:
                e1 = list(e)
                e1[pair + 1] -= 2
                e2 = list(e1)
                e2[pair] += 2
                todo.append((tuple(e1), c))
                todo.append((tuple(e2), -c))
                break
        else:
            out[e] = out.get(e, 0) + c
    return {k: v for k, v in out.items() if v != 0}


_trig_cache = {}


def trig_of(cexp, sexp):
    key = (cexp, sexp)
    if key in _trig_cache:
        return _trig_cache[key]
    t = T_ONE
    for j in range(N):
        for _ in range(cexp[j]):
            t = tmul(t, T_C3 if j == 2 else {_unit(C_IDX[j]): Fraction(1)})
        for _ in range(sexp[j]):
            t = tmul(t, T_S3 if j == 2 else {_unit(S_IDX[j]): Fraction(1)})
    t = reduce_sines(t)
    _trig_cache[key] = t
    return t


def to_products(poly):
    """{(rate monomial, trig exponents): Fraction}; rate monomial = exponents of (qd1..6, qdd1..6)."""
    out = {}
    for mono, coef in poly.terms():
        cexp, sexp, rate = mono[0:N], mono[N:2 * N], mono[2 * N:]
        cf = Fraction(int(coef.numerator), int(coef.denominator))
        for e, tc in trig_of(cexp, sexp).items():
            key = (rate, e)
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
    return [to_products(t) for t in taus]


def abbreviate(model, tol):
    return [{k: v for k, v in tau.items() if abs(v) >= tol} for tau in model]


def count(model):
    counts = {"H": 0, "C": 0, "G": 0}
    for tau in model:
        for (rate, _e) in tau:
            counts[classify(rate)[0]] += 1
    counts["total"] = sum(counts.values())
    return counts


# ----------------------------------------------------------------------------- C++ emission
def fmt(x):
    return repr(float(x))


# The single variables from the arrays s[i] = sin q_{i+1}, c[i] = cos q_{i+1} (c23, s23 by angle addition).
VAR_EXPR = {"c1": "c[0]", "s1": "s[0]", "c2": "c[1]", "s2": "s[1]", "c4": "c[3]", "s4": "s[3]",
            "c5": "c[4]", "s5": "s[4]", "c6": "c[5]", "s6": "s[5]"}


def var_name(i):
    nm = TRIG[i]
    return nm if nm in ("c23", "s23") else VAR_EXPR[nm]


def factored(terms):
    """terms: list of (trig exponents, coef) -> (C++ expression, multiplications). Multivariate
    Horner: the variable in most terms is factored out, recursively (fewer multiplications, and
    no table of products)."""
    terms = sorted(terms, key=lambda t: (sum(t[0]), t[0]))
    if not terms:
        return "T(0)", 0
    counts = [sum(1 for e, _ in terms if e[i]) for i in range(NT)]
    best = max(range(NT), key=lambda i: (counts[i], -i))
    if counts[best] <= 1:
        parts, mul = [], 0
        for e, coef in terms:
            f = [var_name(i) for i, v in enumerate(e) for _ in range(v)]
            parts.append(" * ".join([f"K<T>({fmt(coef)})"] + f))
            mul += len(f)
        return " + ".join(parts), mul
    inner = [(tuple(v - (1 if i == best else 0) for i, v in enumerate(e)), c) for e, c in terms if e[best]]
    rest = [(e, c) for e, c in terms if not e[best]]
    ie, im = factored(inner)
    expr = f"{var_name(best)} * ({ie})"
    mul = im + 1
    if rest:
        re_, rm = factored(rest)
        expr = f"{expr} + {re_}"
        mul += rm
    return expr, mul


def sum_expr(terms, ref=None):
    return factored(terms)[0]


def emit_cpp(model, tol, motor_inertia, payload, stats_full, stats_abbr, ops):
    ref = None
    H = {}
    Cq = {}
    G = {}
    for i, tau in enumerate(model):
        for (rate, e), v in tau.items():
            cls = classify(rate)
            if cls[0] == "H":
                H.setdefault((i, cls[1]), []).append((e, v))
            elif cls[0] == "C":
                Cq.setdefault(i, {}).setdefault((cls[1], cls[2]), []).append((e, v))
            else:
                G.setdefault(i, []).append((e, v))

    def key_sort(lst):
        return sorted(lst, key=lambda t: (sum(t[0]), t[0]))

    out = []
    w = out.append
    w("// GENERATED by host_tools/dyngen/puma_dyngen.py (`make dyngen`). Do not edit: a test fails when")
    w("// this file differs from the generator's output (`make check-generated`).")
    w("//")
    w("// Abbreviated closed-form dynamics of the PUMA 560 (dissertation appendix parameters, Craig's")
    w("// modified DH), tau = H(q) qdd + C(q, qd) qd + G(q), product basis (products of powers of")
    w("// cos/sin of q1, q2, q2+q3, q4, q5, q6, no sine squared), every coefficient with")
    w(f"// |c| < {fmt(tol)} set to zero. Reflected rotor inertia on the diagonal of H: "
      f"{'yes' if motor_inertia else 'no'}. Exoskeleton payload on link 6: {'yes' if payload else 'no'}.")
    w(f"// Terms (coefficient x product) before -> after the rule: H {stats_full['H']} -> {stats_abbr['H']}, "
      f"C {stats_full['C']} -> {stats_abbr['C']}, G {stats_full['G']} -> {stats_abbr['G']}, "
      f"total {stats_full['total']} -> {stats_abbr['total']}.")
    w(f"// Sums factored over cos/sin (multivariate Horner). Multiplications: {ops['mul']}, additions: {ops['add']}.")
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
    w(f"inline constexpr bool kGenPayload = {'true' if payload else 'false'};")
    w(f"inline constexpr int kTermsBefore = {stats_full['total']};")
    w(f"inline constexpr int kTermsAfter = {stats_abbr['total']};")
    w("")
    w("// The joint angles' sines and cosines, and those of q2 + q3, from s[i] = sin q_i, c[i] = cos q_i.")
    w("template <class T>")
    w("struct TrigTerms {")
    w("  T s[6];")
    w("  T c[6];")
    w("  T c23;")
    w("  T s23;")
    w("};")
    w("")
    w("template <class T>")
    w("inline TrigTerms<T> trig_terms(const T (&s)[6], const T (&c)[6]) {")
    w("  return TrigTerms<T>{{s[0], s[1], s[2], s[3], s[4], s[5]}, {c[0], c[1], c[2], c[3], c[4], c[5]},")
    w("                      c[1] * c[2] - s[1] * s[2], s[1] * c[2] + c[1] * s[2]};")
    w("}")
    w("")

    def unpack(exprs):
        text = " ".join(exprs)
        if any(f"c[{i}]" in text for i in range(6)):
            w("  const auto& c = h.c;")
        if any(f"s[{i}]" in text for i in range(6)):
            w("  const auto& s = h.s;")
        toks = set(text.replace("(", " ").replace(")", " ").replace("*", " ").replace("+", " ").split())
        for nm in ("c23", "s23"):
            if nm in toks:
                w(f"  const T& {nm} = h.{nm};")

    g_exprs = [sum_expr(key_sort(G.get(i, [])), ref) for i in range(N)]
    w("// G(q) [N m].")
    w("template <class T>")
    w("inline void gravity(const TrigTerms<T>& h, T (&g)[6]) {")
    w("  (void)h;")
    unpack(g_exprs)
    # Each result into a local, then written by pairs (store_pair, puma_scalar.hpp): the callers
    # read them back by pairs.
    for i in range(N):
        w(f"  const T g{i} = {g_exprs[i]};")
    for i in range(0, N, 2):
        w(f"  store_pair(g, {i}, g{i}, g{i + 1});")
    w("}")
    w("")
    h_exprs = {}
    for i in range(N):
        for j in range(i, N):
            # H is symmetric; the RNE gives both (i, j) and (j, i) identically.
            h_exprs[(i, j)] = sum_expr(key_sort(H.get((i, j), [])), ref)
    w("// H(q) [kg m^2], symmetric.")
    w("template <class T>")
    w("inline void mass_matrix(const TrigTerms<T>& h, T (&H)[6][6]) {")
    w("  (void)h;")
    unpack(list(h_exprs.values()))
    for (i, j), e in sorted(h_exprs.items()):
        w(f"  H[{i}][{j}] = {e};")
        if i != j:
            w(f"  H[{j}][{i}] = H[{i}][{j}];")
    w("}")
    w("")
    # C(q, qd) qd as a quadratic form: the coefficient of each qd_j qd_k of each row (a function of
    # q alone) in k[], each row's pairs in order; coriolis() applies them to qd term for term. Rows
    # 2r and 2r + 1 side by side: their m-th coefficients at k[b + 2m], k[b + 2m + 1] (b even) for
    # the terms both rows have, then the longer row's rest, so that the double version sums the two
    # rows as one SSE2 pair (each lane its row's sum in its order: the same bits).
    row_terms = {i: [(j, kk, sum_expr(key_sort(terms), ref)) for (j, kk), terms in sorted(Cq.get(i, {}).items())]
                 for i in range(N)}
    slots, c_rows, pair_rows = [], {}, []  # slots: the coefficient expression of each k[n]
    for r in range(0, N, 2):
        if len(slots) % 2:
            slots.append("T(0)")  # keeps each row pair's coefficients 16-byte aligned
        base = len(slots)
        ra, rb = row_terms[r], row_terms[r + 1]
        both = min(len(ra), len(rb))
        for m in range(both):
            for i, rt in ((r, ra), (r + 1, rb)):
                c_rows.setdefault(i, []).append((rt[m][0], rt[m][1], len(slots)))
                slots.append(rt[m][2])
        for i, rt in ((r, ra), (r + 1, rb)):
            for j, kk, e in rt[both:]:
                c_rows.setdefault(i, []).append((j, kk, len(slots)))
                slots.append(e)
        pair_rows.append((r, base, both))
    nc = len(slots)
    w("// C(q, qd) qd [N m] is a quadratic form in qd: coriolis_terms() evaluates its coefficients, a")
    w("// function of q alone (once per q), coriolis_apply() sums them over the products of qd (for any")
    w("// qd), and coriolis() is the two in turn. k holds rows 2r and 2r + 1's coefficients side by side")
    w("// (their m-th at k[b + 2m] and k[b + 2m + 1], b even), then the longer row's rest.")
    w(f"inline constexpr int kCoriolisTerms = {nc};")
    w("template <class T>")
    w(f"inline void coriolis_terms(const TrigTerms<T>& h, T (&k)[{nc}]) {{")
    w("  (void)h;")
    unpack(slots)
    first = {}
    for n, e in enumerate(slots):
        # A coefficient that another pair's already has (joints 2 and 3 share their axes' direction:
        # their pairs with a wrist joint often carry the same polynomial): copied, the same value.
        w(f"  k[{n}] = k[{first[e]}];" if e in first else f"  k[{n}] = {e};")
        first.setdefault(e, n)
    w("}")
    w("")
    w("template <class T>")
    w(f"inline void coriolis_apply(const T (&k)[{nc}], const T (&qd)[6], T (&cqd)[6]) {{")
    w("  (void)k;")
    w("  (void)qd;")
    for i in range(N):
        parts = [f"(qd[{j}] * qd[{kk}]) * k[{n}]" for j, kk, n in c_rows.get(i, [])]
        w(f"  const T c{i} = " + (" +\n      ".join(parts) if parts else "T(0)") + ";")
    for i in range(0, N, 2):
        w(f"  store_pair(cqd, {i}, c{i}, c{i + 1});")
    w("}")
    w("")
    # The same for double, each row pair's common terms as one SSE2 pair.
    used = sorted({(j, kk) for i in range(N) for j, kk, _ in c_rows.get(i, [])})
    w("// coriolis_apply for double (k 16-byte aligned: CoriolisTerms, coriolis()'s local): rows 2r and")
    w("// 2r + 1's common terms as one SSE2 pair (GCC's vector extension; each lane its row's sum in its")
    w("// order), the longer row's rest added to its lane after: the template's bits.")
    w(f"inline void coriolis_apply(const double (&k)[{nc}], const double (&qd)[6], double (&cqd)[6]) {{")
    w("  using P = F64x2;  // firmware/core/pair.hpp's")
    w("  const double* ka = static_cast<const double*>(__builtin_assume_aligned(k, 16));")
    w("  const auto kp = [ka](int n) { return load_pair(ka + n); };")
    for j, kk in used:
        w(f"  const double p{j}{kk} = qd[{j}] * qd[{kk}];")
    for r, base, both in pair_rows:
        rows = (r, r + 1)
        if both:
            w(f"  P a{r} = P{{p{c_rows[r][0][0]}{c_rows[r][0][1]}, p{c_rows[r + 1][0][0]}{c_rows[r + 1][0][1]}}} * kp({base});")
            for m in range(1, both):
                (ja, ka_, na), (jb, kb, nb) = c_rows[r][m], c_rows[r + 1][m]
                w(f"  a{r} = a{r} + P{{p{ja}{ka_}, p{jb}{kb}}} * kp({na});")
        for lane, i in enumerate(rows):
            rest = [f"p{j}{kk} * ka[{n}]" for j, kk, n in c_rows.get(i, [])[both:]]
            head = [f"a{r}[{lane}]"] if both else []
            w(f"  const double c{i} = " + (" + ".join(head + rest) if head + rest else "0.0") + ";")
    for i in range(0, N, 2):
        w(f"  store_pair(cqd, {i}, c{i}, c{i + 1});")
    w("}")
    w("")
    w("// C(q, qd) qd [N m].")
    w("template <class T>")
    w("inline void coriolis(const TrigTerms<T>& h, const T (&qd)[6], T (&cqd)[6]) {")
    w(f"  alignas(16) T k[{nc}];")
    w("  coriolis_terms(h, k);")
    w("  coriolis_apply(k, qd, cqd);")
    w("}")
    w("")
    w("// tau = H qdd + C qd + G [N m].")
    w("template <class T>")
    w("inline void torque(const T (&s)[6], const T (&c)[6], const T (&qd)[6], const T (&qdd)[6], T (&tau)[6]) {")
    w("  const TrigTerms<T> h = trig_terms(s, c);")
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
    """Multiplications/additions of the emitted evaluation (c23, s23, the factored sums, H qdd)."""
    mul, add = 4, 2
    H, Cq, G = {}, {}, {}
    for i, tau in enumerate(model):
        for (rate, e), v in tau.items():
            cls = classify(rate)
            if cls[0] == "H":
                if cls[1] >= i:
                    H.setdefault((i, cls[1]), []).append((e, v))
            elif cls[0] == "C":
                Cq.setdefault((i, cls[1], cls[2]), []).append((e, v))
            else:
                G.setdefault(i, []).append((e, v))
    for group in list(H.values()) + list(G.values()) + list(Cq.values()):
        mul += factored(group)[1]
        add += len(group) - 1
    mul += 2 * len(Cq) + 36
    add += len(Cq) + 36
    return {"mul": mul, "add": add}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", help="header to write")
    ap.add_argument("--tolerance", type=str, default="0.01")
    ap.add_argument("--no-motor-inertia", action="store_true")
    ap.add_argument("--no-payload", action="store_true", help="the bare arm, without the exoskeleton on link 6")
    ap.add_argument("--stats", action="store_true", help="print term counts to stderr")
    args = ap.parse_args()
    t0 = time.time()
    tol = Fraction(args.tolerance)
    motor = not args.no_motor_inertia
    payload = not args.no_payload
    global MASS, COM, INERTIA
    if payload:
        MASS, COM, INERTIA = with_payload(MASS, COM, INERTIA)
    full = derive(motor)
    abbr = abbreviate(full, tol)
    sf, sa = count(full), count(abbr)
    text = emit_cpp(abbr, tol, motor, payload, sf, sa, op_counts(abbr))
    if args.stats:
        print(f"payload {payload}, motor inertia {motor}, tolerance {float(tol)}: terms before {sf}, after {sa}; "
              f"ops {op_counts(abbr)}; full-model ops {op_counts(full)}; "
              f"{time.time() - t0:.1f} s", file=sys.stderr)
        for i, tau in enumerate(full):
            hs = [(rate, e) for (rate, e) in tau if classify(rate) == ("H", i)]
            kept = [x for x in hs if x in abbr[i]]
            print(f"  H{i + 1}{i + 1}: {len(hs)} terms, {len(kept)} kept, constant part "
                  f"{float(tau.get(((0,) * 6 + tuple(1 if j == i else 0 for j in range(6)), (0,) * NT), 0)):.6g}",
                  file=sys.stderr)
    if args.out:
        with open(args.out, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
