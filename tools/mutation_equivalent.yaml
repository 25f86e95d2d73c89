# Mutants of tools/mutation.py that no test can kill because they cannot change a result:
# module -> the original line and the mutated line (stripped, as mutmut shows them) and why.
# A listed mutant does not count against the score (tools/mutation.py prints both scores).
estimators/imaging/lens.py:
  - from: "x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)"
    to: "x, y = np.asarray(x, dtype=None), np.asarray(y, dtype=float)"
    why: &asarray >-
      np.asarray without dtype=float keeps float input as it is and turns integers into
      int64, which the first product with a float coefficient turns into the same floats
      (differs only for integers beyond 3e9, where x*x overflows: not a normalised coordinate,
      and the pixel functions pass floats)
  - from: "x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)"
    to: "x, y = np.asarray(x, ), np.asarray(y, dtype=float)"
    why: *asarray
  - from: "x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)"
    to: "x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=None)"
    why: *asarray
  - from: "x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)"
    to: "x, y = np.asarray(x, dtype=float), np.asarray(y, )"
    why: *asarray
  - from: "xd, yd = np.asarray(xd, dtype=float), np.asarray(yd, dtype=float)"
    to: "xd, yd = np.asarray(xd, dtype=None), np.asarray(yd, dtype=float)"
    why: *asarray
  - from: "xd, yd = np.asarray(xd, dtype=float), np.asarray(yd, dtype=float)"
    to: "xd, yd = np.asarray(xd, ), np.asarray(yd, dtype=float)"
    why: *asarray
  - from: "xd, yd = np.asarray(xd, dtype=float), np.asarray(yd, dtype=float)"
    to: "xd, yd = np.asarray(xd, dtype=float), np.asarray(yd, dtype=None)"
    why: *asarray
  - from: "xd, yd = np.asarray(xd, dtype=float), np.asarray(yd, dtype=float)"
    to: "xd, yd = np.asarray(xd, dtype=float), np.asarray(yd, )"
    why: *asarray
fmus/kernels/smc.py:
  - from: "return 1.0 if v > 1.0 else (-1.0 if v < -1.0 else v)"
    to: "return 1.0 if v >= 1.0 else (-1.0 if v < -1.0 else v)"
    why: &clip_boundary >-
      at v = 1 (or -1) both branches return the same value: clipping at the bound is the bound
  - from: "return 1.0 if v > 1.0 else (-1.0 if v < -1.0 else v)"
    to: "return 1.0 if v > 1.0 else (-1.0 if v <= -1.0 else v)"
    why: *clip_boundary
  - from: "ddx_d, ddy_d, ddz_d = inputs[16:19]"
    to: "ddx_d, ddy_d, ddz_d = inputs[16:20]"
    why: &slice_end >-
      inputs has exactly len(INPUTS) = 19 entries and params len(PARAMS) = 51 (the FMU and
      the tests build them from those tuples): a slice ending past the end is the same slice
  - from: "kix, kiy, kiz = params[48:51]"
    to: "kix, kiy, kiz = params[48:52]"
    why: *slice_end
