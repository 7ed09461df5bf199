"""A car running over flexible track beams: the linear car model coupled with the beam's modes.

The beam (:mod:`~monorail_model.track.beam`) is a chain of simply supported spans starting at
route position ``start`` (m, the same coordinate as the track's irregularities; rigid
approaches before and after). Every contact k at s_k(t) acts on the span it is on with its
whole force (static load plus dynamic part) along its axis e_k: a running tyre's vertical
force bends the span and, by its lateral offset y_k, twists it (moment y_k F_z about the
shear centre); a guide or stabilizing wheel's lateral force bends it sideways and twists it by
its height above the shear centre (moment -(z_k - z_sc) F_y). The beam's displacement under
each contact along its axis, w + theta y_k (vertical) or v - theta (z_k - z_sc) (lateral),
adds to the contact's track input, and its rate (the modes' rates plus the speed times the
shapes' slopes) to the input's rate.

The car takes the linear model's central-difference steps (:mod:`.simulate`), explicit: its
step to t_{n+1} takes the forces at t_n, the beam's displacement under the contacts included.
The beam's modal coordinates take Newmark's average-acceleration steps (unconditionally
stable: the beam's high modes keep the car's time step) with the contacts' springs and
dampers in them: at t_{n+1} the contact forces are those of the car's displacement at t_{n+1}
(already known) and of the beam's displacement and rate at t_{n+1}, solved with the beam's
equations as one linear system (:class:`_Beam`). With no beam modes the car's steps are the
linear integrator's, bit for bit.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from monorail_model.integration.simulate import SimulationResult, check_time_step, propagation_matrices
from monorail_model.track.beam import DIRECTIONS, Spans
from monorail_model.track.inputs import TrackInput
from monorail_model.vehicle.schema import InputError, check_number


@dataclass
class BridgeResult:
    """The car's run (``car``) and the beam's: each direction's modal coordinates and their
    accelerations (n x spans x modes, m or rad, per s^2) and the contacts' whole forces (n x
    contacts, N, tension)."""

    car: SimulationResult
    spans: Spans
    start: float
    modal: dict
    tension: np.ndarray
    modal_acceleration: dict

    def midspan(self, direction: str = "vertical", quantity: str = "displacement") -> np.ndarray:
        """Each span's mid-span displacement (m; rad in torsion) or acceleration (the modes'
        Newmark accelerations, m/s^2) (n x spans)."""
        q = (self.modal_acceleration if quantity == "acceleration" else self.modal)[direction]
        if q.shape[2] == 0:
            return np.zeros(q.shape[:2])
        j = np.arange(1, q.shape[2] + 1)
        return q @ np.sin(j * np.pi / 2)


def simulate_on_beam(model, track: TrackInput, spans: Spans, modes: dict, duration: float, dt: float,
                     start: float = 0.0, method: str = "numba") -> BridgeResult:
    """The linear ``model`` (a car without side slip, or a :class:`~monorail_model.vehicle.train.Train`)
    on ``track``'s irregularities over ``spans`` from route position ``start`` (m; every
    contact must start on the rigid approach), with ``modes`` = {direction: number of modes
    per span} (vertical, lateral, torsion; 0 or missing: rigid in that direction), for
    ``duration`` (s) at ``dt`` (s). ``method``: "numba" (the compiled loop) or "numpy" (the
    reference loop it is tested against)."""
    if method not in ("numba", "numpy"):
        raise InputError(f"method = {method!r}: 'numba' or 'numpy'")
    dt = check_time_step(model, dt)
    duration = check_number(duration, "duration", "positive")
    if model.speed is not None:
        raise InputError("the beam coupling takes the car without side slip (build the model without a speed)")
    unknown = set(modes) - set(DIRECTIONS)
    if unknown:
        raise InputError(f"modes: unknown direction(s) {sorted(unknown)} (of {', '.join(DIRECTIONS)})")
    counts = {d: int(modes.get(d, 0)) for d in DIRECTIONS}
    n = int(round(duration / dt)) + 1
    t = np.arange(n) * dt
    ru, rdu = track.group_inputs(t)
    e = model.elements.iloc[track.index]
    k, c = e["k"].to_numpy(float), e["c"].to_numpy(float)
    f0 = np.asarray(model.static_tension, float)[track.index] if model.static_tension is not None else np.zeros(len(e))
    vertical = (e["axis"] == "z").to_numpy()
    y, z = e["y"].to_numpy(float), e["z"].to_numpy(float)
    arm = np.where(vertical, y, -(z - spans.section.shear_centre_height))   # beam displacement per twist
    B = track.B                                                           # coordinates x contacts
    Bk, Bc = B * k, B * c
    A, H = propagation_matrices(model.M, model.C, model.K, dt)
    ndof = model.M.shape[0]
    if ru.any() or rdu.any():
        track_force = track.force_from(ru, rdu)
        HF = np.empty((n, ndof))
        np.dot(track_force, H.T, out=HF)           # as the linear integrator forms it
        a0 = np.linalg.solve(model.M, track_force[0])
    else:                                          # a smooth beam: no track force (HF empty)
        HF, a0 = np.zeros((0, ndof)), np.zeros(ndof)
    X = np.empty((n + 2, ndof))
    X[0] = dt**2 / 2 * a0
    X[1] = 0.0
    flat = X.reshape(-1)
    s_of = track.s0 + track.x - start                  # each contact's position on the spans at t = 0
    if np.any((s_of >= 0) & (s_of < spans.count * spans.length)):
        raise InputError(f"start = {start:g} m puts a contact on a span at t = 0: the car must start on the "
                         "rigid approach")
    if method == "numba":
        x, v, a, history, accel, tension = _compiled(A, H, HF, X, B, k, c, f0, ru, rdu, track.group_of, s_of,
                                                     track.speed, dt, spans, counts, vertical, arm)
        car = SimulationResult(t=t, x=x, v=v, a=a, group_r=ru, group_rd=rdu, t_entry=track.t_entry, dt=dt,
                               model=model, track=track)
        return BridgeResult(car=car, spans=spans, start=start, modal=history, tension=tension,
                            modal_acceleration=accel)
    beam = _Beam(spans, counts, vertical, arm) if any(counts.values()) else None
    history = {d: np.zeros((n, spans.count, counts[d])) for d in DIRECTIONS}
    accel = {d: np.zeros((n, spans.count, counts[d])) for d in DIRECTIONS}
    tension = np.zeros((n, len(e)))
    speed = track.speed
    rb, rdb = np.zeros(len(e)), np.zeros(len(e))
    for i in range(1, n + 1):
        row = i - 1
        out = X[i + 1]
        np.dot(A, flat[(i - 1) * ndof:(i + 1) * ndof], out=out)
        if HF.size:
            out += HF[row]
        if beam is not None:
            out += H @ (Bk @ rb + Bc @ rdb)
        x, v = X[i], (X[i + 1] - X[i - 1]) / (2 * dt)
        tension[row] = f0 + k * (x @ B - ru[row][track.group_of] - rb) + c * (v @ B - rdu[row][track.group_of] - rdb)
        if beam is None:
            continue
        for d in beam.directions:
            history[d][row], accel[d][row] = beam.modal(d)
        if i < n:                                  # the beam to t_i with the car's x at t_i
            x1 = X[i + 1]
            v1 = (3 * x1 - 4 * X[i] + X[i - 1]) / (2 * dt)
            given = f0 + k * (x1 @ B - ru[i][track.group_of]) + c * (v1 @ B - rdu[i][track.group_of])
            rb, rdb = beam.step(speed * t[i] + s_of, given, k, c, speed, dt)
    x = X[1:n + 1]
    car = SimulationResult(t=t, x=x, v=(X[2:] - X[:n]) / (2 * dt), a=(X[2:] - 2 * x + X[:n]) / dt**2,
                           group_r=ru, group_rd=rdu, t_entry=track.t_entry, dt=dt, model=model, track=track)
    return BridgeResult(car=car, spans=spans, start=start, modal=history, tension=tension, modal_acceleration=accel)


class _Beam:
    """All the spans' modal coordinates in one vector, stepped by Newmark's average-acceleration
    rule together with the contacts' springs and dampers: with Psi the beam's displacement
    under each contact per modal coordinate (its shapes, times the arm for a twist) and Psi'
    its slope along the route, the modal equations M q'' + C q' + K q = Psi^T T with the
    contacts' tension T = T* - k Psi q - c (Psi q' + V Psi' q) (T* from the car's newest state
    and the irregularities) are solved at the step's end as one linear system."""

    def __init__(self, spans: Spans, counts: dict, vertical, arm):
        self.spans, self.counts, self.vertical, self.arm = spans, counts, vertical, arm
        self.directions = [d for d in DIRECTIONS if counts[d] > 0]
        omega, mass, self.slices, start = [], [], {}, 0
        for d in self.directions:
            size = spans.count * counts[d]
            self.slices[d] = slice(start, start + size)
            start += size
            omega.append(np.tile(spans.frequencies(d, counts[d]), spans.count))
            mass.append(np.full(size, spans.modal_mass(d)))
        omega, self.m = np.concatenate(omega), np.concatenate(mass)
        self.c = 2 * spans.zeta * omega * self.m
        self.k = omega**2 * self.m
        self.q, self.v, self.a = (np.zeros(start) for _ in range(3))

    def modal(self, d):
        shape = (self.spans.count, self.counts[d])
        return self.q[self.slices[d]].reshape(shape), self.a[self.slices[d]].reshape(shape)

    def shapes(self, s):
        """Psi and Psi' (contacts x modal coordinates) at contact positions s (m on the spans)."""
        spans, L = self.spans, self.spans.length
        psi, slope = np.zeros((s.size, self.q.size)), np.zeros((s.size, self.q.size))
        for d in self.directions:
            m = self.counts[d]
            span, phi = spans.shapes(s, m)
            on = span >= 0
            xi = s - np.maximum(span, 0) * L
            j = np.arange(1, m + 1)
            dphi = np.where(on[:, None], j * np.pi / L * np.cos(j * np.pi * xi[:, None] / L), 0.0)
            weight = {"vertical": self.vertical * 1.0, "lateral": ~self.vertical * 1.0, "torsion": self.arm}[d]
            for kk in np.flatnonzero(on & (weight != 0)):
                cols = self.slices[d].start + span[kk] * m + np.arange(m)
                psi[kk, cols] = weight[kk] * phi[kk]
                slope[kk, cols] = weight[kk] * dphi[kk]
        return psi, slope

    def step(self, s, given, k, c, speed, dt):
        """One step to contact positions s (m) with the contacts' tension less the beam's
        part, ``given`` (N); returns the beam's displacement and rate under each contact."""
        psi, slope = self.shapes(s)
        M = np.diag(self.m)
        C = np.diag(self.c) + psi.T @ (c[:, None] * psi)
        K = np.diag(self.k) + psi.T @ (k[:, None] * psi) + speed * psi.T @ (c[:, None] * slope)
        f = psi.T @ given
        rhs = f + self.m * (4 * self.q / dt**2 + 4 * self.v / dt + self.a) + C @ (2 * self.q / dt + self.v)
        q = np.linalg.solve(K + 2 * C / dt + 4 * M / dt**2, rhs)
        v = 2 * (q - self.q) / dt - self.v
        self.a = 4 * (q - self.q) / dt**2 - 4 * self.v / dt - self.a
        self.q, self.v = q, v
        return psi @ q, psi @ v + speed * slope @ q


