"""The sliding mode controller's hot numerics (eq 3, 11-13, 21-26): one loop's reaching law,
the thrust command, the attitude references, the torques, the rotor mixing and the whole
law of :class:`fmus.controller.SlidingModeControllerModel` (its docstring states the maths).

Free functions on plain floats and tuples, :mod:`math` only, typed for mypyc: the same source
runs as Python or compiled (``fmus.kernels``). ``math.hypot`` and ``math.asin`` are looked up
on the module at run time (mypyc compiles neither into a C call): Python's ``hypot`` is not
the C library's (they differ in the last bit on about 0.6 % of inputs), and a compiled call to
the C one would change the results.
"""

from __future__ import annotations

import math

#: one loop's gains in reaching_law's order: lambda, K, D, Phi, q
Gains = tuple[float, float, float, float, float]
Quad = tuple[float, float, float, float]
_PI = math.pi
_TWO_PI = 2.0 * math.pi


def _probe() -> None:
    """A function whose type tells whether this module runs compiled."""


#: True when this module is the mypyc-compiled extension, False when it runs as Python
COMPILED: bool = not hasattr(_probe, "__code__")


def wrap_angle(a: float) -> float:
    """``a`` wrapped to [-pi, pi) (:func:`estimators.geometry.wrap_angle`)."""
    return (a + _PI) % _TWO_PI - _PI


def sat(s: float, phi: float) -> float:
    """``sat(s/phi)`` = clip(s/phi, -1, 1); ``phi = 0`` gives ``sign(s)`` (sign(0) = 0)."""
    if phi > 0.0:
        v = s / phi
        return 1.0 if v > 1.0 else (-1.0 if v < -1.0 else v)
    return 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)


def reaching_law(
    e: float,
    de: float,
    lam: float,
    K: float,
    D: float,
    Phi: float,
    q: float,
    feedforward: float = -0.0,
) -> tuple[float, float]:
    """One loop's sliding surface and exponential reaching law: ``(S, v)`` with

        S = e' + lambda e                                              (eq 12-13)
        v = feedforward + lambda e' + (K + D) sat(S/Phi) + q S         (eq 21-24)

    the loop's acceleration demand before the ``1/g`` of eq (22). ``feedforward`` is the
    ``x_d'' - f`` part of eq (22) that the caller knows (gravity and drag for the outer loop);
    the sum is evaluated left to right in the order written. Its default ``-0.0`` is the
    exact additive identity (``-0.0 + x`` is ``x`` for every ``x``, signed zeros included).
    """
    S = de + lam * e  # (eq 12-13)
    return S, feedforward + lam * de + (K + D) * sat(S, Phi) + q * S  # (eq 21-24)


def integral_reaching_law(
    e: float,
    de: float,
    integral: float,
    ki: float,
    gains: Gains,
    feedforward: float,
    dt: float,
) -> tuple[float, float, float]:
    """:func:`reaching_law` on the integral sliding surface, ``(S, v, integral)``::

        S = e' + lambda e + ki int(e dt)
        v = feedforward + ki e + lambda e' + (K + D) sat(S/Phi) + q S

    (S' = e'' + lambda e' + ki e with the reaching law of eq 21). The integral grows only
    inside the boundary layer, |S| < Phi (conditional integration: no wind-up during a large
    approach; with Phi = 0 it never grows). ``ki = 0`` is :func:`reaching_law` exactly.
    """
    lam, K, D, Phi, q = gains
    if ki == 0.0:
        S, v = reaching_law(e, de, lam, K, D, Phi, q, feedforward)
        return S, v, integral
    S = de + lam * e + ki * integral
    v = feedforward + ki * e + lam * de + (K + D) * sat(S, Phi) + q * S
    if abs(S) < Phi:
        integral += e * dt
    return S, v, integral


