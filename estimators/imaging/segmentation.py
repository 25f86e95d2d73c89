"""Candidate regions of the target in a grey image, coarse to fine (numpy only): a matched
filter on block means finds dark spots of the target's size (the seeds), and a window around
each seed is cut at a threshold between the levels measured there, its component found by
row runs (4-connectivity).

Steps 2 and 3 of :func:`estimators.imaging.detector.detect` (docs/rendering.md "Detector").
Pixel convention as estimators.imaging.scene: ``img[n_index, u_index]``. The target is dark
on its surroundings (a bright one is searched in ``255 - img``); its grey is not known, nor
the ground's texture: both are measured.

Why coarse to fine: a whole-image pass costs about as much as a hundred small numpy calls,
so the whole image is read once (the block means), and everything after that works on the
grid of blocks (a few thousand values) or in windows of a few target sides.
"""

from __future__ import annotations

import math

import numpy as np

#: Smallest depth of a seed below its background [grey levels] (about 5 standard deviations
#: of a sensor's noise): flat ground gives no seed.
MIN_DEPTH = 10.0
#: A seed's depth must also reach this many robust standard deviations of the depth map over
#: the searched region (the ground's texture at the target's scale, measured: a constant
#: false-alarm rate, whatever the texture's strength).
DEPTH_SIGMAS = 2.0
#: Largest number of seeds examined per search region (the most contrasted first), and of
#: the local maxima of the depth that are ranked (the deepest).
MAX_SEEDS = 12
MAX_CANDIDATES = 64
#: Difference from the 3 x 3 median above which a pixel at 0 or 255 is an impulse [grey
#: levels].
IMPULSE_STEP = 60
#: Largest share of a window's pixels at 0 or 255 still taken for impulse noise (beyond it
#: the extremes are the scene, e.g. a saturated target).
MAX_IMPULSE_SHARE = 0.2
#: Cells of a grid above which the ground's ring is computed at half resolution.
LARGE_GRID = 20000
#: Smallest area of a seed's dark spot (its blocks darker than halfway to the ground), in
#: smallest expected image sides squared.
MIN_AREA_SHARE = 0.3
#: Largest share of the blocks inside the ring a seed's dark spot may fill.
FULL_SHARE = 0.85


def block_step(side_px: float) -> int:
    """Side of the blocks [px], 2 to 8: about ``side / 2.5``, so that a target of image side
    ``side_px`` (its smallest plausible one) covers at least one block whatever its position
    and rotation."""
    return int(min(8, max(2, math.floor(side_px / 2.5))))


def block_means(region: np.ndarray, step: int) -> np.ndarray:
    """Means (float32, ``(h // step, w // step)``) of the ``step`` x ``step`` blocks of a
    uint8 (or float32) region: sums of strided slices (``2 step`` numpy calls, one pass over
    the region; uint16 sums for uint8, exact)."""
    h, w = region.shape
    hh, ww = h // step, w // step
    r = region[: hh * step, : ww * step]
    cols = r[:, 0::step].astype(np.uint16 if region.dtype == np.uint8 else np.float32)
    for k in range(1, step):
        cols += r[:, k::step]
    out = cols[0::step].copy()
    for k in range(1, step):
        out += cols[k::step]
    return out.astype(np.float32) * np.float32(1.0 / (step * step))


def sample_means(region: np.ndarray, step: int) -> np.ndarray:
    """Trimmed means (float32, ``(h // step, w // step)``) of the 2 x 2 pixels at the centre
    of each ``step`` x ``step`` block of a uint8 region: the mean of the middle two of the
    four (one impulse, salt or pepper, does not move it; the pixel noise is nearly halved);
    strided reads instead of a pass over the whole region."""
    h, w = region.shape
    hh, ww = h // step, w // step
    a, b = (step - 1) // 2, (step - 1) // 2 + hh * step
    c, d = (step - 1) // 2, (step - 1) // 2 + ww * step
    p = region[a:b:step, c:d:step]
    q = region[a + 1 : b + 1 : step, c:d:step]
    r = region[a:b:step, c + 1 : d + 1 : step]
    s = region[a + 1 : b + 1 : step, c + 1 : d + 1 : step]
    total = p.astype(np.uint16) + q + r + s
    total -= np.minimum(np.minimum(p, q), np.minimum(r, s))  # less the smallest
    total -= np.maximum(np.maximum(p, q), np.maximum(r, s))  # and the largest
    return total.astype(np.float32) * np.float32(0.5)


