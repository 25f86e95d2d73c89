"""The moving references of the cross and search phases (MissionGuidance): a point that
moves toward a goal at bounded speed and acceleration, braking in time."""

from __future__ import annotations

import math


def toward(p, v, goal, v_max, a_max, dt):
    """Move a 1-D reference ``p`` (speed ``v``) toward ``goal``: |v| <= v_max, |v'| <= a_max,
    braking in time (v <= sqrt(2 a d)). Returns ``(p, v)``."""
    dist = goal - p
    d = abs(dist)
    speed = min(v_max, math.sqrt(2.0 * a_max * d), abs(v) + a_max * dt)
    if speed * dt >= d:
        return goal, 0.0
    speed = math.copysign(speed, dist)
    return p + speed * dt, speed


def toward_2d(px, py, vx, vy, gx, gy, v_max, a_max, dt):
    """2-D :func:`toward` along the straight line to (gx, gy)."""
    dx, dy = gx - px, gy - py
    d = math.hypot(dx, dy)
    if d == 0.0:
        return gx, gy, 0.0, 0.0
    speed = min(v_max, math.sqrt(2.0 * a_max * d), math.hypot(vx, vy) + a_max * dt)
    if speed * dt >= d:
        return gx, gy, 0.0, 0.0
    ux, uy = dx / d, dy / d
    return px + speed * ux * dt, py + speed * uy * dt, speed * ux, speed * uy
