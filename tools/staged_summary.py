#!/usr/bin/python3
"""The staged estimate of every point beside plain Widom on the same chains, for people: one block
per point from the staged.csv table of `memtube analyze` (docs/analysis.md).

Usage: tools/staged_summary.py TABLE_DIR
"""
import csv
import math
import os
import sys


def fail(message):
    """Bad input: one line on stderr, exit 2 (as memtube itself)."""
    print(message, file=sys.stderr)
    sys.exit(2)


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def value(mu, err):
    if not math.isfinite(mu):
        return "-"
    return f"{mu:.2f} +- {err:.2f} kT" if math.isfinite(err) else f"{mu:.2f} kT"


def main():
    if len(sys.argv) != 2:
        fail("usage: tools/staged_summary.py TABLE_DIR")
    path = os.path.join(sys.argv[1], "staged.csv")
    if not os.path.isfile(path):
        fail(f"staged_summary: {path} is missing (run memtube analyze on a staged run first)")
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        mu, err = number(row["mu_ex"]), number(row["mu_ex_err"])
        converged = row["converged"] == "1"
        verdict = ("converged" if converged else f"UNCONVERGED ({row['unconverged_reasons'].replace(';', ', ')})")
        print(f"point {row['point']}: C0 {number(row['c0']):g}, eps2 {number(row['epsilon2']):g}, "
              f"n_P {row['n_p']}, A/A_p {number(row['excess_area']):.4f}")
        print(f"  staged insertion (MBAR): mu_ex = {value(mu, err):<20} {verdict}: {row['ladders']} ladders of "
              f"{row['windows']} windows, {number(row['blocks_per_replica']):.1f} blocks per replica, "
              f"{int(number(row['round_trips']))} round trips, smallest overlap {number(row['smallest_overlap']):.2f}")
        print(f"  BAR over neighbouring windows: mu_ex = {value(number(row['bar_mu_ex']), number(row['bar_mu_ex_err']))}")
        print(f"  thermodynamic integration: mu_ex = {value(number(row['ti_mu_ex']), number(row['ti_mu_ex_err']))}")
        widom, widom_err, ess = number(row["widom_mu_ex"]), number(row["widom_mu_ex_err"]), number(row["widom_ess"])
        if math.isfinite(widom):
            flag = "converged" if ess >= 50 else "UNCONVERGED"
            shift = f"; {widom - mu:+.2f} kT from the staged value" if math.isfinite(mu) else ""
            print(f"  plain Widom, same chains: mu_ex = {value(widom, widom_err):<20} {flag} (ESS {ess:.0f}){shift}")


if __name__ == "__main__":
    main()
