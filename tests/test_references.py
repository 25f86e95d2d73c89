"""Independent references for the models and the master's checks: each number here
comes from something other than the code under test (a hand derivation in another form, a
closed form, scipy or OpenCV), never from the project's code restated.

- the SMC law at a tilted attitude with rotor inertia: the thrust's vertical component (the
  body z axis from scipy's rotations) equals m a_z, the references' horizontal force equals
  m (a_x, a_y), and the torques are the rigid-body Euler equations in vector form (numpy's
  cross products) that make the plant's angular acceleration the demanded one;
- the target-motion filter's process noise against Van Loan's matrix exponential of the
  continuous system (scipy.linalg.expm);
- the projection with fu != fn (and u0 != n0) against OpenCV's camera matrix (cv2.projectPoints);
- wind stationarity over seeds: at t = 0 the turbulence has the steady-state variance and lag
  covariance of its state space (scipy's continuous Lyapunov solver);
- the NaN/inf check of outputs read only for recording, in the node and through a run;
- the archive's zip-bomb limits and the config-size limit of docs/security.md.
"""

from __future__ import annotations

import math
import zipfile

import cv2
import numpy as np
import pytest
from scipy.linalg import expm, solve_continuous_lyapunov
from scipy.spatial.transform import Rotation

from estimators.geometry import TARGET_HALF_SIDE
from estimators.imaging import projection
from estimators.parameters import CameraIntrinsics
from estimators.tracking.target_motion import KinematicFilter, input_gain, process_noise
from fmus.controller import SlidingModeControllerModel
from fmus.kernels import plant, smc
from fmus.wind import WindModel
from orchestrator.config import yaml_text
from orchestrator.errors import ConfigError, FmuError, OutputError
from orchestrator.fmi import archive
from tests.helpers.references import van_loan

# -- the sliding mode controller --------------------------------------------------------------

#: a tilted attitude with body rates, errors, velocities and a target acceleration (SI units)
STATE = dict(
    ex=0.3, ey=-0.2, ez=0.05, dex=-0.1, dey=0.05, dez=-0.02, psi_d=0.35,
    phi=0.12, theta=-0.09, psi=0.3, p=0.25, q=-0.3, r=0.15,
    vx=0.8, vy=-0.4, vz=0.1, ddx_d=0.05, ddy_d=-0.03, ddz_d=0.02,
)  # fmt: skip
#: the rotor speeds commanded at the previous step (rad/s): Wr = -w1 + w2 - w3 + w4 = -40
W_PREVIOUS = (240.0, 215.0, 235.0, 220.0)


def nominal():
    """The controller's default parameters (its nominal model and gains) by name."""
    model = SlidingModeControllerModel()
    return {name: getattr(model, name) for name in smc.PARAMS}


def body_z(phi, theta, psi):
    """The body z axis in the inertial frame: ZYX Euler angles through scipy."""
    return Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()[:, 2]


def demand(e, de, lam, K, D, Phi, q, feedforward=0.0):
    """The reaching law of docs/control.md: v = ff + lambda e' + (K + D) sat(S / Phi) + q S."""
    S = de + lam * e
    return feedforward + lam * de + (K + D) * np.clip(S / Phi, -1.0, 1.0) + q * S


def law_outputs(c, state=STATE, w=W_PREVIOUS):
    inputs = tuple(state[name] for name in smc.INPUTS)
    params = tuple(c[name] for name in smc.PARAMS)
    out = smc.law(inputs, params, w, (0.0, 0.0, 0.0), 1e-3)
    return dict(zip(smc.OUTPUTS, out[:16]))


