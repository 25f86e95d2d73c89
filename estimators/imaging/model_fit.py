"""A model fit of the target's image (numpy only): the image of a rectangle of the levelled
image, blurred, fitted to the grey levels of a window around a candidate.

Where the cuts and the four independent line fits of :mod:`estimators.imaging.corners` fail
(a target of 4 to 8 px, a 3 x 6 px sliver near the edge of a tilted image, a small target
under motion blur, a target merged with dark ground at every cut) the target's known shape is
the strongest prior left: its image is that of a square of the levelled image (eq 37), of the
side the altimeter predicts, through the levelling homography. This module fits that image,
with the sides free to differ (a rectangle, so that the fit measures the aspect rather than
assumes it), to every pixel of the window at once.

The model, at the ideal pixel ``p = (u, n, 1)``:

* the rectangle of the levelled image: centre ``c``, heading ``psi``, half sides ``a, b``;
  its side ``k`` (``k = 0..3``, normal ``m_k = (cos, sin)(psi + k pi / 2)``, half side ``h_k``
  = ``a, b, a, b``) is the levelled line ``l_k = (-m_k, m_k . c + h_k)``, positive inside;
  through the levelling homography ``G = K R_vc K^-1`` (image to levelled) its image is the
  line ``L_k = G^T l_k`` (lines map to lines), scaled to ``|L_k[:2]| = 1``, so that
  ``s_k = L_k . p`` is the exact signed distance [image px] of ``p`` to the side's image;
* the blur: side ``k``'s edge profile ``F_k(s_k)`` is the step convolved with two boxes
  along its normal, the base ``v = sqrt(1 + 12 b^2)`` (the pixel's footprint and the optics'
  blur ``b``, a box of their variance) and the exposure's motion across the side ``w_k``
  (``w_a`` for sides 0 and 2, ``w_b`` for 1 and 3: the blur is measured, not told): a
  quadratic spline of variance ``(v^2 + w_k^2) / 12`` (:func:`_model`);
* the coverage ``C = prod_k F_k`` (exact for a blur separable along a right-angled corner's
  two sides; an approximation otherwise);
* the grey ``I = g0 + g1 x + g2 y + delta C``: a ground that may slope across the window
  (the ground's texture at scales larger than the target) and the target's contrast
  ``delta`` (negative: the image is searched for a dark target), first solved in closed
  form (weighted linear least squares), then stepped with the geometry.

The eight nonlinear parameters ``(c, psi, ln a, ln b, ln b_optics, ln w_a, ln w_b)`` (the
centre counts two) and the four of the grey are fitted by Levenberg-Marquardt on the
model's closed-form derivatives (a few dozen numpy calls per iteration whatever the
window's size), with Tukey's biweight on the residuals (scale: 1.4826 times their median
absolute deviation): the pixels of dark ground merged with the target, of a neighbour or of
an impulse weigh nothing.
"""

from __future__ import annotations

import math

import numpy as np

#: Levenberg-Marquardt: iterations, first damping, its factors on failure and success.
ITERATIONS = 16
DAMPING, DAMPING_UP, DAMPING_DOWN = 1e-2, 6.0, 0.3
#: Tukey's biweight constant [robust sigmas]: residuals beyond it weigh nothing; at the
#: first iteration ANNEAL times wider, then ANNEAL / iteration times (at least 1).
TUKEY = 4.685
ANNEAL = 4.0
#: Blur bounds [px]: the smallest (a sharp edge is the pixel's footprint alone) and the
#: largest (a motion of ~20 px) standard deviation of the fitted blur along an axis.
MIN_BLUR, MAX_BLUR = 0.05, 6.0
#: Half sides stay within these factors of the expected half side.
SIZE_RANGE = (0.3, 3.0)
#: Convergence: largest change of a corner [px] below which the fit has converged.
CONVERGED_PX = 0.005
#: Headings tried at a start without one (over a quarter turn, the rectangle's period).
HEADINGS = 12