def _outputs(shapes, stagger: int = 4096 + 256) -> list:
    """Arrays of ``shapes`` (every element written by the kernel) carved from one block, each
    starting ``stagger`` bytes past a page boundary more than the last: their placement
    relative to each other is then fixed, not left to the allocator's history (measured: the
    reference train's run 98 ms against 109 ms, over random placements of separate arrays)."""
    sizes = [int(np.prod(s)) for s in shapes]
    step = stagger // 8
    block = np.empty(sum(-(-z // 512) * 512 + step for z in sizes))
    out, start = [], 0
    for shape, z in zip(shapes, sizes):
        out.append(block[start:start + z].reshape(shape))
        start += -(-z // 512) * 512 + step
    return out


def _compiled(A, H, HF, X, B, k, c, f0, ru, rdu, group_of, s_of, speed, dt, spans, counts, vertical, arm):
    """The same steps as the reference loop, compiled (velocities and accelerations formed in the
    loop, as the reference forms them after it): B's sparse columns as index lists, the
    modal coordinates span by span ([vertical, lateral, torsion] modes in each span's block;
    a contact couples only its own span's), the beam's system solved by Jacobi's iteration
    (:mod:`.bridge_kernel`)."""
    from monorail_model.integration.bridge_kernel import coupled_steps
    n, nc = ru.shape[0], B.shape[1]
    nnz = max(1, int((B != 0).sum(axis=0).max()))
    bidx, bval = np.zeros((nc, nnz), np.int64), np.zeros((nc, nnz))
    for j in range(nc):
        rows = np.flatnonzero(B[:, j])
        bidx[j, :rows.size], bval[j, :rows.size] = rows, B[rows, j]
    mv, ml, mt = (counts[d] for d in DIRECTIONS)
    omega = np.concatenate([spans.frequencies(d, counts[d]) for d in DIRECTIONS])
    mass = np.concatenate([np.full(counts[d], spans.modal_mass(d)) for d in DIRECTIONS])
    size = mv + ml + mt
    V, Acc, Q, QA, T = _outputs(((n, X.shape[1]), (n, X.shape[1]), (n, spans.count, size), (n, spans.count, size),
                                 (n, nc)))
    groups = group_of.astype(np.int64)
    ng = groups.max() + 1
    g_s, g_vertical = np.zeros(ng), np.zeros(ng, np.bool_)
    g_s[groups], g_vertical[groups] = s_of, vertical
    sums = np.zeros((6, ng))
    for row, weight in enumerate((k + 2 * c / dt, c)):
        for power in range(3):
            np.add.at(sums[3 * row + power], groups, weight * arm**power)
    AT = np.ascontiguousarray(np.vstack([A[:, :A.shape[0]].T, A[:, A.shape[0]:].T]))     # [A_1^T; A_2^T]
    failed = coupled_steps(AT, np.ascontiguousarray(H.T), HF, X, V, Acc, bidx, bval, k, c, f0, np.ascontiguousarray(ru), np.ascontiguousarray(rdu),
                  groups, g_s, g_vertical, sums, arm.astype(float), speed, dt, spans.length, spans.count,
                  mv, ml, mt, mass, 2 * spans.zeta * omega * mass, omega**2 * mass, Q, QA, T)
    if failed:
        raise InputError(f"the beam's iteration did not converge at t = {failed * dt:g} s (time step dt = {dt:g} s "
                         "too long for the contacts' stiffness against the modal masses): a shorter dt, or "
                         "method='numpy' (the direct solve)")
    cuts = np.cumsum([0, mv, ml, mt])
    history = {d: Q[:, :, cuts[i]:cuts[i + 1]] for i, d in enumerate(DIRECTIONS)}
    accel = {d: QA[:, :, cuts[i]:cuts[i + 1]] for i, d in enumerate(DIRECTIONS)}
    return X[1:n + 1], V, Acc, history, accel, T


def parked_matrices(model, spans: Spans, modes: dict, front: float):
    """M, C, K of the car or train standing with its front contact at ``front`` (m on the
    spans) coupled with the beam's modes (the car's coordinates, then the beam's, in
    :class:`_Beam`'s order): the contacts' springs and dampers between the car's rows B and
    the beam's shapes Psi, K = [[K_car + B k B^T, -B k Psi], [-Psi^T k B^T, K_beam + Psi^T
    k Psi]] less the car's own contact part already in K_car (C alike); and the slices of
    the beam's directions in the coordinates."""
    counts = {d: int(modes.get(d, 0)) for d in DIRECTIONS}
    if not any(counts.values()):
        raise InputError("modes: the beam needs at least one mode")
    contacts = np.flatnonzero(model.elements.body_b.eq("track").to_numpy())
    e = model.elements.iloc[contacts]
    k, c = e["k"].to_numpy(float), e["c"].to_numpy(float)
    vertical = (e["axis"] == "z").to_numpy()
    arm = np.where(vertical, e["y"].to_numpy(float), -(e["z"].to_numpy(float) - spans.section.shear_centre_height))
    beam = _Beam(spans, counts, vertical, arm)
    x = e["x"].to_numpy(float)
    psi, _ = beam.shapes(front + x - x.max())
    B = model.rows[contacts].T
    nc, nb = model.M.shape[0], beam.q.size
    out = []
    for car, own, kk in ((model.M, np.diag(beam.m), None), (model.C, np.diag(beam.c), c), (model.K, np.diag(beam.k), k)):
        A = np.zeros((nc + nb, nc + nb))
        A[:nc, :nc], A[nc:, nc:] = car, own
        if kk is not None:
            A[:nc, nc:] = -(B * kk) @ psi
            A[nc:, :nc] = A[:nc, nc:].T
            A[nc:, nc:] += psi.T @ (kk[:, None] * psi)
        out.append(A)
    slices = {d: slice(nc + s.start, nc + s.stop) for d, s in beam.slices.items()}
    return (*out, slices)
