#!/usr/bin/env python3
"""Rank-1 per probe category of face regions and weightings, from mpuface_region_study output.

    scripts/region_study.py OUT.bin [OUT.bin ...]

For each study file (one dataset each): the plain score of the shared alignment, the same
score over regions of the canonical frame (unions of the 10 mm cells the tool wrote), height
ramps w(y) = clamp((y - low) / (high - low), min, 1) over the whole crop, and the two weighted
scores the tool matched with adaptive-cpu ("score": the score weighted, "full": alignment too).
Scores are inlier fraction x exp(-MSE / 1 mm^2) at the 2 mm tolerance, as the matcher's.
"""
import csv
import sys

import numpy as np

ROWS, COLS, TERMS = 8, 12, 5
ORDER = ["frontal2", "arriba", "abajo", "sonrisa", "gesto", "risa"]


def load(path):
    meta = list(csv.DictReader(open(path + ".csv")))
    probes = list(dict.fromkeys(r["probe"] for r in meta))
    gallery = list(dict.fromkeys(r["gallery_subject"] for r in meta))
    P, G = len(probes), len(gallery)
    cells = np.fromfile(path, dtype=np.float32).reshape(P, G, ROWS, COLS, TERMS)
    first = {r["probe"]: r for r in meta}
    mate = np.array([gallery.index(first[p]["subject"]) if first[p]["subject"] in gallery
                     else -1 for p in probes])
    cats = np.array([first[p]["category"] for p in probes])
    cols = {k: np.array([float(r[k]) for r in meta]).reshape(P, G)
            for k in ("score", "score_weighted", "score_full")}
    return cells, mate, cats, cols


def region_score(cells, mask):
    n = (cells[..., 0] * mask).sum(axis=(2, 3))
    inl = (cells[..., 1] * mask).sum(axis=(2, 3))
    sse = (cells[..., 2] * mask).sum(axis=(2, 3))
    return inl / np.maximum(n, 1) * np.exp(-sse / np.maximum(inl, 1))


def main(paths):
    x = np.arange(COLS) * 10 - 55.0  # cell centres (mm)
    y = np.arange(ROWS) * 10 - 15.0
    X, Y = np.meshgrid(x, y)
    regions = {
        "whole crop": np.ones_like(X),
        "y >= 15 (eyes, brows)": (Y >= 15) * 1.0,
        "y >= 25 (brows, forehead)": (Y >= 25) * 1.0,
        "nose (abs(x) <= 20, y <= 30)": ((np.abs(X) <= 20) & (Y <= 30)) * 1.0,
        "right eye": ((X < 0) & (X >= -50) & (Y >= 0) & (Y <= 45)) * 1.0,
        "bridge (abs(x) <= 25, 5..50)": ((np.abs(X) <= 25) & (Y >= 5) & (Y <= 50)) * 1.0,
    }
    for low, high, wmin in ((-25, 45, 0.15), (-35, 60, 0.15), (-15, 35, 0.15), (-25, 45, 0.3)):
        regions[f"ramp {low}..{high} mm, min {wmin}"] = np.clip((Y - low) / (high - low), wmin, 1)
    data = [load(p) for p in paths]
    print("rank-1 counts: " + " / ".join(ORDER) + " per dataset; total")
    rows = [(name, lambda c, cols, m=m: region_score(c, m)) for name, m in regions.items()]
    rows = [("matcher, plain", lambda c, cols: cols["score"])] + rows
    rows += [("matcher, weighted score", lambda c, cols: cols["score_weighted"]),
             ("matcher, weighted score + alignment", lambda c, cols: cols["score_full"])]
    for name, fn in rows:
        total, parts = 0, []
        for cells, mate, cats, cols in data:
            ok = np.argmax(fn(cells, cols), axis=1) == mate
            counts = [int(ok[cats == c].sum()) for c in ORDER]
            total += sum(counts)
            parts.append("/".join(map(str, counts)))
        print(f"{name:38s} {'  '.join(parts)}  {total}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
