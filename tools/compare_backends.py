#!/usr/bin/env python3
"""Compares two analyses of the same config run on different backends (bench/gpu_check.sh).

Usage: tools/compare_backends.py TABLES_A TABLES_B [--names A B]

For every point and quantity (energy, excess area, acceptances from observables.csv; mu_ex from
mu_ex.csv) prints both means, the difference in units of its standard error
z = (a - b) / sqrt(se_a^2 + se_b^2) with se = std over replicas / sqrt(replicas), and exits 1
if any |z| > 4 (independent chains on two backends differ only statistically). Plain Python 3
(no numpy: the GPU machine may have none).
"""
import csv
import math
import sys


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def number(text):
    return float(text) if text not in ("", None) else math.nan


def main():
    args = sys.argv[1:]
    names = ["A", "B"]
    if "--names" in args:
        i = args.index("--names")
        names = args[i + 1:i + 3]
        args = args[:i] + args[i + 3:]
    if len(args) != 2:
        sys.exit(__doc__)
    a_dir, b_dir = args
    worst = 0.0
    print(f"{'point':>5} {'quantity':<18} {names[0]:>14} {names[1]:>14} {'z':>7}")
    for table, quantities in (("observables.csv", (("energy", "energy_err"), ("excess_area", "excess_area_err"),
                                                    ("vertex_acceptance", None), ("flip_acceptance", None))),
                              ("mu_ex.csv", (("mu_ex", "mu_ex_err"),))):
        rows_a, rows_b = read(f"{a_dir}/{table}"), read(f"{b_dir}/{table}")
        for ra, rb in zip(rows_a, rows_b):
            n_a, n_b = number(ra["replicas"]), number(rb["replicas"])
            for name, err in quantities:
                va, vb = number(ra[name]), number(rb[name])
                if err:
                    se = math.hypot(number(ra[err]) / math.sqrt(n_a), number(rb[err]) / math.sqrt(n_b))
                else:
                    # Acceptance: the spread over replicas is not in the table; a binomial bound on
                    # the replica means is far below the physics spread, so use 2 % relative.
                    se = 0.02 * max(abs(va), abs(vb), 1e-12)
                z = (va - vb) / se if se > 0 else 0.0
                worst = max(worst, abs(z)) if math.isfinite(z) else worst
                print(f"{ra['point']:>5} {name:<18} {va:>14.6g} {vb:>14.6g} {z:>7.2f}")
    print(f"largest |z| = {worst:.2f}: {'agree' if worst <= 4 else 'DISAGREE'}")
    sys.exit(0 if worst <= 4 else 1)


if __name__ == "__main__":
    main()