def thrust(
    a_z: float, phi: float, theta: float, m: float, b: float, w_min: float, w_max: float
) -> tuple[float, float]:
    """``(U1, clip)`` for the vertical acceleration demand ``a_z`` (gravity included), eq (26)
    (:func:`fmus.controller.thrust_command` states it)."""
    a_z = max(a_z, 0.0)  # thrust cannot pull downwards
    cc = max(math.cos(phi) * math.cos(theta), 0.5)  # keep the division bounded
    U1_max = 4.0 * b * w_max * w_max
    U1_min = 4.0 * b * w_min * w_min
    U1_req = m * a_z / cc  # (eq 26) U1 = m a_z / (c(phi) c(theta))
    clip = 1.0 if U1_req > U1_max else (-1.0 if U1_req < U1_min else 0.0)
    return min(max(U1_req, U1_min), U1_max), clip


def attitude_references(
    fx: float, fy: float, U1: float, psi: float, tilt_max: float
) -> tuple[float, float, bool]:
    """Roll and pitch references from the horizontal force demand ``(fx, fy) = m (a_x, a_y)``.

    ``ux = fx / U1``, ``uy = fy / U1`` (eq 26) are scaled down, direction kept, to at most
    ``sin(tilt_max)``, then eq (11) with the arcsin arguments clamped to the same bound::

        phi_ref   = arcsin(ux sin(psi) - uy cos(psi))
        theta_ref = arcsin((ux cos(psi) + uy sin(psi)) / cos(phi_ref))

    Returns ``(phi_ref, theta_ref, limited)``; ``limited`` is True when the tilt limit cut the
    demand (an outer loop's integrator must not wind up then).
    """
    thrust_ = max(U1, 1e-9)
    ux = fx / thrust_  # (eq 26) ux = m a_x / U1
    uy = fy / thrust_  # (eq 26) uy = m a_y / U1
    h_max = math.sin(tilt_max)
    h: float = math.hypot(ux, uy)  # Python's hypot (see the module docstring)
    limited = h > h_max
    if limited:  # tilt limit, direction kept
        ux *= h_max / h
        uy *= h_max / h
    spsi, cpsi = math.sin(psi), math.cos(psi)
    phi_ref: float = math.asin(min(max(ux * spsi - uy * cpsi, -h_max), h_max))  # (eq 11)
    st = (ux * cpsi + uy * spsi) / math.cos(phi_ref)
    theta_ref: float = math.asin(min(max(st, -h_max), h_max))  # (eq 11)
    return phi_ref, theta_ref, limited


def torques(
    v_phi: float,
    v_theta: float,
    v_psi: float,
    rates: tuple[float, float, float],
    inertia: Quad,
    friction: tuple[float, float, float],
    w: Quad,
) -> tuple[float, float, float]:
    """``(U2, U3, U4)`` from the attitude loops' demands and the rigid-body terms (eq 26;
    :func:`fmus.controller.attitude_torques` states it). ``inertia``: (Ixx, Iyy, Izz, Jr);
    ``friction``: (kfax, kfay, kfaz); ``w``: the previously commanded rotor speeds."""
    p, q, r = rates
    Ixx, Iyy, Izz, Jr = inertia
    kfax, kfay, kfaz = friction
    w1, w2, w3, w4 = w
    Wr = -w1 + w2 - w3 + w4  # (eq 7)
    return (
        Ixx * v_phi - (Iyy - Izz) * q * r + Jr * Wr * q + kfax * p * abs(p),
        Iyy * v_theta - (Izz - Ixx) * p * r - Jr * Wr * p + kfay * q * abs(q),
        Izz * v_psi - (Ixx - Iyy) * p * q + kfaz * r * abs(r),
    )


