#!/usr/bin/env python3
"""Compare two landmark CSVs of the same video (e.g. `mouthpiece landmarks`
with and without --full-detect): per-frame mean and max point distance in
pixels, and the frames where only one of them has landmarks.

usage: tools/compare_landmarks.py A.csv B.csv [A2.csv B2.csv ...]
"""
import csv
import math
import sys


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return [None if r[1] == "" else [float(v) for v in r[1:]] for r in rows[1:]]


def main(argv):
    if len(argv) < 2 or len(argv) % 2:
        sys.exit(__doc__)
    all_dists = []
    for a_path, b_path in zip(argv[0::2], argv[1::2]):
        a, b = read(a_path), read(b_path)
        if len(a) != len(b):
            sys.exit(f"{a_path} has {len(a)} frames, {b_path} has {len(b)}")
        dists, only_one = [], 0
        for ra, rb in zip(a, b):
            if (ra is None) != (rb is None):
                only_one += 1
            if ra is None or rb is None:
                continue
            dists += [math.hypot(ra[i] - rb[i], ra[i + 1] - rb[i + 1]) for i in range(0, len(ra), 2)]
        all_dists += dists
        mean = sum(dists) / len(dists) if dists else float("nan")
        print(f"{a_path} vs {b_path}: {len(a)} frames, mean point distance {mean:.3f} px, "
              f"max {max(dists, default=float('nan')):.1f} px, frames with landmarks in only one: {only_one}")
    if len(argv) > 2 and all_dists:
        exact = sum(d == 0 for d in all_dists) / len(all_dists)
        print(f"all: mean {sum(all_dists) / len(all_dists):.3f} px, max {max(all_dists):.1f} px, "
              f"{100 * exact:.1f}% of points identical")


if __name__ == "__main__":
    main(sys.argv[1:])