def levelling(R_vc, cam) -> np.ndarray:
    """``G = K R_vc K^-1``: ideal image pixels to levelled pixels (eq 37), homogeneous; the
    identity without ``R_vc``."""
    if R_vc is None:
        return np.eye(3)
    K = np.array([[cam.fu, 0.0, cam.u0], [0.0, cam.fn, cam.n0], [0.0, 0.0, 1.0]])
    return K @ np.asarray(R_vc, dtype=float) @ np.linalg.inv(K)


def to_levelled(G: np.ndarray, points) -> np.ndarray:
    """Levelled pixels (k, 2) of ideal image points (k, 2)."""
    p = np.asarray(points, dtype=float) @ G[:, :2].T + G[:, 2]
    return p[:, :2] / p[:, 2:3]


def corners_of(theta, G: np.ndarray) -> np.ndarray:
    """Ideal image corners (4, 2) of the rectangle ``theta = (cx, cy, psi, ln a, ln b, ...)``
    of the levelled image: ``c + a m_0 +- b m_1`` through ``G^-1``."""
    cx, cy, psi, la, lb = (float(v) for v in theta[:5])
    a, b = math.exp(la), math.exp(lb)
    m0 = np.array([math.cos(psi), math.sin(psi)])
    m1 = np.array([-m0[1], m0[0]])
    lev = np.array([(cx, cy)]) + np.array([a * m0 + b * m1, -a * m0 + b * m1,
                                           -a * m0 - b * m1, a * m0 - b * m1])  # fmt: skip
    q = np.column_stack([lev, np.ones(4)]) @ np.linalg.inv(G).T
    return q[:, :2] / q[:, 2:3]


def _model(theta: np.ndarray, G: np.ndarray, p: np.ndarray, derivatives: bool = True):
    """Coverage ``C`` (P,) of one blurred rectangle at the pixels ``p`` (3, P), its
    derivatives (8, P) with respect to ``theta`` (None without ``derivatives``) and the sides'
    edge-profile standard deviations (4,) [px].

    Side ``k``'s profile is the step convolved with two boxes along its normal: the base
    ``v = sqrt(1 + 12 b^2)`` (the pixel's footprint and the optics' blur ``b``, a box of
    their variance) and the motion's ``w_k`` (the exposure's motion across the side; ``w_a``
    for sides 0 and 2, ``w_b`` for 1 and 3): the quadratic spline
    ``F(s) = (R(s + A) - R(s + B) - R(s - B) + R(s - A)) / (2 v w)``, ``R(x) = max(x, 0)^2``,
    ``A = (v + w) / 2``, ``B = |v - w| / 2`` (0 below ``-A``, 1 beyond ``A``); its variance
    ``(v^2 + w^2) / 12``. The derivatives in closed form: ``dC = sum_k dF_k prod_{j != k} F_j``,
    ``dF_k = F_k' ds_k`` for the geometry (``ds_k = dL_k . p``, the derivative of the unit
    image line ``L_k = L~ / |L~[:2]|`` of ``L~ = G^T l_k``), through ``A``, ``B`` and the scale
    for the blur."""
    cx, cy, psi = (float(x) for x in theta[:3])
    half = np.exp(theta[[3, 4, 3, 4]])
    phi = psi + np.array([0.0, 0.5, 1.0, 1.5]) * math.pi
    c, sn = np.cos(phi), np.sin(phi)
    lev = np.column_stack([-c, -sn, c * cx + sn * cy + half])  # (4, 3) levelled lines
    raw = lev @ G
    rho = np.hypot(raw[:, 0], raw[:, 1])
    lines = raw / rho[:, None]
    b = math.exp(float(theta[5]))
    v = math.sqrt(1.0 + 12.0 * b * b)
    w = np.exp(theta[[6, 7, 6, 7]])
    A, B = 0.5 * (v + w), 0.5 * np.abs(v - w)
    scale = 0.5 / (v * w)
    sigma = np.sqrt((v * v + w * w) / 12.0)
    s = lines.astype(np.float32) @ p  # (4, P) signed image distances inside
    a32, b32 = A.astype(np.float32)[:, None], B.astype(np.float32)[:, None]
    pa, pb = np.maximum(s + a32, 0.0), np.maximum(s + b32, 0.0)
    ma, mb = np.maximum(s - a32, 0.0), np.maximum(s - b32, 0.0)
    k32 = scale.astype(np.float32)[:, None]
    F = (pa * pa - pb * pb - mb * mb + ma * ma) * k32
    pre = [None, F[0], F[0] * F[1], None]
    pre[3] = pre[2] * F[2]
    cover = pre[3] * F[3]
    if not derivatives:
        return cover, None, sigma
    suf = [None, F[2] * F[3], F[3], None]
    suf[0] = F[1] * suf[1]
    others = np.vstack([suf[0], pre[1] * suf[1], pre[2] * suf[2], pre[3]])  # prod_{j != k}
    dFds = 2.0 * (pa - pb - mb + ma) * k32  # (4, P)
    dFdA = 2.0 * (pa - ma) * k32
    dFdB = 2.0 * (mb - pb) * k32
    # the geometry: d lev / d (cx, cy, psi, ln a, ln b) per side (4, 5, 3)
    dlev = np.zeros((4, 5, 3))
    dlev[:, 0, 2], dlev[:, 1, 2] = c, sn
    dlev[:, 2] = np.column_stack([sn, -c, -sn * cx + c * cy])
    dlev[[0, 2], 3, 2] = half[[0, 2]]
    dlev[[1, 3], 4, 2] = half[[1, 3]]
    draw = dlev @ G  # (4, 5, 3)
    dlines = (draw - lines[:, None, :] * np.einsum("kj,kij->ki", lines[:, :2],
                                                   draw[:, :, :2])[..., None]) / rho[:, None, None]
    ds = (dlines.astype(np.float32).reshape(20, 3) @ p).reshape(4, 5, -1)
    dC = np.empty((8, p.shape[1]), np.float32)
    dC[:5] = np.einsum("kp,kjp->jp", dFds * others, ds)
    # the blur: v through b (theta 5), w_k through theta 6 (sides 0, 2) and 7 (sides 1, 3)
    sign = np.sign(v - w)
    dv = 12.0 * b * b / v
    dF_db = (dFdA * (0.5 * dv) + dFdB * (0.5 * dv * sign).astype(np.float32)[:, None]
             - F * np.float32(dv / v))  # fmt: skip
    dF_dw = (dFdA * (0.5 * w).astype(np.float32)[:, None]
             - dFdB * (0.5 * w * sign).astype(np.float32)[:, None] - F)  # fmt: skip
    dC[5] = np.einsum("kp,kp->p", dF_db, others)
    part = dF_dw * others
    dC[6] = part[0] + part[2]
    dC[7] = part[1] + part[3]
    return cover, dC, sigma


