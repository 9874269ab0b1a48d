#!/usr/bin/python3
"""Reference values from pymbar 3 (Debian python3-pymbar, a test dependency only) for the C++ tests.

  make_pymbar_references.py DIR          writes DIR/mbar_harmonic.txt, DIR/timeseries_ar1.txt and
                                         DIR/bar_gaussian.txt
  make_pymbar_references.py --check DIR  recomputes pymbar's values from the stored data and exits 1
                                         unless they equal the stored ones (ctest pymbar.references)

mbar_harmonic.txt (tests/test_mbar.cpp): five harmonic states u_k(x) = (k_k / 2)(x - x0_k)^2, one
unsampled, samples drawn exactly (numpy, fixed seed); lines: K N / N_k / pymbar f_k / K rows of
the reduced energies u_kn.
timeseries_ar1.txt (tests/test_autocorrelation.cpp): an AR(1) series (phi 0.9) with a decaying
initial offset; lines: N / statisticalInefficiency (fast=False) / detectEquilibration (fast=True,
nskip=1) as t g Neff / the series.
bar_gaussian.txt (tests/test_bar.cpp): Gaussian work values that obey Crooks' theorem, forward
w_F ~ N(dF + s^2/2, s^2) (300) and reverse w_R ~ N(-dF + s^2/2, s^2) (200), dF = 1.3, s = 1.7;
lines: n_F n_R / pymbar BAR Delta_f dDelta_f / w_F / w_R."""
import os
import sys

import numpy as np
import pymbar
from pymbar import timeseries

SPRINGS = np.array([1.0, 1.5, 2.5, 4.0, 6.0])
CENTRES = np.array([0.0, 0.3, 0.6, 0.9, 1.2])
COUNTS = np.array([150, 0, 200, 150, 100])


def numbers(values):
    return " ".join(f"{v:.17g}" for v in values)


def mbar_free_energies(u_kn, n_k):
    mbar = pymbar.MBAR(u_kn, n_k, relative_tolerance=1e-14, maximum_iterations=100000)
    return mbar.f_k - mbar.f_k[0]


def timeseries_values(x):
    t, g, neff = timeseries.detectEquilibration(x, fast=True, nskip=1)
    return [timeseries.statisticalInefficiency(x, fast=False), t, g, neff]


def bar_values(w_f, w_r):
    delta_f, error = pymbar.BAR(w_f, w_r, relative_tolerance=1e-14, maximum_iterations=10000)
    return [delta_f, error]


def write(folder):
    rng = np.random.default_rng(2008)
    x = np.concatenate([CENTRES[k] + rng.normal(size=COUNTS[k]) / np.sqrt(SPRINGS[k])
                        for k in range(len(COUNTS))])
    u_kn = 0.5 * SPRINGS[:, None] * (x[None, :] - CENTRES[:, None]) ** 2
    with open(os.path.join(folder, "mbar_harmonic.txt"), "w") as out:
        out.write(f"{u_kn.shape[0]} {u_kn.shape[1]}\n")
        out.write(" ".join(str(n) for n in COUNTS) + "\n")
        out.write(numbers(mbar_free_energies(u_kn, COUNTS)) + "\n")
        for row in u_kn:
            out.write(numbers(row) + "\n")
    series = np.zeros(2000)
    noise = rng.normal(size=series.size)
    for i in range(1, series.size):
        series[i] = 0.9 * series[i - 1] + noise[i]
    series += 8.0 * np.exp(-np.arange(series.size) / 150.0)
    with open(os.path.join(folder, "timeseries_ar1.txt"), "w") as out:
        out.write(f"{series.size}\n")
        out.write(numbers(timeseries_values(series)) + "\n")
        out.write(numbers(series) + "\n")
    w_f = 1.3 + 1.7**2 / 2 + 1.7 * rng.normal(size=300)
    w_r = -1.3 + 1.7**2 / 2 + 1.7 * rng.normal(size=200)
    with open(os.path.join(folder, "bar_gaussian.txt"), "w") as out:
        out.write(f"{w_f.size} {w_r.size}\n")
        out.write(numbers(bar_values(w_f, w_r)) + "\n")
        out.write(numbers(w_f) + "\n")
        out.write(numbers(w_r) + "\n")


def check(folder):
    with open(os.path.join(folder, "mbar_harmonic.txt")) as f:
        lines = f.read().split("\n")
    n_k = np.array([int(v) for v in lines[1].split()])
    stored = np.array([float(v) for v in lines[2].split()])
    u_kn = np.array([[float(v) for v in line.split()] for line in lines[3:3 + len(n_k)]])
    mbar_worst = np.max(np.abs(mbar_free_energies(u_kn, n_k) - stored))
    with open(os.path.join(folder, "timeseries_ar1.txt")) as f:
        lines = f.read().split("\n")
    stored = np.array([float(v) for v in lines[1].split()])
    series = np.array([float(v) for v in lines[2].split()])
    series_worst = np.max(np.abs(np.array(timeseries_values(series)) - stored) / np.maximum(1, np.abs(stored)))
    with open(os.path.join(folder, "bar_gaussian.txt")) as f:
        lines = f.read().split("\n")
    stored = np.array([float(v) for v in lines[1].split()])
    w_f = np.array([float(v) for v in lines[2].split()])
    w_r = np.array([float(v) for v in lines[3].split()])
    bar_worst = np.max(np.abs(np.array(bar_values(w_f, w_r)) - stored))
    print(f"largest differences: MBAR f_k {mbar_worst:.3g}, timeseries {series_worst:.3g}, BAR {bar_worst:.3g}")
    return 0 if mbar_worst < 1e-9 and series_worst < 1e-9 and bar_worst < 1e-9 else 1


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--check":
        sys.exit(check(sys.argv[2]))
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    write(sys.argv[1])
