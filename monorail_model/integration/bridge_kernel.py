"""The compiled loop of :func:`~monorail_model.integration.bridge.simulate_on_beam` (numba).

Per step: the car's explicit central-difference step x_{n+1} = A [x_{n-1}; x_n] + H (F_n +
B (k r_b + c r_b')), the contacts' whole tensions at t_n, then the beam's Newmark step with
the contacts' springs and dampers in it. The modal coordinates are held span by span,
[vertical, lateral, torsion] modes in each span's block of m = mv + ml + mt. The contacts
that share a position and a direction (a left and right pair) share their shapes
sin(j pi xi / L) (by the angle-addition recurrence from one sine and cosine, which itself
turns by pi V dt / L a step, taken exactly on entering a span and every :data:`REANCHOR`
steps), in their
direction's modes and, times each one's arm, in the torsion modes, so a pair acts through
the sums of its stiffness and damping times the arms' powers 0, 1, 2. The Newmark system
(D + E) q = rhs, D the modes' own diagonal and E the contacts' coupling, is solved by
Jacobi's iteration q <- (rhs - E q) / D from the last step's E q: E / D is about
k psi^2 dt^2 / (4 m), 1e-4 at 1 ms for the reference beam, so a few sweeps reach round-off:
stopped when the newest iterate's error, about the contraction (the last two changes' ratio)
times the last change, is at most :data:`TOLERANCE` of the largest coordinate (for the
reference train on three spans: three sweeps in 97 % of the steps, four from rest);
the reference loop's direct solve is the check. The positions are rounded to spans in
:func:`coupled_steps`, compiled without fast-math so that a contact exactly on a support
lands where the reference puts it; the beam's algebra, :func:`beam_step`, is compiled with
it (its sums vectorised, in any order).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


MAX_ITERATIONS = 50
REANCHOR = 256             # steps between exact sines of the groups' angles (the rotation's rounding)
TOLERANCE = 1e-15          # of the largest modal coordinate: the iteration's stop (its estimated error)


@njit(cache=True)           # no fastmath: a contact exactly on a support must land on the span the reference puts it on
def coupled_steps(AT, HT, HF, X, V, Acc, bidx, bval, k, c, f0, ru, rdu, group_of, g_s, g_vertical, sums, arm, speed, dt,
                  L, nspans, mv, ml, mt, mass, damp, stiff, Q, QA, T):
    """Fill X (n + 2 x ndof: X[0] = x_{-1}, X[1] = x_0 given), the centred velocities and
    accelerations V, Acc (n x ndof, at x_0 .. x_{n-1}), the modal histories Q, QA
    (n x spans x m) and the tensions T (n x contacts); see the module docstring; returns 0,
    or the step whose beam iteration did not converge. Contacts in
    one group (``group_of``: one position ``g_s`` at t = 0 on the spans, one direction
    ``g_vertical``) share their shapes; ``sums`` (6 x groups) are each group's sums of
    k + 2 c / dt, times the arm and its square, and of c, times the arm and its square."""
    n, nd = ru.shape[0], X.shape[1]
    forced = HF.shape[0] > 0           # else a smooth beam: no track force
    nc = k.size
    xp = np.empty(nd)
    m = mv + ml + mt
    mmax = max(mv, max(ml, mt))
    beam = m > 0
    q, v, a = np.zeros((nspans, m)), np.zeros((nspans, m)), np.zeros((nspans, m))
    qn = np.zeros((nspans, m))
    rhs, e, e_before = np.zeros((nspans, m)), np.zeros((nspans, m)), np.zeros((nspans, m))
    live, occupied = 0, np.zeros(nspans, np.bool_)     # the spans reached so far; those with a contact now
    ng = g_s.size
    u, du = np.zeros((ng, mmax)), np.zeros((ng, mmax))
    PU, PW, DU, DW = np.zeros((ng, m)), np.zeros((ng, m)), np.zeros((ng, m)), np.zeros((ng, m))
    G0, G1, G2, G3 = np.zeros(ng), np.zeros(ng), np.zeros(ng), np.zeros(ng)
    g_span, g_span_before = np.full(ng, -1), np.full(ng, -1)
    g_sin, g_cos = np.zeros(ng), np.zeros(ng)      # each group's sin and cos of pi xi / L, rotated step by step
    sin_step, cos_step = math.sin(math.pi * speed * dt / L), math.cos(math.pi * speed * dt / L)
    span_of = np.full(nc, -1)
    rb, rdb = np.zeros(nc), np.zeros(nc)
    given = np.zeros(nc)
    g = np.zeros(nd)
    kdiag = stiff + 2.0 * damp / dt + 4.0 * mass / dt**2
    half = 0.5 / dt
    nnz = bidx.shape[1]
    for i in range(1, n + 1):
        row = i - 1
        for r in range(nd):
            xp[r] = HF[row, r] if forced else 0.0
        for col in range(nd):              # column by column (A transposed): the rows are the SIMD lanes
            x_prev, x_now = X[i - 1, col], X[i, col]
            for r in range(nd):
                xp[r] += AT[col, r] * x_prev + AT[nd + col, r] * x_now
        for r in range(nd):
            X[i + 1, r] = xp[r]
        if beam:
            any_on = False
            for r in range(nd):
                g[r] = 0.0
            for kk in range(nc):
                if span_of[kk] >= 0:
                    any_on = True
                    val = k[kk] * rb[kk] + c[kk] * rdb[kk]
                    for j in range(nnz):
                        g[bidx[kk, j]] += bval[kk, j] * val
            if any_on:                     # column by column (H transposed), as A above
                for col in range(nd):
                    gc = g[col]
                    if gc != 0.0:
                        for r in range(nd):
                            X[i + 1, r] += HT[col, r] * gc
        for r in range(nd):                # as the reference forms them from the finished step
            V[row, r] = (X[i + 1, r] - X[i - 1, r]) / (2.0 * dt)
            Acc[row, r] = (X[i + 1, r] - 2.0 * X[i, r] + X[i - 1, r]) / dt**2
        tensions(T[row], X, i, bidx, bval, k, c, f0, ru[row], rdu[row], group_of, rb, rdb, half)
        if not beam:
            continue
        for p in range(nspans):
            for j in range(m):
                Q[row, p, j] = q[p, j]
                QA[row, p, j] = a[p, j]
        if i == n:
            break
        # the beam to t_i with the car's newest displacement x_{i+1} (X[i + 1])
        t_i = i * dt
        given_tensions(given, X, i, bidx, bval, k, c, f0, ru[i], rdu[i], group_of, half)
        for gi in range(ng):
            G0[gi], G1[gi] = 0.0, 0.0
        for kk in range(nc):
            G0[group_of[kk]] += given[kk]
            G1[group_of[kk]] += arm[kk] * given[kk]
        for gi in range(ng):
            g_span_before[gi] = g_span[gi]
        for gi in range(ng):
            s = speed * t_i + g_s[gi]
            g_span[gi] = -1
            if s < 0.0:
                continue
            p = int(math.floor(s / L))
            if p >= nspans:
                continue
            live = max(live, p + 1)
            if p != g_span_before[gi] or i % REANCHOR == 0:    # a new span, or the rotation's rounding
                th = math.pi * (s - p * L) / L
                s1, c1 = math.sin(th), math.cos(th)
            else:                           # the angle grows by pi V dt / L a step: rotate by it
                s0, c0 = g_sin[gi], g_cos[gi]
                s1, c1 = s0 * cos_step + c0 * sin_step, c0 * cos_step - s0 * sin_step
            g_sin[gi], g_cos[gi] = s1, c1
            g_span[gi] = p
            sj, cj = s1, c1                # sin and cos of (j + 1) th, by angle addition, in registers
            for j in range(mmax):
                u[gi, j] = sj
                du[gi, j] = (j + 1) * math.pi / L * cj
                sj, cj = sj * c1 + cj * s1, cj * c1 - sj * s1
        if not beam_step(live, occupied, mass, damp, q, v, a, rhs, qn, e, e_before, u, du, g_span, g_vertical, G0, G1, G2, G3, sums, speed, dt, mv, ml, mt,
                         kdiag, PU, PW, DU, DW):
            return i
        for kk in range(nc):
            gi = group_of[kk]
            rb[kk] = G0[gi] + arm[kk] * G1[gi]
            rdb[kk] = G2[gi] + arm[kk] * G3[gi]
            span_of[kk] = g_span[gi]
    return 0


@njit(cache=True, fastmath=True)
def tensions(out, X, i, bidx, bval, k, c, f0, r, rd, group_of, rb, rdb, half):
    """The contacts' whole tensions at t_i (``out``, contacts): static, plus stiffness and
    damping times the contact's coordinate x_i and centred rate, less the track's input
    ``r``, ``rd`` (per group) and the beam's ``rb``, ``rdb``."""
    for kk in range(k.size):
        bx, bv = 0.0, 0.0
        for j in range(bidx.shape[1]):
            d = bidx[kk, j]
            bx += bval[kk, j] * X[i, d]
            bv += bval[kk, j] * (X[i + 1, d] - X[i - 1, d]) * half
        gk = group_of[kk]
        out[kk] = f0[kk] + k[kk] * (bx - r[gk] - rb[kk]) + c[kk] * (bv - rd[gk] - rdb[kk])


