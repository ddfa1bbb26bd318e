"""Derive the 5-DOF human's equations of motion from T, V and D with sympy.

Development-time tool (``python tools/derive_human.py``) and the reference the
test-suite checks the compiled equations against. It builds the seed paper's
Eq. (1) energies with the spring deflections of Fig. 2 (backrest springs
measured from the moving seat frame), applies Lagrange's equation and

* prints the mass matrix S_ij and right-hand side P_i next to Appendix B's
  expressions (with the OCR typos listed in docs/FACTS.md corrected), term by term;
* returns numeric functions M(q, p) and P(q, qd, base, p) for tests.
"""

from __future__ import annotations

import sympy as sp


def derive():
    """Lagrange's equations M(q) qdd = P(q, qd, base) from the seed's T, V and D (Eq. 1)."""
    Q = sp.symbols("X Z TH1 TH2 TH3")
    QD = sp.symbols("XD ZD W1 W2 W3")
    XB, ZB, XBD, ZBD = sp.symbols("XB ZB XBD ZBD")
    (m1, m2, m3, J1, J2, J3, Lth, Ltr, Lh, l1, l2, l3, l4, Tth, Ttr, g, beta) = sp.symbols(
        "m1 m2 m3 J1 J2 J3 L_th L_tr L_h l1 l2 l3 l4 T_th T_tr g beta", positive=True)
    k = sp.symbols("k1:5")
    kT = sp.symbols("kT1 kT2")
    c = sp.symbols("c1:5")
    cT = sp.symbols("cT1 cT2")
    s = sp.symbols("s1:5")
    phi = sp.symbols("phi1 phi2")
    x, z, th1, th2, th3 = Q

    def rate(expr):  # total time derivative for velocities QD and base rates
        return (sum(sp.diff(expr, Q[j]) * QD[j] for j in range(5))
                + sp.diff(expr, XB) * XBD + sp.diff(expr, ZB) * ZBD)

    # centres of mass (seed Eq. 1)
    X = [x + Lth / 2 * sp.cos(th1), x + Ltr / 2 * sp.cos(th2), x + Ltr * sp.cos(th2) + Lh / 2 * sp.cos(th3)]
    Z = [z + Lth / 2 * sp.sin(th1), z + Ltr / 2 * sp.sin(th2), z + Ltr * sp.sin(th2) + Lh / 2 * sp.sin(th3)]
    m = [m1, m2, m3]
    J = [J1, J2, J3]
    W = [QD[2], QD[3], QD[4]]
    T = sum(m[i] * (rate(X[i]) ** 2 + rate(Z[i]) ** 2) / 2 + J[i] * W[i] ** 2 / 2 for i in range(3))
    # spring deflections (seed, Fig. 2), backrest anchors on the moving seat frame
    d = [z - Tth / 2 * sp.cos(th1) + l1 * sp.sin(th1) - ZB - s[0],
         z - Tth / 2 * sp.cos(th1) + l2 * sp.sin(th1) - ZB - s[1],
         (x - XB) * sp.sin(beta) - (z - ZB) * sp.cos(beta) - l3 * sp.sin(th2 - beta)
         - Ttr / 2 * sp.cos(th2 - beta) - s[2],
         (x - XB) * sp.sin(beta) - (z - ZB) * sp.cos(beta) - l4 * sp.sin(th2 - beta)
         - Ttr / 2 * sp.cos(th2 - beta) - s[3]]
    dT = [th2 - th1 - phi[0], th3 - th2 - phi[1]]
    V = (sum(k[i] * d[i] ** 2 for i in range(4)) / 2 + sum(kT[i] * dT[i] ** 2 for i in range(2)) / 2
         + g * sum(m[i] * Z[i] for i in range(3)))
    D = (sum(c[i] * rate(d[i]) ** 2 for i in range(4)) / 2
         + sum(cT[i] * rate(dT[i]) ** 2 for i in range(2)) / 2)
    M = sp.Matrix(5, 5, lambda i, j: sp.expand(sp.diff(T, QD[i], QD[j])))
    P = []
    for i in range(5):
        dTdqd = sp.diff(T, QD[i])
        # d/dt (dT/dqd_i) without the qdd part, which is M qdd
        conv = sum(sp.diff(dTdqd, Q[j]) * QD[j] for j in range(5))
        P.append(sp.expand(-(conv - sp.diff(T, Q[i]) + sp.diff(V, Q[i]) + sp.diff(D, QD[i]))))
    P = sp.Matrix(P)
    params = (m1, m2, m3, J1, J2, J3, Lth, Ltr, Lh, l1, l2, l3, l4, Tth, Ttr) + tuple(k) + tuple(kT) \
        + tuple(c) + tuple(cT) + (beta,) + tuple(s) + tuple(phi) + (g,)
    args = Q + QD + (XB, ZB, XBD, ZBD) + params
    return {
        "M": M, "P": P, "symbols": {"q": Q, "qd": QD, "base": (XB, ZB, XBD, ZBD), "params": params},
        "M_func": sp.lambdify(args, M, "numpy"), "P_func": sp.lambdify(args, P, "numpy"),
    }