def mix(
    U1: float,
    U2: float,
    U3: float,
    U4: float,
    b: float,
    l: float,
    d: float,
    w_min: float,
    w_max: float,
) -> tuple[float, float, float, float, float, float, float, float]:
    """Rotor speeds from the wrenches, inverting eq (3), clipped with priorities.

    With ``A = U1/b``, ``B = U2/(l b)``, ``C = U3/(l b)``, ``E = U4/d`` and ``s_i = w_i^2``,
    eq (3) reads ``s3 - s1 = B``, ``s4 - s2 = C``, ``P + Q = A``, ``P - Q = E`` with the pair
    sums ``P = s1 + s3``, ``Q = s2 + s4``; hence ``s1 = (P - B)/2``, ``s3 = (P + B)/2``,
    ``s2 = (Q - C)/2``, ``s4 = (Q + C)/2``. Every ``s_i`` must lie in [lo, hi] = [w_min^2,
    w_max^2]. Priorities, applied in this order so that the result is always feasible:

    1. roll and pitch torque (attitude stability): |B|, |C| <= hi - lo;
    2. thrust: A clipped to [Pmin + Qmin, Pmax + Qmax], where P must lie in
       [2 lo + |B|, 2 hi - |B|] and Q in [2 lo + |C|, 2 hi - |C|];
    3. yaw torque last: P = (A + E)/2 clipped so that P and Q = A - P stay feasible.

    Returns ``(w1, w2, w3, w4, U1, U2, U3, U4)`` with the wrenches actually produced.
    """
    lo, hi = w_min * w_min, w_max * w_max
    span = hi - lo
    lb = l * b
    B = min(max(U2 / lb, -span), span)
    C = min(max(U3 / lb, -span), span)
    p_min, p_max = 2.0 * lo + abs(B), 2.0 * hi - abs(B)
    q_min, q_max = 2.0 * lo + abs(C), 2.0 * hi - abs(C)
    A = min(max(U1 / b, p_min + q_min), p_max + q_max)
    P = 0.5 * (A + U4 / d)
    P = min(max(P, max(p_min, A - q_max)), min(p_max, A - q_min))
    Q = A - P
    s1 = min(max(0.5 * (P - B), lo), hi)
    s3 = min(max(0.5 * (P + B), lo), hi)
    s2 = min(max(0.5 * (Q - C), lo), hi)
    s4 = min(max(0.5 * (Q + C), lo), hi)
    return (
        math.sqrt(s1),
        math.sqrt(s2),
        math.sqrt(s3),
        math.sqrt(s4),
        b * (s1 + s2 + s3 + s4),  # (eq 3)
        lb * (s3 - s1),  # (eq 3)
        lb * (s4 - s2),  # (eq 3)
        d * (s1 - s2 + s3 - s4),  # (eq 3)
    )


#: the order of law()'s ``inputs``: errors, desired yaw, attitude, body rates, velocity, the
#: desired acceleration x_d'' of eq (22)
INPUTS = ("ex", "ey", "ez", "dex", "dey", "dez", "psi_d", "phi", "theta", "psi", "p", "q", "r",
          "vx", "vy", "vz", "ddx_d", "ddy_d", "ddz_d")  # fmt: skip
#: the order of law()'s ``params``: the nominal model, the tilt limit, then per loop x, y, z,
#: phi, theta, psi its gains lambda, K, D, Phi, q, then the integral gains of x, y, z
PARAMS = (
    "m", "g", "kftx", "kfty", "kftz", "b", "l", "d", "w_min", "w_max",
    "Ixx", "Iyy", "Izz", "Jr", "kfax", "kfay", "kfaz", "tilt_max",
    *(f"{gain}_{loop}" for loop in ("x", "y", "z", "phi", "theta", "psi")
      for gain in ("lambda", "K", "D", "Phi", "q")),
    "lambda_i_x", "lambda_i_y", "lambda_i_z",
)  # fmt: skip
#: the order of law()'s result
OUTPUTS = ("w1", "w2", "w3", "w4", "U1", "U2", "U3", "U4", "phi_ref", "theta_ref",
           "S_x", "S_y", "S_z", "S_phi", "S_theta", "S_psi")  # fmt: skip