def box_mean(grid: np.ndarray, half: int) -> np.ndarray:
    """Mean of ``grid`` over a square window of ``2 half + 1`` cells (separable cumulative
    sums, float32; at the borders over the cells that exist)."""
    h, w = grid.shape
    c = np.cumsum(grid, axis=1, dtype=np.float32)
    r = min(half, w - 1)
    rows = np.empty_like(c)
    rows[:, : w - r] = c[:, r:]  # the sum up to j + r ...
    rows[:, w - r :] = c[:, w - 1 :]
    rows[:, r + 1 :] -= c[:, : w - r - 1]  # ... minus the sum up to j - r - 1
    k = np.arange(w)
    rows *= (1.0 / (np.minimum(k + r, w - 1) - np.maximum(k - r - 1, -1))).astype(np.float32)
    c = np.cumsum(rows, axis=0)
    r = min(half, h - 1)
    out = np.empty_like(c)
    out[: h - r] = c[r:]
    out[h - r :] = c[h - 1 :]
    out[r + 1 :] -= c[: h - r - 1]
    k = np.arange(h)
    out *= (1.0 / (np.minimum(k + r, h - 1) - np.maximum(k - r - 1, -1))).astype(np.float32)[
        :, None
    ]
    return out


def smooth_background(grid: np.ndarray, half: float) -> np.ndarray:
    """The mean of ``grid`` over about ``2 half + 1`` cells around each cell: a box mean of
    the means of super-blocks of ``f = max(1, round(half / 2))`` cells, over 5 x 5 of them,
    repeated back to the cells (a background that changes over several target sides needs
    no finer sampling, and the box filter then runs on ``f^2`` times fewer values)."""
    f = max(1, int(round(half / 2.0)))
    h, w = grid.shape
    if f == 1:
        return box_mean(grid, max(1, int(round(half))))
    bg = box_mean(block_means(grid, f), 2)  # the last partial super-blocks are left out
    rows = np.minimum(np.arange(h) // f, bg.shape[0] - 1)
    cols = np.minimum(np.arange(w) // f, bg.shape[1] - 1)
    return bg[rows][:, cols]


def ring_mean(grid: np.ndarray, radius: int) -> np.ndarray:
    """Mean of ``grid`` on the square ring of cells at Chebyshev distance ``radius`` (the
    box of ``radius`` minus the box of ``radius - 1``; at the borders an approximation)."""
    outer, inner = (2 * radius + 1) ** 2, (2 * radius - 1) ** 2
    return (box_mean(grid, radius) * outer - box_mean(grid, radius - 1) * inner) / (outer - inner)


def ring_around(grid: np.ndarray, radius: int) -> np.ndarray:
    """:func:`ring_mean` of ``grid``; on a large grid (over LARGE_GRID cells) computed on the
    means of its 2 x 2 cells with half the radius and repeated back (the ring is an average
    of dozens of cells: it changes slowly, and this costs a quarter)."""
    h, w = grid.shape
    if h * w <= LARGE_GRID or min(h, w) < 8:
        return ring_mean(grid, radius)
    half = (grid[0 : h - 1 : 2, 0 : w - 1 : 2] + grid[1::2, 0 : w - 1 : 2]
            + grid[0 : h - 1 : 2, 1::2] + grid[1::2, 1::2]) * np.float32(0.25)  # fmt: skip
    ring = ring_mean(half, max(1, int(round(radius / 2.0))))
    ring = np.repeat(np.repeat(ring, 2, axis=0), 2, axis=1)
    if ring.shape != grid.shape:  # an odd side: its last row or column repeats
        ring = np.pad(ring, ((0, h - ring.shape[0]), (0, w - ring.shape[1])), mode="edge")
    return ring


def local_maxima(values: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """The flat indices among ``cells`` whose value is at least that of their 8 neighbours
    (out-of-grid neighbours ignored)."""
    h, w = values.shape
    p = np.full((h + 2, w + 2), -np.inf, np.float32)
    p[1:-1, 1:-1] = values
    p = p.ravel()
    i, j = np.divmod(cells, w)
    at = (i + 1) * (w + 2) + (j + 1)
    offsets = np.array([-w - 3, -w - 2, -w - 1, -1, 1, w + 1, w + 2, w + 3])
    neighbours = p[at[:, None] + offsets[None, :]].max(axis=1)
    return cells[p[at] >= neighbours]


def robust_sigma(values: np.ndarray) -> float:
    """1.4826 times the median absolute deviation (a standard deviation that outliers, such
    as the target itself, barely move)."""
    v = values.ravel()
    if len(v) > 4096:
        v = v[:: len(v) // 2048]
    med = np.partition(v, len(v) // 2)[len(v) // 2]
    dev = np.abs(v - med)
    return 1.4826 * float(np.partition(dev, len(dev) // 2)[len(dev) // 2])


def ring_offsets(radius: int) -> np.ndarray:
    """Cell offsets (8 radius, 2) of the square ring at Chebyshev distance ``radius``."""
    k = np.arange(-radius, radius)
    r = np.full_like(k, radius)
    return np.vstack([np.column_stack([-r, k]), np.column_stack([k, r]),
                      np.column_stack([r, -k]), np.column_stack([-k, -r])])  # fmt: skip


def _square(radius: int) -> np.ndarray:
    """Cell offsets ((2 radius + 1)^2, 2) of the square of Chebyshev radius ``radius``."""
    k = np.arange(-radius, radius + 1)
    return np.column_stack([np.repeat(k, len(k)), np.tile(k, len(k))])


def _cells(grid: np.ndarray, i, j, offsets, outside=None) -> np.ndarray:
    """Values (len(i), len(offsets)) of ``grid`` at the cells ``(i, j) + offsets``: beyond the
    grid the nearest cell's value, or ``outside`` when given (so that a cell is not counted
    twice)."""
    h, w = grid.shape
    ii, jj = i[:, None] + offsets[None, :, 0], j[:, None] + offsets[None, :, 1]
    out = grid[np.clip(ii, 0, h - 1), np.clip(jj, 0, w - 1)]
    if outside is not None:
        out[(ii < 0) | (ii >= h) | (jj < 0) | (jj >= w)] = outside
    return out


def seeds(region: np.ndarray, side_px: float, side_min: float, side_max: float,
          guard: bool = True):
    """Dark spots of the target's size in ``region`` (uint8): ``(sigma, seeds)``, ``sigma`` the
    texture's spread (the robust standard deviation of the depth over the region), each seed
    ``(row, col, dark, ground, contrast)`` in region pixels and grey levels, the most
    contrasted first.

    Means ``B`` of blocks at step :func:`block_step` of ``side_min`` (the smallest image side
    the target may have); the background ``b``, the mean of ``B`` over about four largest
    sides (``side_max``); the depth ``D = b - B``, a matched filter of a dark object larger
    than a block. Candidates are the local maxima of ``D`` with ``D`` at least MIN_DEPTH and,
    with ``guard``, DEPTH_SIGMAS robust standard deviations of ``D`` over the region (the
    texture's own depths; a small region around the last detection, where the target is a
    large share of the cells, leaves this out). For each, ``dark`` is the lowest block mean
    next to it (the target's grey, a block wholly inside it) and ``ground`` the median of the
    blocks on the square ring just beyond half a largest side (the ground around the
    target); the seeds are ranked by their local contrast ``ground - dark``: a dip of the
    ground's texture wider than the target has its ring still inside the dip, the target has
    ground all around it.
    """
    step = block_step(side_px)
    if min(region.shape) < 2 * step + 2:
        return 0.0, []
    grid = sample_means(region, step)
    if min(grid.shape) < 3:
        return 0.0, []
    radius = int(math.ceil(0.5 * side_max / step)) + 1
    ring = ring_around(grid, radius)
    depth = ring - grid
    sigma = robust_sigma(depth)
    floor = max(MIN_DEPTH, DEPTH_SIGMAS * sigma) if guard else MIN_DEPTH
    hit = local_maxima(depth, np.flatnonzero(depth >= floor))
    if len(hit) == 0:
        return sigma, []
    h, w = grid.shape
    i, j = np.divmod(hit, w)
    # the depth of the second darkest block of the 3 x 3: a spot of one block (an impulse
    # that the trimmed means kept, a speck) is not the target, which covers several
    second = np.partition(_cells(grid, i, j, _square(1), np.inf), 1, axis=1)[:, 1]
    keep = np.argsort(second - ring.ravel()[hit], kind="stable")[:MAX_CANDIDATES]
    hit, i, j, dark = hit[keep], i[keep], j[keep], second[keep]
    ground = np.median(_cells(grid, i, j, ring_offsets(radius)), axis=1)
    contrast = ground - dark
    # the blocks darker than halfway inside the ring: the spot's area (texture dips are
    # either wider than the ring, so of low contrast, or smaller than the target)
    inside = _cells(grid, i, j, _square(radius - 1))
    half_count = (inside < (0.5 * (dark + ground))[:, None]).sum(axis=1)
    flat = (inside < (0.75 * dark + 0.25 * ground)[:, None]).sum(axis=1) / np.maximum(half_count, 1)
    rank = contrast * flat
    # too small for the target, or filling the ring's inside (larger than any target: a
    # decoy or dark ground)
    small = half_count * float(step * step) < MIN_AREA_SHARE * side_min**2
    rank[small | (half_count > FULL_SHARE * inside.shape[1]) | (contrast < MIN_DEPTH)] = -1.0
    order = np.argsort(-rank, kind="stable")
    out = []
    taken: list[tuple[int, int, float]] = []
    centre = (step - 1) // 2 + 1  # the sampled 2 x 2 pixels' lower right one
    for k in order.tolist():
        if rank[k] < 0.0:
            break
        a, b = int(i[k]), int(j[k])
        if any(abs(a - p) <= d and abs(b - q) <= d for p, q, d in taken):
            continue  # in the dark spot of a seed already taken
        taken.append((a, b, max(radius - 1.0, 0.8 * math.sqrt(float(half_count[k])))))
        out.append((a * step + centre, b * step + centre, float(dark[k]), float(ground[k]),
                    float(contrast[k])))  # fmt: skip
        if len(out) >= MAX_SEEDS:
            break
    return sigma, out


def despeckle(win: np.ndarray) -> np.ndarray:
    """``win`` (uint8) with its impulses replaced by their 3 x 3 median (edges repeated), or
    ``win`` itself when it has none. Impulses: pixels at 0 or 255 (a sensor's dead and hot
    pixels, salt and pepper) that differ from the median of their 3 x 3 neighbourhood by more
    than IMPULSE_STEP, when there are at most a fifth of the window (a saturated target is
    not noise). Only those pixels change: the corners and edges keep their sharpness."""
    extreme = (win == 0) | (win == 255)
    count = int(np.count_nonzero(extreme))
    if count == 0 or count > MAX_IMPULSE_SHARE * win.size or min(win.shape) < 3:
        return win
    med = median3(win)
    spikes = extreme & (np.abs(win.astype(np.int16) - med) > IMPULSE_STEP)
    return np.where(spikes, med, win) if spikes.any() else win


def median3(win: np.ndarray) -> np.ndarray:
    """3 x 3 median of a uint8 array, edges repeated (the 5th of the 9 shifted copies)."""
    p = np.pad(win, 1, mode="edge")
    h, w = win.shape
    stack = np.stack([p[a : a + h, b : b + w] for a in range(3) for b in range(3)])
    return np.partition(stack, 4, axis=0)[4]


def mask_runs(mask: np.ndarray):
    """Row runs of a boolean mask: (row, start, end) arrays, ``end`` exclusive."""
    h, w = mask.shape
    padded = np.zeros((h, w + 2), dtype=np.int8)
    padded[:, 1:-1] = mask
    flat = padded.ravel()
    edges = np.flatnonzero(flat[1:] != flat[:-1]) + 1  # indices in `flat` where runs flip
    starts, ends = edges[0::2], edges[1::2]
    row = starts // (w + 2)
    return row, starts - row * (w + 2) - 1, ends - row * (w + 2) - 1


def label_runs(row, start, end, width: int) -> np.ndarray:
    """Component label of each run (4-connectivity): runs of consecutive rows overlapping in
    columns are joined; returns labels 0..k-1 in order of first run."""
    m = len(row)
    if m == 0:
        return np.zeros(0, dtype=np.int64)
    stride = width + 2
    key_start = row * stride + start
    key_end = row * stride + end
    # runs b in row r+1 overlapping run a: end_b > start_a and start_b < end_a
    lo = np.searchsorted(key_end, (row + 1) * stride + start, side="right")
    hi = np.searchsorted(key_start, (row + 1) * stride + end, side="left")
    count = np.maximum(hi - lo, 0)
    a = np.repeat(np.arange(m), count)
    b = (np.arange(len(a)) - np.repeat(np.cumsum(count) - count, count)) + np.repeat(lo, count)
    labels = np.arange(m)
    for _ in range(64):
        la, lb = labels[a], labels[b]
        if np.array_equal(la, lb):
            break
        low = np.minimum(la, lb)
        np.minimum.at(labels, la, low)  # hook the roots onto the lower label
        np.minimum.at(labels, lb, low)
        while True:  # pointer jumping: labels[i] <= i, so this ends at the roots
            nxt = labels[labels]
            if np.array_equal(nxt, labels):
                break
            labels = nxt
    return labels


def seed_component(img, seed_rc, radius: int, threshold: float, bounds):
    """The component of ``img < threshold`` that holds the darkest pixel next to ``seed_rc``
    (its 3 x 3 pixels), within the window of half side ``radius`` around it clipped to
    ``bounds = (r0, r1, c0, c1)``: ``(rows, starts, ends, touches_window)`` of its runs in
    image coordinates (``touches_window``: it reaches a window side that ``bounds`` did not
    clip, i.e. it is larger than the window), or None (the seed pixel is not dark)."""
    r, c = seed_rc
    b0, b1, b2, b3 = bounds
    a0, a1 = max(r - radius, b0), min(r + radius + 1, b1)
    c0, c1 = max(c - radius, b2), min(c + radius + 1, b3)
    if a1 - a0 < 3 or c1 - c0 < 3:
        return None
    win = despeckle(img[a0:a1, c0:c1])
    mask = win < threshold
    rr, cc = min(max(r - a0, 1), a1 - a0 - 2), min(max(c - c0, 1), c1 - c0 - 2)
    near = win[rr - 1 : rr + 2, cc - 1 : cc + 2]
    k = int(np.argmin(near))
    sr, sc = rr - 1 + k // 3, cc - 1 + k % 3
    if not mask[sr, sc]:
        return None
    row, start, end = mask_runs(mask)
    labels = label_runs(row, start, end, c1 - c0)
    hit = np.flatnonzero((row == sr) & (start <= sc) & (end > sc))
    sel = labels == labels[hit[0]]
    row, start, end = row[sel], start[sel], end[sel]
    touches = bool(
        (row[0] == 0 and a0 > b0) or (row[-1] == a1 - a0 - 1 and a1 < b1)
        or (start.min() == 0 and c0 > b2) or (end.max() == c1 - c0 and c1 < b3)
    )  # fmt: skip
    return row + a0, start + c0, end + c0, touches


def run_moments(row, start, end):
    """Area, centroid (u, n) and covariance (2 x 2, (u, n)) of the pixels of row runs
    (pixel centres at +0.5), in closed form per run: a run of ``k`` pixels from ``s`` has
    ``sum u = k (s + e) / 2`` and ``sum u^2 = k ((s + e) / 2)^2 + k (k^2 - 1) / 12``."""
    k = (end - start).astype(float)
    area = float(k.sum())
    mu = 0.5 * (start + end)  # mean u of each run's pixel centres
    yn = row + 0.5
    su, sn = float(k @ mu), float(k @ yn)
    cu, cn = su / area, sn / area
    suu = float(k @ (mu * mu) + (k * (k * k - 1.0)).sum() / 12.0)
    snn, sun = float(k @ (yn * yn)), float(k @ (mu * yn))
    cov = np.array([[suu / area - cu * cu, sun / area - cu * cn],
                    [sun / area - cu * cn, snn / area - cn * cn]])  # fmt: skip
    return area, (cu, cn), cov


def filled_area(row, start, end) -> float:
    """Pixels from each row's first to its last pixel (holes included: the light cells of a
    coded target); the runs are in raster order."""
    first = np.concatenate([[0], np.flatnonzero(row[1:] != row[:-1]) + 1])
    lo = np.minimum.reduceat(start, first)
    hi = np.maximum.reduceat(end, first)
    return float((hi - lo).sum())


def run_ends(row, start, end) -> np.ndarray:
    """Pixel centres (m, 2) of the first and last pixel of every run: the extreme points of
    the component in any direction are among them (a convex function on a row segment is
    largest at one of its ends)."""
    n = row + 0.5
    return np.column_stack([np.concatenate([start + 0.5, end - 0.5]), np.concatenate([n, n])])