def test_the_smc_law_at_a_tilted_attitude_with_rotor_inertia_by_hand():
    c, s = nominal(), STATE
    out = law_outputs(c)
    # no limit is active at this state: the rotor speeds lie inside their range, the tilt
    # inside tilt_max, so the wrenches produced are the ones demanded
    w = np.array([out[f"w{i}"] for i in range(1, 5)])
    assert np.all(w > c["w_min"] + 1.0) and np.all(w < c["w_max"] - 1.0), w
    # the outer loop's demands, from docs/control.md
    m, g = c["m"], c["g"]
    a_z = demand(s["ez"], s["dez"], *(c[f"{k}_z"] for k in ("lambda", "K", "D", "Phi", "q")),
                 g + c["kftz"] / m * s["vz"] + s["ddz_d"])  # fmt: skip
    a_x = demand(s["ex"], s["dex"], *(c[f"{k}_x"] for k in ("lambda", "K", "D", "Phi", "q")),
                 c["kftx"] / m * s["vx"] + s["ddx_d"])  # fmt: skip
    a_y = demand(s["ey"], s["dey"], *(c[f"{k}_y"] for k in ("lambda", "K", "D", "Phi", "q")),
                 c["kfty"] / m * s["vy"] + s["ddy_d"])  # fmt: skip
    # thrust: its vertical component at the actual attitude is m a_z (the tilt compensated:
    # U1 = m a_z / (cos phi cos theta), about 1.1 % above m a_z here)
    U1 = out["U1"]
    assert U1 * body_z(s["phi"], s["theta"], s["psi"])[2] == pytest.approx(m * a_z, rel=1e-12)
    assert U1 > 1.01 * m * a_z
    # attitude references: the same thrust along the referenced body z axis gives the
    # horizontal force m (a_x, a_y) (eq 11 inverts eq 8 at the measured heading)
    horizontal = U1 * body_z(out["phi_ref"], out["theta_ref"], s["psi"])[:2]
    assert horizontal == pytest.approx([m * a_x, m * a_y], rel=1e-12)
    assert math.acos(math.cos(out["phi_ref"]) * math.cos(out["theta_ref"])) < c["tilt_max"]
    # inner loop: the torques are the Euler equations J W' = tau - W x J W - W x h - kfa W|W|
    # solved for W' = v (the demanded angular acceleration), h = (0, 0, Jr Wr) the rotors'
    # angular momentum, in vector form
    v = np.array([
        demand(out["phi_ref"] - s["phi"], -s["p"],
               *(c[f"{k}_phi"] for k in ("lambda", "K", "D", "Phi", "q"))),
        demand(out["theta_ref"] - s["theta"], -s["q"],
               *(c[f"{k}_theta"] for k in ("lambda", "K", "D", "Phi", "q"))),
        demand(math.remainder(s["psi_d"] - s["psi"], math.tau), -s["r"],
               *(c[f"{k}_psi"] for k in ("lambda", "K", "D", "Phi", "q"))),
    ])  # fmt: skip
    J = np.diag([c["Ixx"], c["Iyy"], c["Izz"]])
    W = np.array([s["p"], s["q"], s["r"]])
    w1, w2, w3, w4 = W_PREVIOUS
    h = np.array([0.0, 0.0, c["Jr"] * (-w1 + w2 - w3 + w4)])
    kfa = np.array([c["kfax"], c["kfay"], c["kfaz"]])
    tau = J @ v + np.cross(W, J @ W) + np.cross(W, h) + kfa * W * np.abs(W)
    assert [out["U2"], out["U3"], out["U4"]] == pytest.approx(tau, rel=1e-9, abs=1e-15)
    # the gyroscopic part, 7.2e-4 N m against U2 of 0.18 N m: its sign flipped would move U2
    # by 0.8 %, ten million times the tolerance
    assert abs(np.cross(W, h)[0]) > 0.003 * abs(out["U2"])
    # and the rotor speeds make these wrenches (eq 3: U1 = b sum w^2, U2 = l b (w3^2 - w1^2),
    # U3 = l b (w4^2 - w2^2), U4 = d (w1^2 - w2^2 + w3^2 - w4^2))
    s1, s2, s3, s4 = w**2
    lb = c["l"] * c["b"]
    produced = [c["b"] * (s1 + s2 + s3 + s4), lb * (s3 - s1), lb * (s4 - s2),
                c["d"] * (s1 - s2 + s3 - s4)]  # fmt: skip
    assert produced == pytest.approx([U1, out["U2"], out["U3"], out["U4"]], rel=1e-9)


