"""Segmentation of a grey image into candidate target regions (numpy only): the local
threshold, the row runs of the mask and their connected components (4-connectivity).

Steps 2 and 3 of :func:`estimators.imaging.detector.detect` (docs/rendering.md "Detector"). Pixel
convention as estimators.imaging.scene: ``img[n_index, u_index]``.
"""

from __future__ import annotations

import math

import numpy as np


def local_threshold(region: np.ndarray, side: float, contrast: float) -> np.ndarray:
    """Threshold image (uint8, shape of ``region``): local background + contrast / 2.

    The background is the mean of a grid of pixels every ``step`` px, averaged over a square
    window of about four target sides (cumulative sums, normalised by the count at the
    borders), then repeated to full resolution by blocks of ``step`` px.
    """
    h, w = region.shape
    step = int(min(8, max(2, round(side / 2.0))))
    sub = region[step // 2 :: step, step // 2 :: step].astype(np.float64)
    half = max(1, int(math.ceil(2.0 * side / step)))
    cs = np.zeros((sub.shape[0] + 1, sub.shape[1] + 1))
    cs[1:, 1:] = sub.cumsum(0).cumsum(1)
    ones = np.zeros_like(cs)
    ones[1:, 1:] = np.ones_like(sub).cumsum(0).cumsum(1)
    r = np.arange(sub.shape[0])
    c = np.arange(sub.shape[1])
    r0, r1 = np.clip(r - half, 0, sub.shape[0]), np.clip(r + half + 1, 0, sub.shape[0])
    c0, c1 = np.clip(c - half, 0, sub.shape[1]), np.clip(c + half + 1, 0, sub.shape[1])

    def box(s):
        return s[r1][:, c1] - s[r0][:, c1] - s[r1][:, c0] + s[r0][:, c0]

    background = box(cs) / box(ones)
    thr = np.clip(np.rint(background + 0.5 * contrast), 0, 255).astype(np.uint8)
    thr = np.repeat(np.repeat(thr, step, axis=0), step, axis=1)
    # rows/cols before the first sample belong to block 0 already; pad the far ends
    if thr.shape[0] < h or thr.shape[1] < w:
        thr = np.pad(
            thr, ((0, max(0, h - thr.shape[0])), (0, max(0, w - thr.shape[1]))), mode="edge"
        )
    return thr[:h, :w]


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


def candidates(img, box, side, contrast, area_range):
    """Components of the thresholded ``box`` of ``img``: list of (mask, r0, c0, area,
    touches_image_border, touches_box_border), sorted by |ln(area / side^2)|."""
    r0, r1, c0, c1 = box
    region = img[r0:r1, c0:c1]
    thr = local_threshold(region, side, contrast)
    mask = region < thr if contrast < 0 else region > thr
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
    good = good[np.argsort(np.abs(np.log(area[good] / side**2)))][:24]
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
        gr0, gc0 = r0 + br0, c0 + bc0
        at_image = gr0 == 0 or gc0 == 0 or gr0 + comp.shape[0] == h or gc0 + comp.shape[1] == w
        at_box = br0 == 0 or bc0 == 0 or br1 == r1 - r0 or bc1 == c1 - c0
        out.append((comp, gr0, gc0, float(area[lab]), at_image, at_box))
    return out