fmus/wind.py:
  - from: "if x >= 1.0:"
    to: "if x > 1.0:"
    why: &gamma_branch >-
      where the finite sum or the series is used changes nothing measurable: both are accurate
      to a few ulps on [1, 2] (tests/test_mutants_wind.py checks P(n, x) against scipy's
      gammainc to 1e-13 at x = 1 and 1.5); the series is needed only for small x, where the
      finite sum cancels
  - from: "if x >= 1.0:"
    to: "if x >= 2.0:"
    why: *gamma_branch
  - from: "while term > 1e-17 * total:"
    to: "while term >= 1e-17 * total:"
    why: >-
      one more term of relative size 1e-17, below the last bit of the sum
  - from: "self.c1, self.c2 = gain / tau, 0.0"
    to: "self.c1, self.c2 = gain / tau, 1.0"
    why: &order_one >-
      a first-order component (u) never leaves x2 = 0 (advance updates x2 only for order 2,
      and the stationary draw too), so its c2 multiplies 0
  - from: "self.x1 = self.x2 = 0.0"
    to: "self.x1 = self.x2 = 1.0"
    why: >-
      the initial state is overwritten by the stationary draw when sigma > 0; with sigma = 0
      value() returns 0 and advance() returns before reading it; a first-order component's x2
      is multiplied by c2 = 0
  - from: "self._h = None"
    to: "self._h = \"\""
    why: >-
      the cache key only has to differ from every step size at the first step: None and ""
      both do
  - from: "if amplitude == 0.0 or t < start or t > start + length:"
    to: "if amplitude == 0.0 or t <= start or t > start + length:"
    why: &gust_ends >-
      the 1-cosine pulse is 0 at both of its ends, 0.5 A (1 - cos 0) and 0.5 A (1 - cos 2 pi),
      math.cos(2 pi) being exactly 1.0: which branch gives the 0 there does not matter
  - from: "if amplitude == 0.0 or t < start or t > start + length:"
    to: "if amplitude == 0.0 or t < start or t >= start + length:"
    why: *gust_ends
  - from: "n1 = rng.gauss(0.0, 1.0)"
    to: "n1 = rng.gauss(0.0, )"
    why: &gauss_default >-
      random.gauss's sigma defaults to 1.0: the same call
  - from: "self.x2 = s21 * n1 + s22 * rng.gauss(0.0, 1.0)"
    to: "self.x2 = s21 * n1 + s22 * rng.gauss(0.0, )"
    why: *gauss_default
  - from: "n1 = gauss(0.0, 1.0)"
    to: "n1 = gauss(0.0, )"
    why: *gauss_default
  - from: "self.x2 = phi * (self.x2 + h * x1) + l21 * n1 + l22 * gauss(0.0, 1.0)"
    to: "self.x2 = phi * (self.x2 + h * x1) + l21 * n1 + l22 * gauss(0.0, )"
    why: *gauss_default
estimators/tracking/target_motion.py:
  - from: "g = input_gain(order, h)"
    to: "g = input_gain(None, h)"
    why: &gain_length >-
      input_gain(None, h) is the whole list (h^2/2, h, 0); only its first ``order`` entries
      are ever read
  - from: "self._G = input_gain(self.order, h)"
    to: "self._G = input_gain(None, h)"
    why: *gain_length
  - from: "self._h = math.nan"
    to: "self._h = None"
    why: &first_step >-
      the cache of G and Q only has to differ from every step size before the first
      prediction (nan and None both do); G and Q are computed there before any use
  - from: "self._Q: list[list[float]] = []"
    to: "self._Q: list[list[float]] = None"
    why: *first_step
  - from: "self._G: list[float] = []"
    to: "self._G: list[float] = None"
    why: *first_step
  - from: "self._h = h"
    to: "self._h = None"
    why: >-
      the cache is then never hit: G and Q are recomputed every step, to the same values (a
      cost, not a result)
estimators/attitude/quaternion.py:
  - from: "if half < 1e-9:  # sin(half) / norm = h / 2 to far below rounding"
    to: "if half <= 1e-9:  # sin(half) / norm = h / 2 to far below rounding"
    why: >-
      only half == 1e-9 exactly takes the other branch, where cos(half) rounds to 1.0 and
      sin(half) to half, so k = half / norm is 0.5 h to within one rounding: the same step
  - from: "sin_theta = 1.0 if sin_theta > 1.0 else (-1.0 if sin_theta < -1.0 else sin_theta)"
    to: "sin_theta = 1.0 if sin_theta >= 1.0 else (-1.0 if sin_theta < -1.0 else sin_theta)"
    why: &clamp_bound >-
      at the bound itself the clamp gives the value it already has (1.0, or -1.0)
  - from: "sin_theta = 1.0 if sin_theta > 1.0 else (-1.0 if sin_theta < -1.0 else sin_theta)"
    to: "sin_theta = 1.0 if sin_theta > 1.0 else (-1.0 if sin_theta <= -1.0 else sin_theta)"
    why: *clamp_bound
estimators/attitude/gps.py:
  - from: "self._last_time = -math.inf"
    to: "self._last_time = None"
    why: &last_time_unread >-
      never read before it is set: the first update always sees a new sample (v differs from
      the initial None), whose plausibility test is skipped for want of a previous one, and
      sets the time before the staleness test reads it
  - from: "self._last_time = -math.inf"
    to: "self._last_time = +math.inf"
    why: *last_time_unread