def test_the_smc_torques_make_the_plants_angular_acceleration_the_demanded_one():
    """Through the plant's own equations (a second model of the same physics): with the
    controller's torques and the rotors spinning as the controller assumed, p', q', r' are
    the demands v at a tilted attitude, rotor inertia included."""
    c, s = nominal(), STATE
    rates = (s["p"], s["q"], s["r"])
    inertia = (c["Ixx"], c["Iyy"], c["Izz"], c["Jr"])
    friction = (c["kfax"], c["kfay"], c["kfaz"])
    v = (3.0, -2.0, 0.5)
    U2, U3, U4 = smc.torques(*v, rates, inertia, friction, W_PREVIOUS)
    state = (0.0, 0.0, 5.0, 0.0, 0.0, 0.0, s["phi"], s["theta"], s["psi"], *rates)
    w1, w2, w3, w4 = W_PREVIOUS
    wrench = (6.0, U2, U3, U4, -w1 + w2 - w3 + w4)
    constants = (c["m"], *inertia, c["kftx"], c["kfty"], c["kftz"], *friction, c["g"])
    derivative = plant.derivatives(state, wrench, constants, (0.0,) * 9)  # still air, undisturbed
    assert derivative[9:] == pytest.approx(v, rel=1e-12)


@pytest.mark.parametrize("phi, theta", [(0.0, 0.0), (0.3, 0.0), (-0.2, 0.25), (1.2, 0.9)])
def test_the_thrust_command_compensates_the_tilt_down_to_its_floor(phi, theta):
    """U1 cos(phi) cos(theta) = m a_z, the cosine product floored at 0.5 (docs/control.md)."""
    m, b, w_max, a_z = 0.65, 3.13e-5, 320.0, 9.0
    U1, clip = smc.thrust(a_z, phi, theta, m, b, 0.0, w_max)
    tilt = max(body_z(phi, theta, 0.0)[2], 0.5)
    assert U1 * tilt == pytest.approx(m * a_z, rel=1e-12) and clip == 0.0
    assert smc.thrust(1e3, phi, theta, m, b, 0.0, w_max) == (4 * b * w_max**2, 1.0)
    assert smc.thrust(-5.0, phi, theta, m, b, 10.0, w_max) == (4 * b * 100.0, -1.0)


# -- the target-motion filter's process noise -------------------------------------------------


@pytest.mark.parametrize("order", [2, 3])
@pytest.mark.parametrize("h, q, sigma_u", [(1e-3, 0.05, 0.05), (0.033, 2.0, 0.3), (0.5, 1.0, 0.0)])
def test_the_process_noise_is_van_loans_expm_of_the_continuous_system(order, h, q, sigma_u):
    _F, G, Q = van_loan(order, h, q, sigma_u)
    assert np.allclose(process_noise(order, h, q, sigma_u), Q, rtol=1e-10, atol=1e-300)
    assert np.allclose(input_gain(order, h), G, rtol=1e-12, atol=0)


@pytest.mark.parametrize("order", [2, 3])
def test_the_filter_predicts_as_the_continuous_system_discretized_by_expm(order):
    """x <- F x + G u, P <- F P F^T + Q with F, G, Q from expm (not the filter's own Q)."""
    h, q, sigma_u = 0.02, 0.7, 0.2
    F, G, Q = van_loan(order, h, q, sigma_u)
    ours = KinematicFilter(order, q, sigma_u)
    x0, std = [0.5, -0.2, 0.1][:order], [0.3, 1.0, 0.5][:order]
    ours.reset(x0, std)
    x, P = np.array(x0), np.diag(np.square(std))
    rng = np.random.default_rng(3)
    for u in rng.normal(size=50):
        ours.predict(float(u), h)
        x, P = F @ x + G * u, F @ P @ F.T + Q
    assert np.allclose(ours.x, x, rtol=1e-10) and np.allclose(ours.P, P, rtol=1e-9)


# -- the projection with fu != fn -------------------------------------------------------------

#: an anisotropic camera (fu = 500 px, fn = 400 px) with the principal point off centre
ANISOTROPIC = CameraIntrinsics(f=0.004, kx=125000.0, ky=100000.0, u0=331.0, n0=229.0)


