"""Attitude and gyro bias from the gyroscope, accelerometer, magnetometer and (while it is
good) the GPS velocity: a nonlinear complementary filter on SO(3) with a bias integral
(Mahony, Hamel, Pflimlin 2008, "Nonlinear complementary filters on the special orthogonal
group"), velocity-aided while the GPS is in use (Hua 2010, "Attitude estimation for
accelerated vehicles using GPS/INS measurements"). Plain floats: it runs at 1 kHz.

With R the body-to-inertial rotation (z up), omega_m the gyro reading, f the accelerometer's
specific force (body), m the magnetometer's field (body) and e3 = (0, 0, 1)::

    q' = q (0, omega_m - b + c) / 2,     b' = -k_I c_tilt - (k_mag / 4) c_yaw,   c = c_tilt + c_yaw

discretised per sample as a prediction with the gyro to the sample's time, then the
correction from that sample (a correction computed before the prediction would lag the
measurements by one step: an error of |omega| h, 0.06 deg at 1 rad/s and 1 kHz).

The correction c (body frame) has two parts:

* **tilt, GPS in use** (velocity-aided): the velocity observer ``v' = R f - g e3 + k_v
  (v_gps - v)`` integrates the accelerometer rotated by the estimate; a tilt error delta
  makes it drift as ``(R f) x delta`` and the innovation ``nu = v_gps - v`` reveals it with
  the vehicle's acceleration included (no assumption that it is small)::

      c_tilt = R^T w,   w = (k_1 / g) (R f) x nu  with its inertial z part removed

  Linearised at hover per tilt axis: ``nu' = -k_v nu + g delta``, ``delta' = -k_1 nu +
  beta``, ``beta' = -k_I k_1 nu`` (beta the bias error): the characteristic polynomial
  ``s^3 + k_v s^2 + g k_1 s + g k_1 k_I``; the gains put its three poles at -p
  (``vel_bandwidth`` p; ``align_gain`` during the alignment): ``k_v = 3p, k_1 = 3p^2 / g,
  k_I = p / 3``.
  A receiver publishes at its own rate and its outputs hold in between: a held sample is the
  velocity of its own instant, so ``nu`` is taken once, when a new sample comes (against the
  observer's velocity of that step), and held until the next one. Compared with the
  observer's velocity of every later step, the held sample would read the vehicle's own
  acceleration since its instant as a tilt error (at 5 Hz a mean lag of 0.1 s: about
  2 mrad under 1.5 m/s^2 of acceleration oscillating near 1 Hz).
* **tilt, GPS out of use** (gravity-referenced): the direction of f against the estimated
  vertical ``v_b = R^T e3``, weighted by how close |f| is to g::

      c_tilt = k_acc w_f (f / |f|) x v_b,   w_f = max(0, 1 - ||f| - g| / (acc_band g))

  per axis ``s^2 + k_acc s + k_acc k_I`` with ``k_I = k_acc / 4`` (a double pole at
  -k_acc/2). Under a sustained horizontal acceleration a this reference is off by atan(a/g)
  (f = a + g e3, and on a multirotor it is mostly thrust, along z_b), which a small k_acc
  low-passes, not removes (docs/sensors.md, "Errors in flight"): k_acc is small once the gyro
  bias is known, from the GPS or from the alignment (``align_gain`` instead while no GPS has
  aided yet).
* **yaw** (magnetometer): the field rotated to the inertial frame ``m_I = R m``, its
  horizontal angle against the declination D, applied about the inertial vertical only (the
  magnetometer never tilts the estimate), its bias integral ``k_mag / 4`` (during the
  alignment ``max(k_mag, align_gain)``)::

      c_yaw = k_mag wrap(D - atan2(m_Iy, m_Ix)) R^T e3

The outputs are the Euler angles of q, the bias-corrected rates ``omega_m - b`` and the yaw
Euler rate ``psi' = (sin(phi) q + cos(phi) r) / cos(theta)`` (eq 5); psi is unwrapped
(continuous), as the plant's. The first step with a usable accelerometer aligns the estimate:
roll and pitch from f, yaw from the levelled m (one sample's noise tilts it by about
sigma_f / g, 0.3 deg for the BMI088 at 1 kHz, which the alignment then takes out; a mean
over several samples would be no better in flight, where f is mostly thrust). The
**alignment** is the first ``align_time`` seconds: every loop at least
as fast as ``align_gain`` (double poles at -align_gain/2, or triple at -align_gain), so that
the gyro bias is learned before the slow gravity reference would have to carry it (a bias
error beta tilts that one by beta / k_acc); it is meant for a vehicle at rest or hovering.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..geometry import wrap_angle
from ..parameters import parameter
from . import quaternion as quat
from .gps import GpsMonitor


@dataclass(frozen=True)
class AttitudeParameters:
    """The filter's tuning and the reference field (the AttitudeEstimator's parameters)."""

    k_acc: float = parameter(
        0.02, "gain of the gravity reference, GPS out of use (bias gain k_acc/4)", "1/s"
    )
    align_time: float = parameter(10.0, "the alignment: every loop as fast as align_gain", "s")
    align_gain: float = parameter(
        2.0, "the alignment's gains (gravity, heading) and velocity-aided pole", "1/s"
    )
    acc_band: float = parameter(
        0.1, "accelerometer weight 0 where ||f| - g| >= acc_band g (1 at |f| = g)", "1"
    )
    vel_bandwidth: float = parameter(
        0.5, "pole p of the velocity-aided tilt loop (GPS in use): gains 3p, 3p^2/g, p/3", "rad/s"
    )
    k_mag: float = parameter(0.3, "gain of the magnetometer's heading (bias gain k_mag/4)", "1/s")
    bias_limit: float = parameter(0.05, "largest gyro-bias estimate per axis", "rad/s")
    mag_declination: float = parameter(
        0.0, "angle of the field's horizontal part from the inertial x axis, about +z", "rad"
    )
    gps_gate: float = parameter(
        1.0, "GPS velocity refused farther than this from the estimate or the last", "m/s"
    )
    gps_max_accel: float = parameter(30.0, "largest plausible GPS velocity change rate", "m/s2")
    gps_timeout: float = parameter(0.5, "GPS out of use after so long without a good sample", "s")
    g: float = parameter(9.81, "gravitational acceleration", "m/s2")

    def check(self) -> None:
        """Raise ValueError naming the first bad parameter."""
        for name in ("k_acc", "align_time", "align_gain", "acc_band",
                     "vel_bandwidth", "k_mag", "bias_limit", "gps_gate",
                     "gps_max_accel", "gps_timeout", "g"):  # fmt: skip
            value = getattr(self, name)
            if not (value >= 0.0 and math.isfinite(value)):
                raise ValueError(f"{name} = {value}: expected a finite number >= 0")
        for name in ("acc_band", "g", "gps_gate", "gps_max_accel", "gps_timeout"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} = {getattr(self, name)}: expected > 0")
        if not math.isfinite(self.mag_declination):
            raise ValueError(f"mag_declination = {self.mag_declination}: expected a number")


class ComplementaryFilter:
    """The filter of the module docstring. ``step`` once per sample; read the attributes.

    Attributes
    ----------
    q : tuple of 4 floats
        Attitude quaternion (body -> inertial).
    bias : list of 3 floats
        Gyro-bias estimate, rad/s (body axes).
    phi, theta, psi, p, q_rate, r, psi_dot : float
        The outputs (rad, rad/s).
    gps_used : bool
        The GPS velocity aided the last step.
    aligned : bool
        The first usable accelerometer sample has set the attitude.
    """

    def __init__(self, params: AttitudeParameters):
        params.check()
        self.params = params
        self._vel_gains = [_velocity_gains(p, params.g)
                           for p in (params.align_gain, params.vel_bandwidth)]  # fmt: skip
        self.gps = GpsMonitor(params.gps_gate, params.gps_max_accel, params.gps_timeout)
        self.q = (1.0, 0.0, 0.0, 0.0)
        self.bias = [0.0, 0.0, 0.0]
        self.v = [0.0, 0.0, 0.0]
        self.aligned = False
        self._start = 0.0  # when the filter aligned (the alignment counts from it)
        self.gps_used = False
        self._gps_ever = False  # the GPS has aided (the bias is learned: no fast alignment)
        self._gps_sample = None  # the last GPS velocity read (a new one differs from it)
        self._nu = (0.0, 0.0, 0.0)  # the innovation of the last new accepted sample, held
        self.phi = self.theta = self.psi = 0.0
        self.p = self.q_rate = self.r = self.psi_dot = 0.0

    def align(self, f, m) -> bool:
        """Roll and pitch from the specific force f (at rest: ``f = g R^T e3``), yaw from the
        field m levelled by them; False (nothing set) when f is too weak to tell."""
        fx, fy, fz = f
        if fx * fx + fy * fy + fz * fz < (0.5 * self.params.g) ** 2:
            return False
        phi = math.atan2(fy, fz)
        theta = math.atan2(-fx, math.sqrt(fy * fy + fz * fz))
        # the field levelled: Ry(theta) Rx(phi) m = Rz(psi)^T m_I, at angle D - psi
        cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
        mx, my, mz = m
        lx = ct * mx + st * (sf * my + cf * mz)
        ly = cf * my - sf * mz
        psi = self.params.mag_declination - math.atan2(ly, lx) if lx or ly else 0.0
        self.q = quat.from_euler(phi, theta, wrap_angle(psi))
        self.aligned = True
        self._outputs(0.0, 0.0, 0.0, first=True)
        return True

    def step(self, now: float, h: float, gyro, f, m, v_gps, gps_valid: bool = True) -> None:
        """One sample: gyro (rad/s), f (m/s2), m (any unit), v_gps (m/s, inertial) held
        over the step ``h`` ending at ``now``."""
        if not self.aligned:
            self._start = now
            if not self.align(f, m):
                return
        pr = self.params
        since = now - self._start
        aligning = since <= pr.align_time
        b = self.bias
        gx, gy, gz = gyro
        # predict to ``now`` with the gyro, then correct: the measurements are of ``now``
        q = quat.integrate(self.q, gx - b[0], gy - b[1], gz - b[2], h)
        R = quat.rotation(q)
        fx, fy, fz = f
        # the accelerometer in the inertial frame, R f
        fix = R[0][0] * fx + R[0][1] * fy + R[0][2] * fz
        fiy = R[1][0] * fx + R[1][1] * fy + R[1][2] * fz
        fiz = R[2][0] * fx + R[2][1] * fy + R[2][2] * fz
        sample = tuple(v_gps)
        fresh, self._gps_sample = sample != self._gps_sample, sample
        accept, reset = self.gps.update(now, sample, gps_valid, self.v)
        v = self.v
        if reset:
            v[0], v[1], v[2] = v_gps
        self.gps_used = accept
        self._gps_ever = self._gps_ever or accept
        if not accept:
            self._nu = (0.0, 0.0, 0.0)
        elif fresh or reset:  # a new sample: its innovation, held until the next one
            self._nu = (v_gps[0] - v[0], v_gps[1] - v[1], v_gps[2] - v[2])
        if self.gps.in_use:  # velocity-aided tilt
            nx, ny, nz = self._nu
            k_v, k_1, k_i = self._vel_gains[not aligning]
            k = k_1 / pr.g
            wx = k * (fiy * nz - fiz * ny)  # (k_1/g) (R f) x nu, inertial z part removed
            wy = k * (fiz * nx - fix * nz)
            # c_tilt = R^T w
            cx = R[0][0] * wx + R[1][0] * wy
            cy = R[0][1] * wx + R[1][1] * wy
            cz = R[0][2] * wx + R[1][2] * wy
            v[0] += h * (fix + k_v * nx)
            v[1] += h * (fiy + k_v * ny)
            v[2] += h * (fiz - pr.g + k_v * nz)
        else:  # gravity-referenced tilt, weighted by |f| against g
            norm = math.sqrt(fx * fx + fy * fy + fz * fz)
            weight = 1.0 - abs(norm - pr.g) / (pr.acc_band * pr.g)
            cx = cy = cz = 0.0
            k_acc = pr.align_gain if aligning and not self._gps_ever else pr.k_acc
            k_i = 0.25 * k_acc  # critically damped: a double pole at -k_acc/2
            if weight > 0.0 and norm > 0.0:
                k = k_acc * weight / norm
                bx, by, bz = R[2]  # v_b = R^T e3: the third row of R
                cx = k * (fy * bz - fz * by)  # (f / |f|) x v_b
                cy = k * (fz * bx - fx * bz)
                cz = k * (fx * by - fy * bx)
            v[0] += h * fix  # dead reckoning, for when the GPS comes back
            v[1] += h * fiy
            v[2] += h * (fiz - pr.g)
        # the heading: the field's horizontal angle in the inertial frame against D
        mx, my, mz = m
        mix = R[0][0] * mx + R[0][1] * my + R[0][2] * mz
        miy = R[1][0] * mx + R[1][1] * my + R[1][2] * mz
        yx = yy = yz = 0.0
        k_mag = max(pr.k_mag, pr.align_gain) if aligning else pr.k_mag
        if mix or miy:
            e = k_mag * wrap_angle(pr.mag_declination - math.atan2(miy, mix))
            yx, yy, yz = e * R[2][0], e * R[2][1], e * R[2][2]  # about R^T e3
        limit, k_im = pr.bias_limit, 0.25 * k_mag  # critically damped heading
        for i, (c_tilt, c_yaw) in enumerate(((cx, yx), (cy, yy), (cz, yz))):
            value = b[i] - h * (k_i * c_tilt + k_im * c_yaw)
            b[i] = limit if value > limit else (-limit if value < -limit else value)
        self.q = quat.integrate(q, cx + yx, cy + yy, cz + yz, h)  # the correction over h
        self._outputs(gx - b[0], gy - b[1], gz - b[2])

    def _outputs(self, px: float, py: float, pz: float, first: bool = False) -> None:
        phi, theta, psi = quat.to_euler(self.q)
        self.phi, self.theta = phi, theta
        self.psi = psi if first else self.psi + wrap_angle(psi - self.psi)  # unwrapped
        self.p, self.q_rate, self.r = px, py, pz
        self.psi_dot = (math.sin(phi) * py + math.cos(phi) * pz) / math.cos(theta)  # (eq 5)


def _velocity_gains(p: float, g: float) -> tuple[float, float, float]:
    """``(k_v, k_1, k_I)`` putting the three poles of the velocity-aided tilt loop at -p."""
    return 3.0 * p, 3.0 * p * p / g, p / 3.0