def _weights(residual: np.ndarray, widen: float = 1.0) -> np.ndarray:
    """Tukey's biweight of residuals (P,), scale 1.4826 times their median absolute value,
    its constant ``widen`` times TUKEY."""
    scale = 1.4826 * float(np.median(np.abs(residual))) + 1e-3
    z = residual / (widen * TUKEY * scale)
    return np.where(np.abs(z) < 1.0, (1.0 - z * z) ** 2, 0.0)


class Window:
    """The pixels a fit sees: grey levels (P,), ideal coordinates relative to the window's
    centre ``p0`` (homogeneous, (3, P): small numbers, so that float32 distances keep their
    precision) and the ground basis ``1, x, y`` (3, P), x and y over the window's half side;
    every ``step``-th pixel of ``sub`` along both axes.
    ``local(G)`` is the levelling of the relative coordinates, ``G T(p0)``."""

    def __init__(self, sub: np.ndarray, origin, to_ideal=None, step: int = 1):
        r0, c0 = origin
        h, w = sub.shape
        grey = sub[::step, ::step]  # every step-th pixel: a large window's fit costs less
        hs, ws = grey.shape
        u = np.tile(step * np.arange(ws, dtype=float) + 0.5 + c0, hs)
        n = np.repeat(step * np.arange(hs, dtype=float) + 0.5 + r0, ws)
        if to_ideal is not None:
            u, n = to_ideal(u, n)
        self.centre = (c0 + 0.5 * w, r0 + 0.5 * h)
        self.half = 0.5 * max(h, w)
        self.grey = grey.astype(np.float32).ravel()
        x, y = u - self.centre[0], n - self.centre[1]
        self.p = np.vstack([x, y, np.ones_like(u)]).astype(np.float32)
        self.basis = np.vstack([np.ones_like(u), x / self.half, y / self.half]).astype(np.float32)

    def local(self, G: np.ndarray) -> np.ndarray:
        shift = np.array([[1.0, 0.0, self.centre[0]], [0.0, 1.0, self.centre[1]], [0, 0, 1.0]])
        return G @ shift

    def keep(self, mask: np.ndarray) -> None:
        """Only the pixels of ``mask`` (P,) from now on."""
        self.grey, self.p, self.basis = self.grey[mask], self.p[:, mask], self.basis[:, mask]

    def band(self, lines: np.ndarray, width: float) -> np.ndarray:
        """The pixels within ``width`` px of a rectangle's outline (its image lines (4, 3))."""
        s = (lines @ self.p).min(axis=0)
        return np.abs(s) <= width


