"""The plant's hot numerics (eq 3, 5-8): wrenches, derivatives, RK4 step, sensor model.

Free functions on plain floats and tuples, :mod:`math` only, typed for mypyc: the same source
runs as Python or compiled (``fmus.kernels``; docs/fmus.md, "Compiled kernels"). Every
expression is the one of the model class it serves (:class:`fmus.quadrotor.QuadrotorModel`),
operand for operand, so that both give the same bits: :func:`thrust_direction` and
:func:`euler_rates` repeat those of :mod:`estimators.geometry` (a compiled module calls only its
own functions natively; ``tests/test_kernels.py`` checks that the copies agree to the last
bit).
"""

from __future__ import annotations

import math
from collections.abc import Callable

#: 12 floats: x y z vx vy vz phi theta psi p q r
State = tuple[float, float, float, float, float, float, float, float, float, float, float, float]
#: m Ixx Iyy Izz Jr kftx kfty kftz kfax kfay kfaz g
Constants = tuple[
    float, float, float, float, float, float, float, float, float, float, float, float
]
#: fdx fdy fdz tdx tdy tdz, then the wind velocity wx wy wz (the air's, inertial)
Disturbance = tuple[float, float, float, float, float, float, float, float, float]
Wrench = tuple[float, float, float, float, float]

#: OK, or why :func:`advance` stopped: a non-finite state, the Euler singularity
OK, NON_FINITE, SINGULAR = 0, 1, 2
_TWO_PI = math.tau


def _probe() -> None:
    """A function whose type tells whether this module runs compiled."""


#: True when this module is the mypyc-compiled extension, False when it runs as Python
COMPILED: bool = not hasattr(_probe, "__code__")


def thrust_direction(phi: float, theta: float, psi: float) -> tuple[float, float, float]:
    """Third column of R (eq 8): :func:`estimators.geometry.thrust_direction`."""
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    return (
        cphi * sth * cpsi + spsi * sphi,  # (eq 8) ux
        cphi * sth * spsi - sphi * cpsi,  # (eq 8) uy
        cphi * cth,  # (eq 8) uz
    )


def euler_rates(
    phi: float, theta: float, p: float, q: float, r: float
) -> tuple[float, float, float]:
    """ZYX Euler angle rates (eq 5, 7): :func:`estimators.geometry.euler_rates`."""
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    tth = sth / cth
    return (
        p + sphi * tth * q + cphi * tth * r,
        cphi * q - sphi * r,
        (sphi * q + cphi * r) / cth,
    )


def wrenches(w1: float, w2: float, w3: float, w4: float, b: float, l: float, d: float) -> Wrench:
    """Eq (3): ``(U1, U2, U3, U4, Wr)`` from the rotor speeds."""
    s1, s2, s3, s4 = w1 * w1, w2 * w2, w3 * w3, w4 * w4
    lb = l * b
    return (
        b * (s1 + s2 + s3 + s4),  # (eq 3) U1
        lb * (s3 - s1),  # (eq 3) U2
        lb * (s4 - s2),  # (eq 3) U3
        d * (s1 - s2 + s3 - s4),  # (eq 3) U4
        -w1 + w2 - w3 + w4,  # (eq 7) Wr
    )


def derivatives(s: State, wr: Wrench, c: Constants, dist: Disturbance) -> State:
    """Time derivative of the state (x y z vx vy vz phi theta psi p q r), eq (5)-(8)."""
    _, _, _, vx, vy, vz, phi, theta, psi, p, q, r = s
    U1, U2, U3, U4, Wr = wr
    m, Ixx, Iyy, Izz, Jr, kftx, kfty, kftz, kfax, kfay, kfaz, g = c
    fdx, fdy, fdz, tdx, tdy, tdz, wx, wy, wz = dist
    ux, uy, uz = thrust_direction(phi, theta, psi)  # (eq 6-8) third column of R
    # (eq 6-7) translation: thrust, linear drag on the air-relative velocity (the rotors'
    # drag; still air: wx = wy = wz = 0, the printed -kft xi'), gravity, disturbance
    ax = (ux * U1 - kftx * (vx - wx) + fdx) / m
    ay = (uy * U1 - kfty * (vy - wy) + fdy) / m
    az = (uz * U1 - kftz * (vz - wz) + fdz) / m - g
    # (eq 6-7) rotation: J W' = tau - W x JW - W x (0,0,Jr Wr) - kfa W|W| (errata: physics)
    dp = ((Iyy - Izz) * q * r - Jr * Wr * q - kfax * p * abs(p) + U2 + tdx) / Ixx
    dq = ((Izz - Ixx) * p * r + Jr * Wr * p - kfay * q * abs(q) + U3 + tdy) / Iyy
    dr = ((Ixx - Iyy) * p * q - kfaz * r * abs(r) + U4 + tdz) / Izz
    dphi, dtheta, dpsi = euler_rates(phi, theta, p, q, r)  # (eq 5, 7)
    return (vx, vy, vz, ax, ay, az, dphi, dtheta, dpsi, dp, dq, dr)


