#!/usr/bin/python3
"""Reference free energies from pymbar (Debian python3-pymbar) for tests/test_mbar.cpp.

Five harmonic states u_k(x) = (k_k / 2) (x - x0_k)^2, one of them unsampled, samples drawn exactly
from the sampled states (numpy, fixed seed). Writes K N / N_k / pymbar f_k / the K x N reduced
energies to FILE:  make_mbar_reference.py FILE
With --check FILE it recomputes pymbar's f_k on the stored energies and exits 1 unless they match
the stored ones to 1e-9 (ctest mbar.pymbar_reference: the stored reference is pymbar's answer).
pymbar is a test dependency only."""
import sys

import numpy as np
import pymbar

SPRINGS = np.array([1.0, 1.5, 2.5, 4.0, 6.0])
CENTRES = np.array([0.0, 0.3, 0.6, 0.9, 1.2])
COUNTS = np.array([150, 0, 200, 150, 100])


def pymbar_free_energies(u_kn, n_k):
    mbar = pymbar.MBAR(u_kn, n_k, relative_tolerance=1e-14, maximum_iterations=100000)
    return mbar.f_k - mbar.f_k[0]


def write(path):
    rng = np.random.default_rng(2008)
    x = np.concatenate([CENTRES[k] + rng.normal(size=COUNTS[k]) / np.sqrt(SPRINGS[k])
                        for k in range(len(COUNTS))])
    u_kn = 0.5 * SPRINGS[:, None] * (x[None, :] - CENTRES[:, None]) ** 2
    f_k = pymbar_free_energies(u_kn, COUNTS)
    with open(path, "w") as out:
        out.write(f"{u_kn.shape[0]} {u_kn.shape[1]}\n")
        out.write(" ".join(str(n) for n in COUNTS) + "\n")
        out.write(" ".join(f"{v:.17g}" for v in f_k) + "\n")
        for row in u_kn:
            out.write(" ".join(f"{v:.17g}" for v in row) + "\n")


def check(path):
    with open(path) as f:
        lines = f.read().split("\n")
    n_k = np.array([int(v) for v in lines[1].split()])
    stored = np.array([float(v) for v in lines[2].split()])
    u_kn = np.array([[float(v) for v in line.split()] for line in lines[3:3 + len(n_k)]])
    f_k = pymbar_free_energies(u_kn, n_k)
    worst = np.max(np.abs(f_k - stored))
    print(f"pymbar f_k {f_k}\nstored    {stored}\nlargest difference {worst:.3g}")
    return 0 if worst < 1e-9 else 1


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--check":
        sys.exit(check(sys.argv[2]))
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    write(sys.argv[1])