def opencv_pixels(R_c, O_c, points, cam: CameraIntrinsics):
    K = np.array([[cam.fu, 0.0, cam.u0], [0.0, cam.fn, cam.n0], [0.0, 0.0, 1.0]])
    rvec, _ = cv2.Rodrigues(np.asarray(R_c).T)
    tvec = -np.asarray(R_c).T @ np.asarray(O_c)
    uv, _ = cv2.projectPoints(np.asarray(points, dtype=float), rvec, tvec, K, np.zeros(5))
    return uv.reshape(-1, 2)


def test_the_projection_with_fu_not_fn_is_opencvs():
    rng = np.random.default_rng(7)
    for _ in range(20):
        attitude = rng.uniform(-0.3, 0.3, 3)
        R_c, O_c = projection.camera_pose(*rng.uniform(-3, 3, 2), rng.uniform(3, 20), *attitude)
        points = np.column_stack([rng.uniform(-4, 4, (30, 2)), rng.uniform(-0.5, 0.5, 30)])
        u, n, Z = projection.project_points(R_c, O_c, points, ANISOTROPIC)
        assert np.all(Z > 0)
        np.testing.assert_allclose(np.column_stack([u, n]),
                                   opencv_pixels(R_c, O_c, points, ANISOTROPIC),
                                   rtol=0, atol=1e-7)  # fmt: skip


def test_the_plane_homography_with_fu_not_fn_maps_ground_points_to_opencvs_pixels():
    R_c, O_c = projection.camera_pose(1.0, -2.0, 9.0, 0.1, -0.15, 0.7)
    ground = np.array([[x, y, 0.3] for x in (-2.0, 0.5, 3.0) for y in (-3.0, 0.0, 1.5)])
    H = projection.plane_homography(R_c, O_c, 0.3, ANISOTROPIC)
    mapped = (H @ np.column_stack([ground[:, :2], np.ones(len(ground))]).T).T
    pixels = mapped[:, :2] / mapped[:, 2:]
    np.testing.assert_allclose(pixels, opencv_pixels(R_c, O_c, ground, ANISOTROPIC), atol=1e-7)
    assert np.allclose(projection.intrinsic_matrix(ANISOTROPIC), [[500.0, 0, 331.0],
                                                                  [0, 400.0, 229.0],
                                                                  [0, 0, 1]])  # fmt: skip


def test_a_random_view_with_fu_not_fn_puts_the_whole_target_where_opencv_projects_it():
    rng = np.random.default_rng(11)
    for _ in range(10):
        _att, R_c, O_c, target, u, n = projection.random_view(rng, cam=ANISOTROPIC)
        vertices = projection.target_vertices(target, TARGET_HALF_SIDE)
        expected = opencv_pixels(R_c, O_c, vertices, ANISOTROPIC)
        np.testing.assert_allclose(np.column_stack([u, n]), expected, atol=1e-7)
        assert np.all((expected > 2.0) & (expected < [ANISOTROPIC.width - 2.0,
                                                      ANISOTROPIC.height - 2.0]))  # fmt: skip


# -- wind: stationary from t = 0 ----------------------------------------------------------------

SEEDS = 6000
#: sigma and scale length of each component, and a frozen field passing at 4 m/s
WIND = dict(sigma_u=1.5, sigma_v=1.1, sigma_w=0.7, L_u=60.0, L_v=40.0, L_w=12.0, V_ref=4.0)


def dryden_state_space(sigma, length, speed, order):
    """(A, B, C) of the Dryden shaping filter driven by unit white noise (one-sided spectrum
    1 per rad/s: intensity pi), from its transfer function (MIL-F-8785C)."""
    tau = length / speed
    if order == 1:  # sigma sqrt(2 L / (pi V)) / (1 + tau s)
        k = sigma * math.sqrt(2.0 * tau / math.pi)
        return np.array([[-1.0 / tau]]), np.array([[1.0]]), np.array([[k / tau]])
    # sigma sqrt(L / (pi V)) (1 + sqrt(3) tau s) / (1 + tau s)^2, controllable canonical form
    k = sigma * math.sqrt(tau / math.pi)
    a1, a0 = 2.0 / tau, 1.0 / tau**2
    A = np.array([[0.0, 1.0], [-a0, -a1]])
    C = np.array([[k / tau**2, k * math.sqrt(3.0) / tau]])
    return A, np.array([[0.0], [1.0]]), C