def _solve_photometry(cover, win: Window, weight):
    """Coefficients (4,) of ``grey ~ basis . beta[:3] + beta[3] cover``, weighted least
    squares."""
    X = np.vstack([win.basis, cover[None, :]])  # (4, P)
    Xw = X * weight
    A = Xw @ X.T + 1e-6 * np.eye(4)
    return np.linalg.solve(A.astype(float), (Xw @ win.grey).astype(float))


def _residual(theta, G, win: Window, beta):
    cover, _, _ = _model(theta, G, win.p, derivatives=False)
    return win.grey - (beta[:3].astype(np.float32) @ win.basis + np.float32(beta[3]) * cover)


def _clamp(theta: np.ndarray, half: float) -> np.ndarray:
    lo, hi = math.log(SIZE_RANGE[0] * half), math.log(SIZE_RANGE[1] * half)
    theta[..., 3:5] = np.clip(theta[..., 3:5], lo, hi)
    theta[..., 5:8] = np.clip(theta[..., 5:8], math.log(MIN_BLUR), math.log(MAX_BLUR))
    return theta


def heading(sub: np.ndarray, G: np.ndarray, centre_px) -> float:
    """The heading [rad, modulo a quarter turn] of a square in the window ``sub`` from its
    gradients: a square's four sides have normals at ``psi + k pi / 2``, so the angles ``t``
    of its edges' gradients share ``4 t = 4 psi``: ``psi = arg(sum |g|^2 e^(4 i t)) / 4``,
    the gradients (central differences) taken to the levelled image by the transpose of the
    levelling's inverse Jacobian at ``centre_px`` (a covector)."""
    f = sub.astype(np.float32)
    gu = f[1:-1, 2:] - f[1:-1, :-2]
    gn = f[2:, 1:-1] - f[:-2, 1:-1]
    p = G @ np.array([centre_px[0], centre_px[1], 1.0])
    q = p[:2] / p[2]
    J = (G[:2, :2] - np.outer(q, G[2, :2])) / p[2]  # d levelled / d image
    M = np.linalg.inv(J).T.astype(np.float32)  # gradients: g_lev = J^-T g_img
    x = M[0, 0] * gu + M[0, 1] * gn
    y = M[1, 0] * gu + M[1, 1] * gn
    # (x + i y)^4 / |g|^2 = |g|^2 e^(4 i t)
    x2, y2, xy = x * x, y * y, x * y
    norm = x2 + y2 + np.float32(1e-6)
    re = float(np.sum(((x2 - y2) ** 2 - 4.0 * xy * xy) / norm))
    im = float(np.sum(4.0 * xy * (x2 - y2) / norm))
    return 0.25 * math.atan2(im, re)


def start(centre, half: float, psi: float, blur: float = 0.3, motion: float = 1.5):
    """A first parameter vector (8,): a square of half side ``half`` [levelled px] at the
    levelled ``centre`` of heading ``psi``, blurred by ``blur`` px and a motion of ``motion``
    px across each side."""
    return np.array([centre[0], centre[1], psi, math.log(half), math.log(half),
                     math.log(blur), math.log(motion), math.log(motion)])  # fmt: skip