def law(
    inputs: tuple[float, ...],
    params: tuple[float, ...],
    w: Quad,
    integrals: tuple[float, float, float],
    dt: float,
) -> tuple[
    float, float, float, float, float, float, float, float,
    float, float, float, float, float, float, float, float,
    float, float, float,
]:  # fmt: skip
    """The whole SMC of Fig. 3: outer loop, eq (11) references, inner loop, mixing.

    ``inputs``: the values of :data:`INPUTS`, ``params`` those of :data:`PARAMS`; ``w``: the
    rotor speeds commanded at the previous step; ``integrals``: the x, y, z error integrals
    of the integral surfaces (:func:`integral_reaching_law`), advanced by ``dt``. Returns the
    values of :data:`OUTPUTS`, then the three integrals.
    """
    ex, ey, ez, dex, dey, dez, psi_d, phi, theta, psi, p, q, r, vx, vy, vz = inputs[:16]
    ddx_d, ddy_d, ddz_d = inputs[16:19]
    m, g, kftx, kfty, kftz, b, l, d, w_min, w_max = params[:10]
    Ixx, Iyy, Izz, Jr, kfax, kfay, kfaz, tilt_max = params[10:18]
    lx, Kx, Dx, Px, qx, ly, Ky, Dy, Py, qy, lz, Kz, Dz, Pz, qz = params[18:33]
    lf, Kf, Df, Pf, qf, lt, Kt, Dt, Pt, qt, ls, Ks, Ds, Ps, qs = params[33:48]
    kix, kiy, kiz = params[48:51]
    Ix, Iy, Iz = integrals

    # -- outer loop: altitude -> U1 (eq 24, 26; x_d'' - f = g + (kftz/m) vz + z_d'') --------
    # (x_d'' added last: with x_d'' = 0 the sum is the printed law's, bit for bit)
    ff_z = g + kftz / m * vz + ddz_d
    S_z, a_z, Iz = integral_reaching_law(ez, dez, Iz, kiz, (lz, Kz, Dz, Pz, qz), ff_z, dt)
    U1, _ = thrust(a_z, phi, theta, m, b, w_min, w_max)  # (eq 26)

    # -- outer loop: horizontal -> ux, uy (eq 24, 26: x_d'' - f = (kft/m) v + x_d'') ----------
    ff_x, ff_y = kftx / m * vx + ddx_d, kfty / m * vy + ddy_d
    S_x, a_x, Ix = integral_reaching_law(ex, dex, Ix, kix, (lx, Kx, Dx, Px, qx), ff_x, dt)
    S_y, a_y, Iy = integral_reaching_law(ey, dey, Iy, kiy, (ly, Ky, Dy, Py, qy), ff_y, dt)
    phi_ref, theta_ref, _ = attitude_references(m * a_x, m * a_y, U1, psi, tilt_max)

    # -- inner loop: attitude -> U2, U3, U4 (eq 12, eq 9: e' = -p, -q, -r) --------------------
    S_phi, v_phi = reaching_law(phi_ref - phi, -p, lf, Kf, Df, Pf, qf)
    S_th, v_th = reaching_law(theta_ref - theta, -q, lt, Kt, Dt, Pt, qt)
    S_psi, v_psi = reaching_law(wrap_angle(psi_d - psi), -r, ls, Ks, Ds, Ps, qs)
    U2, U3, U4 = torques(
        v_phi, v_th, v_psi, (p, q, r), (Ixx, Iyy, Izz, Jr), (kfax, kfay, kfaz), w
    )  # (eq 26)

    # -- mixing (eq 3 inverted) -----------------------------------------------------------------
    w1, w2, w3, w4, U1, U2, U3, U4 = mix(U1, U2, U3, U4, b, l, d, w_min, w_max)
    return (
        w1, w2, w3, w4, U1, U2, U3, U4, phi_ref, theta_ref,
        S_x, S_y, S_z, S_phi, S_th, S_psi, Ix, Iy, Iz,
    )  # fmt: skip