def steady_state(sigma, length, speed, order, lag):
    """(variance, covariance at ``lag`` seconds) of the stationary output: the state
    covariance from the continuous Lyapunov equation A P + P A^T + pi B B^T = 0."""
    A, B, C = dryden_state_space(sigma, length, speed, order)
    P = solve_continuous_lyapunov(A, -math.pi * B @ B.T)
    return (C @ P @ C.T).item(), (C @ expm(A * lag) @ P @ C.T).item()


def test_the_turbulence_is_stationary_from_t0_over_seeds():
    """Over 6000 seeds the wind at t = 0 has the steady-state variance of each component
    (sigma^2: the integral of its spectrum) and, one 0.8 s step later, its steady-state lag
    covariance; an initial state at rest would give variance 0 at t = 0.

    Tolerance: the relative standard error of a sample variance of n normal values is
    sqrt(2 / n) = 1.8 %; the bound is 4.5 of them (8 %); the lag covariance is checked as a
    correlation, whose standard error is below 1 / sqrt(n) = 0.013 (bound 0.05)."""
    lag = 0.8
    at_zero, later = [], []
    for seed in range(SEEDS):
        model = WindModel()
        for name, value in WIND.items():
            setattr(model, name, value)
        model.seed = seed
        model.initialize()
        at_zero.append((model.wx, model.wy, model.wz))
        model.step(0.0, lag)
        later.append((model.wx, model.wy, model.wz))
    at_zero, later = np.array(at_zero), np.array(later)
    components = [("u", 1, 0), ("v", 2, 1), ("w", 2, 2)]  # wind_direction 0: u = x, v = y
    for name, order, column in components:
        sigma, length = WIND[f"sigma_{name}"], WIND[f"L_{name}"]
        variance, covariance = steady_state(sigma, length, WIND["V_ref"], order, lag)
        assert variance == pytest.approx(sigma**2, rel=1e-9)  # the Dryden normalisation
        for sample in (at_zero[:, column], later[:, column]):
            assert np.var(sample) == pytest.approx(variance, rel=0.08), name
            assert abs(np.mean(sample)) < 4.0 * sigma / math.sqrt(SEEDS), name
        measured = np.mean(at_zero[:, column] * later[:, column]) / variance
        assert measured == pytest.approx(covariance / variance, abs=0.05), name


# -- the NaN/inf check of outputs read only for recording -------------------------------------


class _Batch:
    def __init__(self, values, function="fmi2GetReal"):
        self.values, self.function = list(values), function

    def call(self):
        return 0


@pytest.mark.parametrize("bad", [math.inf, -math.inf, math.nan])
def test_a_recorded_only_output_that_is_not_finite_fails_the_row(bad):
    from orchestrator.engine.node import Node, read_cold
    from orchestrator.fmi.protocol import Instance
    from orchestrator.fmi.versions import FMI2

    node = Node("c", Instance("c", FMI2), 1, 1e-3, lambda t, h: 0)
    cold = _Batch([1.0, 2.0, 3.0])
    node.add_get(cold, ["a", "b", "y"], hot=False, checked=True)
    read_cold([node], 0.0)  # finite: nothing said
    node.fresh, cold.values[2] = True, bad
    with pytest.raises(OutputError, match=rf"component c: output y is {bad} \(at t = 0.5 s\)"):
        read_cold([node], 0.5)


def test_a_recorded_only_output_that_overflows_to_inf_fails_the_run(test_fmus):
    """Through the engine: CGain's y = k u, recorded and connected to nothing (a cold get),
    overflows to +inf when the integrator's u passes 1.8 (k = 1e308): the run fails there."""
    from quadtrack import run

    config = {
        "experiment": {"stop": 0.02},
        "components": {
            "src": {"fmu": str(test_fmus["QttIntegrator"]), "start": {"u": 100.0}},
            "c": {"fmu": str(test_fmus["CGain"]), "parameters": {"k": 1.0e308}},
        },
        "connections": ["src.y -> c.u"],
        "record": {"variables": ["src.y", "c.y"]},
    }
    with pytest.raises(OutputError, match=r"component c: output y is inf \(at t = 0.018 s\)"):
        run(config)
    config["components"]["c"]["parameters"]["k"] = 1.0e307  # 1e307 * 2 stays finite
    assert np.all(np.isfinite(run(config)["c.y"]))