def fit(win: Window, G, theta0: np.ndarray, half: float, band: float | None = None):
    """Levenberg-Marquardt from ``theta0`` (the module docstring) on the pixels of ``win``
    (only those within ``band`` px of the first rectangle's outline, when given): the eight
    nonlinear parameters and the four of the photometry together, the residuals weighed by
    Tukey's biweight (recomputed at each iteration). Returns a dict: ``theta``, ``corners``
    (4, 2) ideal pixels, ``contrast`` (ground minus target, > 0 for a dark target),
    ``ground`` (the ground's grey at the window's centre), ``blur`` (4,) the sides'
    edge-profile standard deviations [px], ``rms`` the robust residual [grey levels] (the
    pixels weighed), ``aspect`` (a / b), ``converged``, ``iterations``; or None when the fit
    fails (not darker inside, too few pixels weighed)."""
    Gl = win.local(G)
    theta = _clamp(np.array(theta0, dtype=float), half)
    if band is not None:
        win.keep(win.band(_model_lines(theta, Gl), band))
    if len(win.grey) < 12:
        return None
    cover, _, _ = _model(theta, Gl, win.p, derivatives=False)
    weight = np.ones_like(win.grey)
    beta = _solve_photometry(cover, win, weight)
    weight = _weights(_residual(theta, Gl, win, beta), ANNEAL)
    beta = _solve_photometry(cover, win, weight)
    damping, converged, iterations = DAMPING, False, 0
    corners = corners_of(theta, Gl)
    while iterations < ITERATIONS:
        iterations += 1
        cover, dC, _ = _model(theta, Gl, win.p)
        r = win.grey - (beta[:3].astype(np.float32) @ win.basis + np.float32(beta[3]) * cover)
        # the misplaced start's edge pixels are large residuals too: the biweight narrows
        # from ANNEAL times its constant, so that they pull the outline before it judges
        weight = _weights(r, max(1.0, ANNEAL / iterations))
        if not weight.sum() > 10.0:
            return None
        J = np.vstack([dC * np.float32(beta[3]), win.basis, cover[None, :]])  # (12, P)
        Jw = J * weight
        H, g = (Jw @ J.T).astype(float), (Jw @ r).astype(float)
        current = float((r * r) @ weight)
        improved = False
        for _ in range(4):
            step = np.linalg.solve(H + damping * np.diag(np.diag(H) + 1e-9), g)
            trial, trial_beta = _clamp(theta + step[:8], half), beta + step[8:]
            r_new = _residual(trial, Gl, win, trial_beta)
            if float((r_new * r_new) @ weight) < current and trial_beta[3] < 0.0:
                theta, beta, improved = trial, trial_beta, True
                damping *= DAMPING_DOWN
                break
            damping *= DAMPING_UP
        if not improved:
            converged = True  # no step lowers the cost: a minimum
            break
        new = corners_of(theta, Gl)
        moved = float(np.max(np.hypot(*(new - corners).T)))
        corners = new
        if moved < CONVERGED_PX:
            converged = True
            break
    _, _, sigma = _model(theta, Gl, win.p, derivatives=False)
    r = _residual(theta, Gl, win, beta)
    used = weight > 0.0
    return dict(
        theta=theta,
        corners=corners_of(theta, Gl) + np.array(win.centre),
        contrast=-float(beta[3]),
        ground=float(beta[0]),
        blur=sigma,
        rms=float(np.sqrt(np.mean(r[used] ** 2))) if used.any() else math.inf,
        aspect=math.exp(float(theta[3] - theta[4])),
        converged=converged,
        iterations=iterations,
    )


def _model_lines(theta, G) -> np.ndarray:
    """The unit image lines (4, 3) of the sides of the rectangle ``theta``."""
    half = np.exp(theta[[3, 4, 3, 4]])
    phi = float(theta[2]) + np.array([0.0, 0.5, 1.0, 1.5]) * math.pi
    c, sn = np.cos(phi), np.sin(phi)
    raw = np.column_stack([-c, -sn, c * theta[0] + sn * theta[1] + half]) @ G
    return (raw / np.hypot(raw[:, 0], raw[:, 1])[:, None]).astype(np.float32)