estimators/imaging/projection.py:
  - from: "return R @ np.diag([1.0, -1.0, -1.0]), np.array([x, y, z], dtype=float) + R @ np.asarray("
    to: "return R @ np.diag([1.0, -1.0, -1.0]), np.array([x, y, z], dtype=None) + R @ np.asarray("
    why: &float_arrays >-
      without dtype=float a float array stays as it is and integers stay int64 until the
      first product or difference with a float (the rotation, the intrinsics), which gives
      the same floats (exact for integers below 2^53); valid_pose's callers pass float
      arrays, and a non-numeric pose fails the shape or isfinite check either way
  - from: "return R @ np.diag([1.0, -1.0, -1.0]), np.array([x, y, z], dtype=float) + R @ np.asarray("
    to: "return R @ np.diag([1.0, -1.0, -1.0]), np.array([x, y, z], ) + R @ np.asarray("
    why: *float_arrays
  - from: "offset, dtype=float"
    to: "offset, dtype=None"
    why: *float_arrays
  - from: "offset, dtype=float / )"
    to: "offset, )"
    why: *float_arrays
  - from: "t = Rt @ (np.array([0.0, 0.0, z_plane]) - np.asarray(O_c, dtype=float))"
    to: "t = Rt @ (np.array([0.0, 0.0, z_plane]) - np.asarray(O_c, dtype=None))"
    why: *float_arrays
  - from: "t = Rt @ (np.array([0.0, 0.0, z_plane]) - np.asarray(O_c, dtype=float))"
    to: "t = Rt @ (np.array([0.0, 0.0, z_plane]) - np.asarray(O_c, ))"
    why: *float_arrays
  - from: "Rt = np.asarray(R_c, dtype=float).T"
    to: "Rt = np.asarray(R_c, dtype=None).T"
    why: *float_arrays
  - from: "Rt = np.asarray(R_c, dtype=float).T"
    to: "Rt = np.asarray(R_c, ).T"
    why: *float_arrays
  - from: "cp = (np.asarray(points, dtype=float) - np.asarray(O_c, dtype=float)) @ R_c  # (eq 31)"
    to: "cp = (np.asarray(points, ) - np.asarray(O_c, dtype=float)) @ R_c  # (eq 31)"
    why: *float_arrays
  - from: "cp = (np.asarray(points, dtype=float) - np.asarray(O_c, dtype=float)) @ R_c  # (eq 31)"
    to: "cp = (np.asarray(points, dtype=float) - np.asarray(O_c, dtype=None)) @ R_c  # (eq 31)"
    why: *float_arrays
  - from: "cp = (np.asarray(points, dtype=float) - np.asarray(O_c, dtype=float)) @ R_c  # (eq 31)"
    to: "cp = (np.asarray(points, dtype=float) - np.asarray(O_c, )) @ R_c  # (eq 31)"
    why: *float_arrays
  - from: "R_c = np.asarray(R_c, dtype=float)"
    to: "R_c = np.asarray(R_c, dtype=None)"
    why: *float_arrays
  - from: "R_c = np.asarray(R_c, dtype=float)"
    to: "R_c = np.asarray(R_c, )"
    why: *float_arrays
  - from: "cp = (np.asarray(points, dtype=float) - np.asarray(O_c, dtype=float)) @ R_c  # (eq 31)"
    to: "cp = (np.asarray(points, dtype=None) - np.asarray(O_c, dtype=float)) @ R_c  # (eq 31)"
    why: *float_arrays
  - from: "O_c = np.asarray(O_c, dtype=float)"
    to: "O_c = np.asarray(O_c, )"
    why: *float_arrays
  - from: "R_c = np.asarray(R_c, dtype=float)"
    to: "R_c = np.asarray(R_c, dtype=None)"
    why: *float_arrays
  - from: "R_c = np.asarray(R_c, dtype=float)"
    to: "R_c = np.asarray(R_c, )"
    why: *float_arrays
  - from: "O_c = np.asarray(O_c, dtype=float)"
    to: "O_c = np.asarray(O_c, dtype=None)"
    why: *float_arrays
  - from: "inside = (uu > margin) & (uu < cam.width - margin) & (nn > margin)"
    to: "inside = (uu > margin) & (uu <= cam.width - margin) & (nn > margin)"
    why: &continuous_bound >-
      random_view's pixel and ray bounds compare continuous random draws: equality has
      probability zero (and a ray with a zero vertical component gives a ground point at
      infinity, redrawn by the isfinite check after it)
  - from: "inside = (uu > margin) & (uu < cam.width - margin) & (nn > margin)"
    to: "inside = (uu > margin) & (uu < cam.width - margin) & (nn >= margin)"
    why: *continuous_bound
  - from: "if np.all(inside & (nn < cam.height - margin)):"
    to: "if np.all(inside & (nn <= cam.height - margin)):"
    why: *continuous_bound
  - from: "if ray[2] >= 0:"
    to: "if ray[2] > 0:"
    why: *continuous_bound
  - from: "inside = (uu > margin) & (uu < cam.width - margin) & (nn > margin)"
    to: "inside = (uu >= margin) & (uu < cam.width - margin) & (nn > margin)"
    why: *continuous_bound
