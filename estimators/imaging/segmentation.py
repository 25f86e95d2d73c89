"""Segmentation of a grey image into candidate target regions (numpy only): the local
mid-range threshold, the row runs of the mask and their connected components
(4-connectivity).

Steps 2 and 3 of :func:`estimators.imaging.detector.detect` (docs/rendering.md "Detector").
Pixel convention as estimators.imaging.scene: ``img[n_index, u_index]``. The target is dark
on its surroundings (a bright one is searched in ``255 - img``); its grey is not known.
"""

from __future__ import annotations

import math

import numpy as np

#: Smallest darkening below the local background that can make a candidate [grey levels]
#: (about 5 standard deviations of a sensor's noise): flat ground gives no candidate.
MIN_CONTRAST = 12.0
#: A dark level less than this many local standard deviations below the local mean is the
#: ground's own texture: the threshold is then put that far down (Niblack's guard), so that
#: texture alone seldom makes a component of the target's size.
TEXTURE_SIGMAS = 3.0
#: Largest number of components analysed per search region (closest to the expected area).
MAX_CANDIDATES = 16


def _box_filter(grid: np.ndarray, half: int, reduce: str) -> np.ndarray:
    """Mean (``reduce = "mean"``, cumulative sums, normalised by the count at the borders) or
    minimum (separable running minimum) of ``grid`` over a square window of ``2 half + 1``
    cells."""
    if reduce == "min":
        p = np.pad(grid, half, mode="edge")
        h, w = grid.shape
        rows = p[:h, :].copy()
        for k in range(1, 2 * half + 1):
            np.minimum(rows, p[k : k + h, :], out=rows)
        out = rows[:, :w].copy()
        for k in range(1, 2 * half + 1):
            np.minimum(out, rows[:, k : k + w], out=out)
        return out
    cs = np.zeros((grid.shape[0] + 1, grid.shape[1] + 1))
    cs[1:, 1:] = grid.cumsum(0).cumsum(1)
    r = np.arange(grid.shape[0])
    c = np.arange(grid.shape[1])
    r0, r1 = np.clip(r - half, 0, grid.shape[0]), np.clip(r + half + 1, 0, grid.shape[0])
    c0, c1 = np.clip(c - half, 0, grid.shape[1]), np.clip(c + half + 1, 0, grid.shape[1])
    total = cs[r1][:, c1] - cs[r0][:, c1] - cs[r1][:, c0] + cs[r0][:, c0]
    return total / ((r1 - r0)[:, None] * (c1 - c0)[None, :])


def sample_step(side: float) -> int:
    """Spacing of the threshold's sample grid [px]: about a third of the expected side (so
    that a target, even foreshortened, holds a sample well inside it), 2 to 8 px."""
    return int(min(8, max(2, round(side / 2.5))))


def local_threshold(region: np.ndarray, side: float, depth: float = 0.5, guard: bool = True):
    """(threshold image uint8, background grid, step): ``b - max(MIN_CONTRAST, depth (b - m))``
    where a dark object stands out (``b - m >= TEXTURE_SIGMAS sigma``), else
    ``b - max(MIN_CONTRAST, TEXTURE_SIGMAS sigma)``.

    ``b``: the local background, the mean of a grid of pixels every ``step`` px over a window
    of about four target sides; ``m``: the local dark level, the minimum of the same grid over
    a window of about one side (the target's grey where a target is). ``depth = 1/2`` is the
    mid-range (Bernsen-like) threshold, halfway between the background and the darkest thing
    of target size nearby, whatever the target's contrast and the lighting; larger depths cut
    closer to the dark level (they split a target merged with dark ground). ``sigma``: the
    median over the region of the grid's standard deviation in the background's windows (the
    ground's texture and noise; a target raises only the windows around it); ``guard =
    False`` (a small region around the last detection, where every window holds the target)
    leaves it out. The threshold
    is repeated to full resolution by blocks of ``step`` px.
    """
    h, w = region.shape
    step = sample_step(side)
    sub = region[step // 2 :: step, step // 2 :: step].astype(np.float64)
    half = max(1, int(math.ceil(2.0 * side / step)))
    background = _box_filter(sub, half, "mean")
    if guard:
        local = np.sqrt(np.maximum(_box_filter(sub * sub, half, "mean") - background**2, 0.0))
        spread = float(np.median(local))  # the ground's: a target inflates only its windows
    else:
        spread = 0.0
    dark = _box_filter(sub, max(1, int(math.ceil(0.6 * side / step))), "min")
    floor = TEXTURE_SIGMAS * spread
    depth_here = background - dark
    drop = np.maximum(MIN_CONTRAST, np.where(depth_here >= floor, depth * depth_here, floor))
    thr = np.clip(np.rint(background - drop), 0, 255).astype(np.uint8)
    thr = np.repeat(np.repeat(thr, step, axis=0), step, axis=1)
    if thr.shape[0] < h or thr.shape[1] < w:
        thr = np.pad(
            thr, ((0, max(0, h - thr.shape[0])), (0, max(0, w - thr.shape[1]))), mode="edge"
        )
    return thr[:h, :w], background, step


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
    _, labels = np.unique(labels, return_inverse=True)
    return labels


def candidates(img, box, side, area_range, depth: float = 0.5, guard: bool = True):
    """Dark components of the thresholded ``box`` of ``img`` (:func:`local_threshold`): list
    of (mask, r0, c0, area, filled area, touches_image_border, touches_box_border), sorted by
    ``|ln(area / side^2)|``; the filled area counts each row from its first to its last pixel
    (holes included: the light cells of a coded target)."""
    r0, r1, c0, c1 = box
    region = img[r0:r1, c0:c1]
    thr, _, _ = local_threshold(region, side, depth, guard)
    mask = region < thr
    row, start, end = mask_runs(mask)
    if len(row) == 0:
        return []
    labels = label_runs(row, start, end, region.shape[1])
    k = int(labels.max()) + 1
    area = np.bincount(labels, weights=end - start, minlength=k)
    lo, hi = area_range
    # smaller pieces are kept too: cut by the image border, they flag a truncated target
    good = np.flatnonzero((area >= min(lo, 0.1 * side**2)) & (area <= hi))
    if len(good) == 0:
        return []
    good = good[np.argsort(np.abs(np.log(area[good] / side**2)))][:MAX_CANDIDATES]
    out = []
    order = np.argsort(labels, kind="stable")
    bounds = np.searchsorted(labels[order], np.arange(k + 1))
    h, w = img.shape
    for lab in good:
        idx = order[bounds[lab] : bounds[lab + 1]]
        rr, ss, ee = row[idx], start[idx], end[idx]
        br0, br1 = int(rr.min()), int(rr.max()) + 1
        bc0, bc1 = int(ss.min()), int(ee.max())
        comp = np.zeros((br1 - br0, bc1 - bc0), dtype=bool)
        for r, s, e in zip(rr - br0, ss - bc0, ee - bc0):
            comp[r, s:e] = True
        filled = float(np.sum(comp.shape[1] - np.argmax(comp[:, ::-1], axis=1)
                              - np.argmax(comp, axis=1)))  # fmt: skip
        gr0, gc0 = r0 + br0, c0 + bc0
        at_image = gr0 == 0 or gc0 == 0 or gr0 + comp.shape[0] == h or gc0 + comp.shape[1] == w
        at_box = br0 == 0 or bc0 == 0 or br1 == r1 - r0 or bc1 == c1 - c0
        out.append((comp, gr0, gc0, float(area[lab]), filled, at_image, at_box))
    return out
