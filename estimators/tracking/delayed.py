"""Delayed measurements in the tracking filters, in exact closed form (plain floats).

The vision's estimate of the relative position ``e`` is of the image's exposure time ``t_e``
and reaches the filter ``T = n h`` later (the camera's latency; n steps of h). The filters
(:class:`~estimators.tracking.target_motion.KinematicFilter`,
:class:`~estimators.tracking.imm.ManoeuvreIMM`) are linear with a known input ``u`` (the
UAV's measured acceleration, held over each step), and by the time the measurement arrives
they have been predicted through those n steps: ``x_now = F(T) x_e + U + w`` with

    U = sum_k F((n - 1 - k) h) G u_k            the inputs' effect since t_e
    Q_n = sum_k F(k h) Q(h) F(k h)^T            the process noise over the n steps

(``F(T)`` the integrator chain, ``F(h)^n = F(n h)``; ``w ~ N(0, Q_n)`` independent of every
measurement of a time <= t_e). The measurements come in the order of their exposures, so
the filter at ``now`` holds every earlier one and ``x_e`` given them is ``F(-T)(x_now - U)``
with covariance ``F(-T)(P_now - Q_n) F(-T)^T``. The measurement ``z = x_e,i + v`` updates the
present state through its cross-covariance with ``x_e,i``, ``C = Cov(x_now, x_e,i) = M a``
with ``M = P_now - Q_n`` and ``a = F(-T)^T e_i`` (row i of ``F(-T)``: ``(1, -T, T^2/2)`` for
``e``, ``(0, 1, -T)`` for ``e'``)::

    S = a^T M a + r,    x_now <- x_now + C (z - a^T (x_now - U)) / S,    P_now <- P_now - C C^T / S

This is exactly what updating a copy stored at ``t_e`` and predicting it again through the n
steps gives (``tests/test_delayed_measurement.py`` checks both against that reference), at
the cost of one update: the inputs' effect ``U`` is summed over the n steps (a few float
operations each) and ``Q_n`` is computed once per n. ``n = 0`` is the filter's own update, bit
for bit.

The IMM keeps the models' posteriors at its last measurement and, since then, only what both
models share (``T``, the inputs' effect ``U`` and the input noise's covariance ``B``; imm.py):
a delayed measurement rewinds those to ``t_e`` (``U_e = F(-T)(U - U_n)``, ``B_e = F(-T)(B -
B_n) F(-T)^T``, ``T_e = T - n h``, with ``U_n, B_n`` of the n steps), runs its cycle there,
and restarts them from ``t_e`` with ``(n h, U_n, B_n)``: the state at ``now`` is then the
mixture predicted through the n steps, as if the measurement had come at ``t_e``.
"""

from __future__ import annotations

from .imm import ManoeuvreIMM
from .target_motion import KinematicFilter


def input_effect(inputs, h: float) -> tuple[float, float]:
    """``(U_0, U_1)``: the held inputs' effect on (position, rate) over their steps, in
    order, by the recursion ``U <- F(h) U + G u`` (as the filters' predictions add it)."""
    u0 = u1 = 0.0
    hh = h * h
    for u in inputs:
        u0 += h * u1 + 0.5 * hh * u
        u1 += h * u
    return u0, u1


def input_noise(n: int, h: float, sigma_u: float) -> tuple[float, float, float]:
    """``(B_00, B_01, B_11)``: the input noise's covariance over n steps,
    ``B <- F(h) B F(h)^T + sigma_u^2 G G^T`` from 0 (as :class:`ManoeuvreIMM` accumulates)."""
    b00 = b01 = b11 = 0.0
    hh = h * h
    var = sigma_u * sigma_u
    for _ in range(n):
        b00 += 2.0 * h * b01 + hh * b11 + 0.25 * var * hh * hh
        b01 = b01 + h * b11 + 0.5 * var * hh * h
        b11 = b11 + var * hh
    return b00, b01, b11


def _accumulated_noise(f: KinematicFilter, n: int, h: float):
    """``Q_n`` of the module docstring for the filter ``f``, cached per (n, h)."""
    cache = f.__dict__.setdefault("_lag_noise", {})
    key = (n, h)
    if key not in cache:
        probe = KinematicFilter(f.order, f.q, f.sigma_u)
        probe.reset([0.0] * f.order, [0.0] * f.order)
        for _ in range(n):
            probe.predict(0.0, h)
        cache[key] = probe.P
    return cache[key]


def kinematic_update(f: KinematicFilter, i: int, z: float, r: float, h: float, inputs) -> None:
    """The measurement ``z = x_i + v`` (``v ~ N(0, r)``) of the state ``len(inputs)`` steps
    ago, ``inputs`` the held inputs of the steps since (oldest first): module docstring."""
    n = len(inputs)
    if n == 0:
        f.update(i, z, r)
        return
    order = f.order
    T = n * h
    U = (*input_effect(inputs, h), 0.0)[:order]
    Qn = _accumulated_noise(f, n, h)
    # a = row i of F(-T), the integrator chain run backwards
    row = ((1.0, -T, 0.5 * T * T), (0.0, 1.0, -T), (0.0, 0.0, 1.0))[i][:order]
    if order == 2:
        row = ((1.0, -T), (0.0, 1.0))[i]
    P, x = f.P, f.x
    M = [[P[j][k] - Qn[j][k] for k in range(order)] for j in range(order)]
    C = [sum(M[j][k] * row[k] for k in range(order)) for j in range(order)]
    S = sum(row[k] * C[k] for k in range(order)) + r
    innovation = z - sum(row[k] * (x[k] - U[k]) for k in range(order))
    f.x = [x[j] + C[j] * innovation / S for j in range(order)]
    f.P = [[P[j][k] - C[j] * C[k] / S for k in range(order)] for j in range(order)]


def imm_update(f: ManoeuvreIMM, measurements, h: float, inputs) -> None:
    """The measurements ``(i, z, r)`` of one frame, of the state ``len(inputs)`` steps ago,
    on the IMM ``f`` (module docstring); ``inputs`` the held inputs of the steps since."""
    n = len(inputs)
    if n == 0:
        for i, z, r in measurements:
            f.update(i, z, r)
        return
    tau = n * h
    un0, un1 = input_effect(inputs, h)
    bn = input_noise(n, h, f.sigma_u)
    d0, d1 = f._U0 - un0, f._U1 - un1  # U_e = F(-tau) (U - U_n)
    f._U0, f._U1 = d0 - tau * d1, d1
    d00, d01, d11 = f._b00 - bn[0], f._b01 - bn[1], f._b11 - bn[2]  # B_e = F(-tau) D F(-tau)^T
    f._b00, f._b01, f._b11 = d00 - 2.0 * tau * d01 + tau * tau * d11, d01 - tau * d11, d11
    f._T = max(f._T - tau, 0.0)
    for i, z, r in measurements:  # (the IMM has predicted since its last cycle: not open)
        f.update(i, z, r)
    fast_forward(f, tau, (un0, un1), bn)


def fast_forward(f: ManoeuvreIMM, tau: float, effect, noise) -> None:
    """The IMM just updated (or reset) at a time ``tau`` ago, predicted to now: its
    accumulators restarted with the steps since (``effect`` U_n, ``noise`` B_n)."""
    f._open = False
    f._T = tau
    f._U0, f._U1 = effect
    f._b00, f._b01, f._b11 = noise
    x0, x1, x2 = f._x0
    f.x = [x0 + tau * x1 + 0.5 * tau * tau * x2 + f._U0, x1 + tau * x2 + f._U1, x2]