def appendix_b(sym):
    """Appendix B's S_ij and the undamped part of P_i, OCR typos corrected (docs/FACTS.md s. 1).

    Corrections: S15 has no theta3-double-dot; the thigh springs act at l1 and l2
    (not both at l2) and the backrest springs at l3 and l4; "g_Lh" in P3 is
    g L_th; "T_2" in P4 is T_tr; P4 also carries the backrest dampers.
    Returns (S, P_undamped) with the damping terms left out of P.
    """
    X, Z, t1, t2, t3 = sym["q"]
    XD, ZD, w1, w2, w3 = sym["qd"]
    (m1, m2, m3, J1, J2, J3, Lth, Ltr, Lh, l1, l2, l3, l4, Tth, Ttr, k1, k2, k3, k4, kT1, kT2,
     c1, c2, c3, c4, cT1, cT2, beta, s1, s2, s3, s4, phi1, phi2, g) = sym["params"]
    XB, ZB, _, _ = sym["base"]
    cos, sin = sp.cos, sp.sin
    S = sp.zeros(5, 5)
    S[0, 0] = S[1, 1] = m1 + m2 + m3
    S[0, 2] = -m1 * Lth * sin(t1) / 2
    S[0, 3] = -Ltr * (m2 + 2 * m3) * sin(t2) / 2
    S[0, 4] = -m3 * Lh * sin(t3) / 2
    S[1, 2] = m1 * Lth * cos(t1) / 2
    S[1, 3] = Ltr * (m2 + 2 * m3) * cos(t2) / 2
    S[1, 4] = m3 * Lh * cos(t3) / 2
    S[2, 2] = J1 + m1 * Lth ** 2 / 4
    S[3, 3] = J2 + m2 * Ltr ** 2 / 4 + m3 * Ltr ** 2
    S[3, 4] = m3 * Ltr * Lh * cos(t3 - t2) / 2
    S[4, 4] = J3 + m3 * Lh ** 2 / 4
    for i in range(5):
        for j in range(i):
            S[i, j] = S[j, i]
    d1 = Z - Tth / 2 * cos(t1) + l1 * sin(t1) - ZB - s1
    d2 = Z - Tth / 2 * cos(t1) + l2 * sin(t1) - ZB - s2
    d3 = (X - XB) * sin(beta) - (Z - ZB) * cos(beta) - l3 * sin(t2 - beta) - Ttr / 2 * cos(t2 - beta) - s3
    d4 = (X - XB) * sin(beta) - (Z - ZB) * cos(beta) - l4 * sin(t2 - beta) - Ttr / 2 * cos(t2 - beta) - s4
    th1T = t2 - t1 - phi1
    th2T = t3 - t2 - phi2
    P = sp.zeros(5, 1)
    P[0] = (m1 * Lth * w1 ** 2 * cos(t1) / 2 + Ltr * (m2 + 2 * m3) * w2 ** 2 * cos(t2) / 2
            + m3 * Lh * w3 ** 2 * cos(t3) / 2 - (k3 * d3 + k4 * d4) * sin(beta))
    P[1] = (m1 * Lth * w1 ** 2 * sin(t1) / 2 + Ltr * (m2 + 2 * m3) * w2 ** 2 * sin(t2) / 2
            + m3 * Lh * w3 ** 2 * sin(t3) / 2 - (k1 * d1 + k2 * d2) + (k3 * d3 + k4 * d4) * cos(beta)
            - (m1 + m2 + m3) * g)
    P[2] = (-k1 * d1 * (Tth / 2 * sin(t1) + l1 * cos(t1)) - k2 * d2 * (Tth / 2 * sin(t1) + l2 * cos(t1))
            + kT1 * th1T - m1 * g * Lth * cos(t1) / 2)
    P[3] = (m3 * Ltr * Lh * w3 ** 2 * sin(t3 - t2) / 2
            - k3 * d3 * (Ttr / 2 * sin(t2 - beta) - l3 * cos(t2 - beta))
            - k4 * d4 * (Ttr / 2 * sin(t2 - beta) - l4 * cos(t2 - beta))
            - kT1 * th1T + kT2 * th2T - (m2 / 2 + m3) * g * Ltr * cos(t2))
    P[4] = -m3 * Ltr * Lh * w2 ** 2 * sin(t3 - t2) / 2 - kT2 * th2T - m3 * g * Lh * cos(t3) / 2
    return S, P


def compare_with_appendix_b(result=None) -> list[str]:
    """Symbolic differences between the derivation and Appendix B (empty when they agree)."""
    r = result or derive()
    S, Pb = appendix_b(r["symbols"])
    zero_damping = {c: 0 for c in r["symbols"]["params"] if str(c).startswith("c")}
    out = []
    for i in range(5):
        for j in range(5):
            dif = sp.expand(sp.expand_trig(r["M"][i, j] - S[i, j]))
            dif = sp.trigsimp(dif) if dif != 0 else dif
            if dif != 0:
                out.append(f"S{i + 1}{j + 1}: derived - Appendix B = {dif}")
    for i in range(5):
        dif = sp.expand(sp.expand_trig(r["P"][i].subs(zero_damping) - Pb[i]))
        dif = sp.trigsimp(dif) if dif != 0 else dif
        if dif != 0:
            out.append(f"P{i + 1}: derived - Appendix B = {dif}")
    return out


if __name__ == "__main__":
    res = derive()
    print("Mass matrix S_ij (derived):")
    for i in range(5):
        for j in range(i, 5):
            print(f"  S{i + 1}{j + 1} = {res['M'][i, j]}")
    print("Right-hand side P_i (derived, damping included):")
    for i in range(5):
        print(f"  P{i + 1} = {res['P'][i]}")
    diffs = compare_with_appendix_b(res)
    print("Appendix B (typos corrected) agrees term by term." if not diffs else "\n".join(diffs))