# -- the archive's and the config's limits (docs/security.md) ---------------------------------


def _zip(path, entries):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in entries:
            zf.writestr(name, data)
    return path


def _claim_sizes(path, size):
    """Rewrite every central-directory entry's uncompressed size to ``size`` (what a zip bomb
    declares: the sizes the extraction would write)."""
    raw = bytearray(path.read_bytes())
    start = 0
    while (start := raw.find(b"PK\x01\x02", start)) >= 0:
        raw[start + 24:start + 28] = size.to_bytes(4, "little")
        start += 4
    path.write_bytes(bytes(raw))


def test_an_archive_that_claims_more_than_4_gib_is_refused_before_writing(tmp_path):
    bomb = _zip(tmp_path / "bomb.fmu", [("modelDescription.xml", "<a/>"), ("big", b"0" * 100)])
    _claim_sizes(bomb, 3 << 30)  # two entries of 3 GiB each: 6 GiB > MAX_EXTRACTED (4 GiB)
    assert sum(i.file_size for i in zipfile.ZipFile(bomb).infolist()) > archive.MAX_EXTRACTED
    target = tmp_path / "out"
    with pytest.raises(FmuError, match=r"unpacks to 6442450944 bytes in 2 entries.*zip bomb"):
        archive.safe_extract(bomb, target)
    assert not target.exists()


@pytest.mark.parametrize("extra", [0, 1])
def test_the_unpacked_size_limit_is_inclusive(tmp_path, monkeypatch, extra):
    """At the limit it extracts, one byte over it is refused (the limit lowered to 10 kB
    for the test: the same comparison as at 4 GiB)."""
    monkeypatch.setattr(archive, "MAX_EXTRACTED", 10_000)
    entries = [("modelDescription.xml", b"x" * 1000), ("resources/zeros", bytes(9000 + extra))]
    path = _zip(tmp_path / "a.fmu", entries)
    if extra:
        with pytest.raises(FmuError, match=r"unpacks to 10001 bytes in 2 entries"):
            archive.safe_extract(path, tmp_path / "out")
        assert not (tmp_path / "out").exists()
    else:
        assert (archive.safe_extract(path, tmp_path / "out") / "resources" / "zeros").is_file()


@pytest.mark.parametrize("extra", [0, 1])
def test_the_entry_limit_is_inclusive(tmp_path, monkeypatch, extra):
    """100 000 entries (docs/security.md); lowered to 50 for the test, the same comparison."""
    assert archive.MAX_ENTRIES == 100_000
    monkeypatch.setattr(archive, "MAX_ENTRIES", 50)
    path = _zip(tmp_path / "many.ssp", [(f"{i}", b"") for i in range(50 + extra)])
    if extra:
        with pytest.raises(FmuError, match=r"in 51 entries, more than the .* 50 entries"):
            archive.safe_extract(path, tmp_path / "out")
        assert not (tmp_path / "out").exists()
    else:
        assert len(list(archive.safe_extract(path, tmp_path / "out").iterdir())) == 50


def test_a_config_of_more_than_8_mib_is_refused_and_of_8_mib_is_read(tmp_path):
    assert yaml_text.MAX_CONFIG_BYTES == 8 << 20  # the number docs/security.md gives
    head = b"experiment: {stop: 0.01}\n"
    path = tmp_path / "big.yaml"
    path.write_bytes(head + b"#" * (yaml_text.MAX_CONFIG_BYTES - len(head) - 1) + b"\n")
    assert yaml_text.read_text(path).startswith("experiment")  # exactly 8 MiB: read
    with open(path, "ab") as handle:
        handle.write(b"\n")
    with pytest.raises(ConfigError, match=r"8388609 bytes, expected a YAML config of at most "
                                          r"8388608 bytes"):  # fmt: skip
        yaml_text.read_text(path)
