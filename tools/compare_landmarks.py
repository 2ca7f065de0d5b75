#!/usr/bin/env python3
"""Compare landmark CSVs of the same videos made two ways (e.g. `mouthpiece
landmarks` with and without --full-detect): per pair, the mean and max point
distance in pixels, the frames where only one has landmarks, and for each
side the jitter of points that stay still while speaking (eye corners and
nose bridge: mean frame-to-frame step), a proxy for tracking accuracy.

usage: tools/compare_landmarks.py A.csv B.csv [A2.csv B2.csv ...]
"""
import csv
import math
import sys

STILL_POINTS = (27, 36, 39, 42, 45)  # iBUG 300-W: nose bridge top, outer/inner eye corners


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return [None if r[1] == "" else [float(v) for v in r[1:]] for r in rows[1:]]


def point(row, i):
    return row[2 * i], row[2 * i + 1]


def steps(track):
    """Frame-to-frame movement of the still points, over consecutive frames with landmarks."""
    out = []
    for prev, cur in zip(track, track[1:]):
        if prev is not None and cur is not None:
            out += [math.dist(point(prev, i), point(cur, i)) for i in STILL_POINTS]
    return out


def mean(xs):
    return sum(xs) / len(xs) if xs else float("nan")


def main(argv):
    if len(argv) < 2 or len(argv) % 2:
        sys.exit(__doc__)
    dists, jit_a, jit_b = [], [], []
    for a_path, b_path in zip(argv[0::2], argv[1::2]):
        a, b = read(a_path), read(b_path)
        if len(a) != len(b):
            sys.exit(f"{a_path} has {len(a)} frames, {b_path} has {len(b)}")
        d = [math.dist(point(ra, i), point(rb, i)) for ra, rb in zip(a, b) if ra and rb for i in range(len(ra) // 2)]
        only_one = sum((ra is None) != (rb is None) for ra, rb in zip(a, b))
        dists += d
        jit_a += steps(a)
        jit_b += steps(b)
        print(f"{a_path} vs {b_path}: {len(a)} frames, mean point distance {mean(d):.3f} px, "
              f"max {max(d, default=float('nan')):.1f} px, frames with landmarks in only one: {only_one}")
    print(f"all: mean point distance {mean(dists):.3f} px, max {max(dists, default=float('nan')):.1f} px, "
          f"{100 * mean([x == 0 for x in dists]):.1f}% of points identical")
    print(f"jitter of still points (mean step per frame): first {mean(jit_a):.3f} px, second {mean(jit_b):.3f} px")


if __name__ == "__main__":
    main(sys.argv[1:])