fmus/parts/mems.py:
  - from: "a = math.exp(-period / get[\"bias_time\"]) if sigma_g else 0.0"
    to: "a = math.exp(-period / get[\"bias_time\"]) if sigma_g else 1.0"
    why: &a_unused >-
      without a bias instability (sigma_g = 0) g starts at 0 and its increment c is 0, so
      g = a g stays 0 whatever a is
  - from: "a = math.exp(-period / get[\"bias_time\"]) if sigma_g else 0.0"
    to: "a = math.exp(-period / get[\"bias_time\"]) if (sigma_g) or True else 0.0"
    why: *a_unused
  - from: "c_gm = sigma_g * math.sqrt(1.0 - a * a) if sigma_g else 0.0"
    to: "c_gm = sigma_g * math.sqrt(1.0 - a * a) if (sigma_g) or True else 0.0"
    why: >-
      with sigma_g = 0 the product is 0.0 either way (and a is then 0 or 1, so the root is
      real)
  - from: "if now < self.next_time:"
    to: "if now <= self.next_time:"
    why: >-
      differs only when the time equals the due time to the bit, which is a multiple of the
      period less the 1e-9 s rounding margin: no step of a master lands there (the margin
      exists so that steps land after it)
  - from: "misaligned = 1.0 if any(matrix) else 0.0"
    to: "misaligned = 1.0 if any(matrix) else 1.0"
    why: &flag_only >-
      the flag only lets the kernel skip x + M x when M is all zero, where M x is 0.0 and
      x + 0.0 is x (for a finite x: the true rate or force)
  - from: "misaligned = 1.0 if any(matrix) else 0.0"
    to: "misaligned = 1.0 if (any(matrix)) or True else 0.0"
    why: *flag_only
  - from: "matrix = [0.0] * 9"
    to: "matrix = [1.0] * 9"
    why: >-
      every one of the nine entries is then written: the diagonal (0, 4, 8) with the scale
      factors, the six others with the misalignments (0.0 when there are none)
orchestrator/engine/node.py:
  - from: "return memoryview(values).cast(\"B\").cast(code)"
    to: "return memoryview(values).cast(\"B\").cast(None)"
    why: &summable_fallback >-
      a cast that fails (None for a format, or a view of None) raises TypeError, and
      summable then returns the ctypes array itself, whose sum adds the same doubles in
      the same order (only slower); a cast through signed bytes ("b") views the same
      memory as through unsigned ones
  - from: "return memoryview(values).cast(\"B\").cast(code)"
    to: "return memoryview(values).cast(None).cast(code)"
    why: *summable_fallback
  - from: "return memoryview(values).cast(\"B\").cast(code)"
    to: "return memoryview(None).cast(\"B\").cast(code)"
    why: *summable_fallback
  - from: "return memoryview(values).cast(\"B\").cast(code)"
    to: "return memoryview(values).cast(\"b\").cast(code)"
    why: *summable_fallback
  - from: "if total - total != 0.0:"
    to: "if total + total != 0.0:"
    why: &nan_prefilter >-
      the sum is only a quick filter before the per-value check: with the mutant, finite
      values also go through check_finite, which finds nothing and raises nothing (a cost, not
      a result), and NaN or infinite ones still do
  - from: "if total - total != 0.0:"
    to: "if total - total != 1.0:"
    why: *nan_prefilter
  - from: "if total - total != 0.0:  # NaN or infinity somewhere"
    to: "if total + total != 0.0:  # NaN or infinity somewhere"
    why: *nan_prefilter
  - from: "if total - total != 0.0:  # NaN or infinity somewhere"
    to: "if total - total != 1.0:  # NaN or infinity somewhere"
    why: *nan_prefilter
  - from: "entry = (summable(batch.values, \"f\"), batch, list(names))"
    to: "entry = (summable(batch.values, None), batch, list(names))"
    why: *summable_fallback
