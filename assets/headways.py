#!/usr/bin/env python3
"""Writes assets/headways.txt, the demo data of the README: 2000 gross time
headways in seconds, as a loop detector would report them, drawn from the
exact law of NS with Vmax 1 at p = 0.5, c = 0.25 (eq. 18), one step read as
1.2 s, each spread uniformly over its step and rounded to 0.01 s.

    ns-tui theory --p 0.5 --density 0.25 --tmax 200 | python3 assets/headways.py > assets/headways.txt
"""
import bisect
import random
import sys

rows = [line.split(",") for line in sys.stdin.read().split()[1:]]
cdf, total = [], 0.0
for row in rows:
    total += float(row[3])  # the eq18 column
    cdf.append(total)
rng = random.Random(17)
print("# gross time headways in s: NS Vmax 1, p 0.5, c 0.25 (eq. 18), 1.2 s a step")
print("# made by assets/headways.py (see its first lines)")
for _ in range(2000):
    t = min(bisect.bisect_left(cdf, rng.random()), len(cdf) - 1)
    print(f"{(t + rng.random() - 0.5) * 1.2:.2f}")