def _axpy(s: State, h: float, k: State) -> State:
    """``s + h k`` element by element."""
    return (
        s[0] + h * k[0], s[1] + h * k[1], s[2] + h * k[2], s[3] + h * k[3],
        s[4] + h * k[4], s[5] + h * k[5], s[6] + h * k[6], s[7] + h * k[7],
        s[8] + h * k[8], s[9] + h * k[9], s[10] + h * k[10], s[11] + h * k[11],
    )  # fmt: skip


def _rk4_sum(a: float, h6: float, b1: float, b2: float, b3: float, b4: float) -> float:
    return a + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)


def rk4(s: State, h: float, wr: Wrench, c: Constants, dist: Disturbance) -> State:
    """One classic Runge-Kutta 4 step of length h with the wrenches ``wr`` held."""
    h2 = 0.5 * h  # a + 0.5 * h * b is a + (0.5 * h) * b: the same arithmetic
    k1 = derivatives(s, wr, c, dist)
    k2 = derivatives(_axpy(s, h2, k1), wr, c, dist)
    k3 = derivatives(_axpy(s, h2, k2), wr, c, dist)
    k4 = derivatives(_axpy(s, h, k3), wr, c, dist)
    h6 = h / 6.0
    return (
        _rk4_sum(s[0], h6, k1[0], k2[0], k3[0], k4[0]),
        _rk4_sum(s[1], h6, k1[1], k2[1], k3[1], k4[1]),
        _rk4_sum(s[2], h6, k1[2], k2[2], k3[2], k4[2]),
        _rk4_sum(s[3], h6, k1[3], k2[3], k3[3], k4[3]),
        _rk4_sum(s[4], h6, k1[4], k2[4], k3[4], k4[4]),
        _rk4_sum(s[5], h6, k1[5], k2[5], k3[5], k4[5]),
        _rk4_sum(s[6], h6, k1[6], k2[6], k3[6], k4[6]),
        _rk4_sum(s[7], h6, k1[7], k2[7], k3[7], k4[7]),
        _rk4_sum(s[8], h6, k1[8], k2[8], k3[8], k4[8]),
        _rk4_sum(s[9], h6, k1[9], k2[9], k3[9], k4[9]),
        _rk4_sum(s[10], h6, k1[10], k2[10], k3[10], k4[10]),
        _rk4_sum(s[11], h6, k1[11], k2[11], k3[11], k4[11]),
    )


def clip(w: float, w_min: float, w_max: float) -> float:
    """``w`` clipped to [w_min, w_max]."""
    return min(max(w, w_min), w_max)


def advance(
    s: State,
    motor: tuple[float, float, float, float],
    commands: tuple[float, float, float, float],
    dt: float,
    n_substeps: int,
    motor_tau: float,
    airframe: tuple[float, float, float, float, float],
    c: Constants,
    dist: Disturbance,
    landed: bool,
) -> tuple[State, tuple[float, float, float, float], bool, float, int]:
    """The plant over one communication step ``dt``: ``n_substeps`` times the motor lag
    (first order, solved exactly), eq (3) and an RK4 step, then the ground contact.

    ``commands``: the commanded rotor speeds; ``airframe``: (b, l, d, w_min, w_max).
    Returns ``(state, motor, landed, U1, status)``: U1 of the final motor speeds, ``status``
    :data:`OK`, :data:`NON_FINITE` or :data:`SINGULAR` (pitch at +/-90 deg).
    """
    b, l, d, w_min, w_max = airframe
    m = c[0]
    g = c[11]
    fdz = dist[2]
    h = dt / n_substeps
    c1 = clip(commands[0], w_min, w_max)
    c2 = clip(commands[1], w_min, w_max)
    c3 = clip(commands[2], w_min, w_max)
    c4 = clip(commands[3], w_min, w_max)
    wr = wrenches(motor[0], motor[1], motor[2], motor[3], b, l, d)
    for _ in range(n_substeps):
        if motor_tau == 0.0:  # ideal motors
            motor = (c1, c2, c3, c4)
        else:  # w' = (w_cmd - w) / tau over h
            a = math.exp(-h / motor_tau)
            motor = (
                c1 + (motor[0] - c1) * a,
                c2 + (motor[1] - c2) * a,
                c3 + (motor[2] - c3) * a,
                c4 + (motor[3] - c4) * a,
            )
        wr = wrenches(motor[0], motor[1], motor[2], motor[3], b, l, d)
        s = rk4(s, h, wr, c, dist)
        # the ground plane z = 0: resting there until the thrust lifts the vehicle
        if s[2] > 0.0:
            landed = False
        else:
            lift = wr[0] * math.cos(s[6]) * math.cos(s[7]) + fdz
            if lift > m * g and s[5] >= 0.0:
                s = (s[0], s[1], 0.0, s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10], s[11])
            else:
                landed = True
                s = (s[0], s[1], 0.0, 0.0, 0.0, 0.0, s[6], s[7], s[8], 0.0, 0.0, 0.0)
    total = s[0] + s[1] + s[2] + s[3] + s[4] + s[5] + s[6] + s[7] + s[8] + s[9] + s[10] + s[11]
    status = OK
    if total - total != 0.0:  # a NaN or an infinity somewhere in the state
        status = NON_FINITE
    elif abs(s[7]) >= 0.5 * math.pi - 1e-9:
        status = SINGULAR
    return s, motor, landed, wr[0], status


