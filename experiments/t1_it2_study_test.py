#!/usr/bin/env python3
"""The Mann-Whitney test of t1_it2_study.py against brute force: U is the count of pairs in which
the first sample is the larger (ties a half), and the tie-corrected variance the study uses is the
exact variance of U over every split of the pooled values (so the normal approximation's scale is
right, ties included)."""
import itertools
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from t1_it2_study import mann_whitney  # noqa: E402


def u_by_pairs(a, b):
    return sum((x > y) + 0.5 * (x == y) for x in a for y in b)


def main():
    cases = [([1, 2, 3], [4, 5, 6]), ([1.0, 1.0, 2.0, 3.5], [1.0, 2.0, 2.0, 4.0]), ([0.3, 0.1, 0.7, 0.7, 0.2], [0.7, 0.5, 0.1])]
    for a, b in cases:
        u, p, beats = mann_whitney(a, b)
        assert math.isclose(u, u_by_pairs(a, b)), (a, b, u, u_by_pairs(a, b))
        assert math.isclose(beats, 1 - u / (len(a) * len(b)))
        assert 0 <= p <= 1
        # The exact variance of U over every split of the pooled values into len(a) and len(b).
        pooled = a + b
        us = []
        for idx in itertools.combinations(range(len(pooled)), len(a)):
            first = [pooled[i] for i in idx]
            second = [pooled[i] for i in range(len(pooled)) if i not in idx]
            us.append(u_by_pairs(first, second))
        n1, n2 = len(a), len(b)
        n = n1 + n2
        counts = {v: pooled.count(v) for v in set(pooled)}
        tie = sum(t ** 3 - t for t in counts.values())
        var = n1 * n2 / 12 * ((n + 1) - tie / (n * (n - 1)))
        assert math.isclose(statistics.pvariance(us), var), (a, b, statistics.pvariance(us), var)
    # Separated samples: the smallest U, a small p (3 + 3: the normal approximation gives 0.081).
    u, p, beats = mann_whitney([1, 2, 3], [4, 5, 6])
    assert u == 0 and beats == 1 and math.isclose(p, 0.0809, abs_tol=5e-4), (u, p, beats)
    print("mann_whitney: U, P(a < b) and the tie-corrected variance agree with brute force")


if __name__ == "__main__":
    main()