@njit(cache=True, fastmath=True)
def given_tensions(out, X, i, bidx, bval, k, c, f0, r, rd, group_of, half):
    """The contacts' tensions at t_i less the beam's part, from the car's newest displacement
    X[i + 1] and its one-sided rate (3 x_{i+1} - 4 x_i + x_{i-1}) / (2 dt)."""
    for kk in range(k.size):
        bx, bv = 0.0, 0.0
        for j in range(bidx.shape[1]):
            d = bidx[kk, j]
            bx += bval[kk, j] * X[i + 1, d]
            bv += bval[kk, j] * (3.0 * X[i + 1, d] - 4.0 * X[i, d] + X[i - 1, d]) * half
        gk = group_of[kk]
        out[kk] = f0[kk] + k[kk] * (bx - r[gk]) + c[kk] * (bv - rd[gk])


@njit(cache=True, fastmath=True)
def beam_step(live, occupied, mass, damp, q, v, a, rhs, qn, e, e_before, u, du, g_span, g_vertical, G0, G1, G2, G3, sums, speed, dt, mv, ml, mt, kdiag,
              PU, PW, DU, DW):
    """The beam's Newmark step with the contacts in it, the groups' spans ``g_span`` and
    shapes ``u``, ``du`` given (their positions rounded by :func:`coupled_steps` as the
    reference rounds them; fast-math here, where nothing is rounded to a span), ``G0`` and
    ``G1`` each group's given tension and its moment, over the first ``live`` spans (those
    reached so far; the others are at rest), ``occupied``, rhs, qn, e, e_before scratch (e,
    e_before: E q of the last two steps). Updates q, v, a and leaves in G0..G3 each group's
    beam displacement, twist and their rates; False if the iteration did not converge. Each
    group's shapes and slopes are laid out over its
    span's m modes (PU, DU: its direction's; PW, DW: torsion's; zero elsewhere), so that every
    product is a length-m loop the compiler vectorises."""
    nspans, m = q.shape
    ng = g_span.size
    ot = mv + ml
    S0, S1, S2, C0, C1, C2 = sums[0], sums[1], sums[2], sums[3], sums[4], sums[5]
    for gi in range(ng):
        if g_span[gi] < 0:
            continue
        o, md = (0, mv) if g_vertical[gi] else (mv, ml)
        for j in range(m):
            PU[gi, j], PW[gi, j], DU[gi, j], DW[gi, j] = 0.0, 0.0, 0.0, 0.0
        for j in range(md):
            PU[gi, o + j], DU[gi, o + j] = u[gi, j], du[gi, j]
        for j in range(mt):
            PW[gi, ot + j], DW[gi, ot + j] = u[gi, j], du[gi, j]
    for p in range(live):                                   # the modes' own part of the right-hand side
        for j in range(m):
            rhs[p, j] = mass[j] * (4.0 * q[p, j] / dt**2 + 4.0 * v[p, j] / dt + a[p, j]) \
                + damp[j] * (2.0 * q[p, j] / dt + v[p, j])
    for gi in range(ng):
        p = g_span[gi]
        if p < 0:
            continue
        U, W = 0.0, 0.0
        for j in range(m):
            rate = 2.0 * q[p, j] / dt + v[p, j]             # what the dampers see
            U += PU[gi, j] * rate
            W += PW[gi, j] * rate
        L0 = G0[gi] + C0[gi] * U + C1[gi] * W
        L1 = G1[gi] + C1[gi] * U + C2[gi] * W
        for j in range(m):
            rhs[p, j] += PU[gi, j] * L0 + PW[gi, j] * L1
    # (D + E) q = rhs, D the modes' diagonal, E the contacts' coupling: Jacobi's iteration
    # q <- (rhs - E q) / D contracts by |E| / D ~ k psi^2 dt^2 / (4 m), about 1e-4 at 1 ms,
    # from E q of the last two steps (e, e_before), extrapolated: it changes little in a step
    # spans without a contact have E = 0 (their solve is their diagonal's); beyond the first
    # ``live`` spans (never reached yet) the beam is at rest and stays so
    for p in range(live):
        occupied[p] = False
    for gi in range(ng):
        if g_span[gi] >= 0:
            occupied[g_span[gi]] = True
    rest = 0.0                                              # the largest coordinate of the free spans
    for p in range(live):
        if occupied[p]:
            for j in range(m):
                guess = 2.0 * e[p, j] - e_before[p, j]      # E q extrapolated from the last two steps
                e_before[p, j] = e[p, j]
                qn[p, j] = (rhs[p, j] - guess) / kdiag[j]
        else:
            for j in range(m):
                e[p, j], e_before[p, j] = 0.0, 0.0
                qn[p, j] = rhs[p, j] / kdiag[j]
                rest = max(rest, abs(qn[p, j]))
    last = 0.0
    for it in range(MAX_ITERATIONS):
        for p in range(live):
            if occupied[p]:
                for j in range(m):
                    e[p, j] = 0.0
        for gi in range(ng):
            p = g_span[gi]
            if p < 0:
                continue
            Uq, Wq, Ud, Wd = 0.0, 0.0, 0.0, 0.0
            for j in range(m):
                y = qn[p, j]
                Uq += PU[gi, j] * y
                Wq += PW[gi, j] * y
                Ud += DU[gi, j] * y
                Wd += DW[gi, j] * y
            E0 = S0[gi] * Uq + speed * (C0[gi] * Ud + C1[gi] * Wd) + S1[gi] * Wq
            E1 = S1[gi] * Uq + speed * (C1[gi] * Ud + C2[gi] * Wd) + S2[gi] * Wq
            for j in range(m):
                e[p, j] += PU[gi, j] * E0 + PW[gi, j] * E1
        change, size = 0.0, rest
        for p in range(live):
            if occupied[p]:
                for j in range(m):
                    new = (rhs[p, j] - e[p, j]) / kdiag[j]
                    change = max(change, abs(new - qn[p, j]))
                    size = max(size, abs(new))
                    qn[p, j] = new
        # the newest iterate's error is about the contraction (this change over the last) times
        # this change: stop when that is at most TOLERANCE (a sweep sooner than on the change itself)
        if change <= TOLERANCE * size or (it > 0 and change < last and change * change <= TOLERANCE * size * last):
            break
        last = change
    else:
        return False
    for p in range(live):
        for j in range(m):
            vn = 2.0 * (qn[p, j] - q[p, j]) / dt - v[p, j]
            a[p, j] = 4.0 * (qn[p, j] - q[p, j]) / dt**2 - 4.0 * v[p, j] / dt - a[p, j]
            v[p, j] = vn
            q[p, j] = qn[p, j]
    for gi in range(ng):
        p = g_span[gi]
        Uq, Wq, Uv, Wv, Ud, Wd = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        if p >= 0:
            for j in range(m):
                Uq += PU[gi, j] * q[p, j]
                Wq += PW[gi, j] * q[p, j]
                Uv += PU[gi, j] * v[p, j]
                Wv += PW[gi, j] * v[p, j]
                Ud += DU[gi, j] * q[p, j]
                Wd += DW[gi, j] * q[p, j]
        G0[gi], G1[gi], G2[gi] = Uq, Wq, Uv + speed * Ud
        G3[gi] = Wv + speed * Wd
    return True