#: the order of :func:`measure`'s outputs
OUTPUTS = (
    "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r",
    "phi_dot", "theta_dot", "psi_dot", "w1_actual", "w2_actual", "w3_actual", "w4_actual", "U1",
    "gps_x", "gps_y", "gps_z", "gps_vx", "gps_vy", "gps_vz",
    "imu_phi", "imu_theta", "imu_psi", "imu_p", "imu_q", "imu_r", "imu_psi_dot", "alt",
)  # fmt: skip


def measure(
    s: State,
    motor: tuple[float, float, float, float],
    U1: float,
    sigmas: list[float],
    random: Callable[[], float],
    spare: float | None,
) -> tuple[list[float], float | None]:
    """The plant's Real outputs (:data:`OUTPUTS`) after a step: the state, its Euler rates
    (eq 5, 7), the rotor speeds, U1, and the sensors of :func:`sensors` (``sigmas``: the
    noise of gps x y z, vx vy vz, imu phi theta psi, p q r, psi_dot, alt). Returns the values
    and the generator's ``spare``."""
    x, y, z, vx, vy, vz, phi, theta, psi, p, q, r = s
    phi_dot, theta_dot, psi_dot = euler_rates(phi, theta, p, q, r)  # (eq 5, 7)
    truth = [x, y, z, vx, vy, vz, phi, theta, psi, p, q, r, psi_dot, z]
    measured, spare = sensors(truth, sigmas, random, spare)
    out = [x, y, z, vx, vy, vz, phi, theta, psi, p, q, r, phi_dot, theta_dot, psi_dot,
           motor[0], motor[1], motor[2], motor[3], U1]  # fmt: skip
    out.extend(measured)
    return out, spare


def sensors(
    truth: list[float],
    sigmas: list[float],
    random: Callable[[], float],
    spare: float | None,
) -> tuple[list[float], float | None]:
    """sensor = truth + N(0, sigma^2) for each pair, a zero sigma drawing nothing.

    The draws are those of ``random.Random.gauss`` (Box-Muller, one value kept for the next
    call: ``spare``, returned updated), with ``random`` the generator's ``random``.
    """
    out: list[float] = []
    for i in range(len(truth)):
        sigma = sigmas[i]
        if not sigma:
            out.append(truth[i])
            continue
        z = spare
        spare = None
        if z is None:
            x2pi = random() * _TWO_PI
            g2rad = math.sqrt(-2.0 * math.log(1.0 - random()))
            z = math.cos(x2pi) * g2rad
            spare = math.sin(x2pi) * g2rad
        out.append(truth[i] + (0.0 + z * sigma))
    return out, spare


def specific_force(
    s: State, U1: float, c: Constants, dist: Disturbance, landed: bool
) -> tuple[float, float, float]:
    """What an accelerometer at the centre of mass measures, body frame (m/s2)::

        f = R^T (xi'' + g e3) = R^T (R (0, 0, U1) - diag(kft) (xi' - v_wind) + f_dist) / m (eq 6-8)

    i.e. every force but gravity, per unit mass: (0, 0, U1/m) plus the drag and the
    disturbance rotated into the body frame. At rest on the ground the ground's reaction
    carries the weight, ``f = R^T (0, 0, g)``. ``U1``: the thrust of the final motor speeds.
    """
    _, _, _, vx, vy, vz, phi, theta, psi, _, _, _ = s
    m = c[0]
    g = c[11]
    if landed:
        fx, fy, fz = 0.0, 0.0, g
    else:
        fx = (-c[5] * (vx - dist[6]) + dist[0]) / m
        fy = (-c[6] * (vy - dist[7]) + dist[1]) / m
        fz = (-c[7] * (vz - dist[8]) + dist[2]) / m
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    # R^T f with R = Rz(psi) Ry(theta) Rx(phi) (estimators.geometry.rotation_zyx): its columns
    bx = cp * ct * fx + sp * ct * fy - st * fz
    by = (cp * st * sf - sp * cf) * fx + (sp * st * sf + cp * cf) * fy + ct * sf * fz
    bz = (cp * st * cf + sp * sf) * fx + (sp * st * cf - cp * sf) * fy + ct * cf * fz
    if not landed:
        bz += U1 / m  # the thrust acts along +z_body
    return bx, by, bz
