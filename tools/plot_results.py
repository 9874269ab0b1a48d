#!/usr/bin/python3
"""Plots of the paper's figures from the CSV tables of `memtube analyze` (docs/analysis.md).

Usage: tools/plot_results.py TABLE_DIR [--out DIR]

Writes PNG and PDF files: curvature_hist (P(H) per point), mu_vs_np (mu_ex, mu_p, mu_t against
n_P per parameter set, n_P^crit marked; Widom and, where staged.csv exists, staged values), spectra (A_p <|h_q|^2> q^4 kappa... with both fits),
tubes (tube statistics against n_P) and micelle (n_1 against n_P with the model fit).
Needs numpy and matplotlib (Debian: python3-numpy, python3-matplotlib).
"""
import argparse
import math
import os
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_table(folder, name):
    path = os.path.join(folder, name)
    if not os.path.exists(path):
        sys.exit(f"plot_results: {path} is missing (run memtube analyze first)")
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [line.rstrip("\n").split(",") for line in f if line.strip()]
    columns = {}
    for i, name_ in enumerate(header):
        values = []
        for row in rows:
            text = row[i] if i < len(row) else ""
            try:
                values.append(float(text) if text != "" else math.nan)
            except ValueError:
                values.append(text)
        columns[name_] = np.array(values, dtype=object if any(isinstance(v, str) for v in values) else float)
    return columns


def save(fig, out, name):
    for ext in ("png", "pdf"):
        fig.savefig(os.path.join(out, f"{name}.{ext}"), dpi=130, bbox_inches="tight")
    plt.close(fig)
    print(f"plot_results: wrote {os.path.join(out, name)}.png/.pdf")


def groups_of(mu):
    keys = {}
    for i in range(len(mu["point"])):
        key = (mu["kappa"][i], mu["c0"][i], mu["epsilon2"][i], mu["link_length"][i])
        keys.setdefault(key, []).append(i)
    return keys


def plot_curvature(tables, mu, out):
    hist = tables["curvature_hist"]
    modes = tables["curvature_modes"]
    points = sorted(set(int(p) for p in hist["point"]))
    cols = min(4, len(points))
    rows = math.ceil(len(points) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.4 * rows), squeeze=False, sharex=True)
    for k, p in enumerate(points):
        ax = axes[k // cols][k % cols]
        sel = hist["point"] == p
        centre = 0.5 * (hist["h_low"][sel] + hist["h_high"][sel])
        ax.semilogy(centre, np.maximum(hist["density"][sel], 1e-6), color="C0")
        ax.axvline(0.5, color="grey", ls="--", lw=0.8)
        m = modes["point"] == p
        bimodal = bool(modes["bimodal"][m][0]) if m.any() else False
        i = list(mu["point"]).index(p)
        ax.set_title(f"C0 {mu['c0'][i]:g}, n_P {int(mu['n_p'][i])}" + (" (bimodal)" if bimodal else ""), fontsize=8)
        ax.set_ylim(1e-4, None)
    for k in range(len(points), rows * cols):
        axes[k // cols][k % cols].axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("H (1/a0)")
    for row in axes:
        row[0].set_ylabel("P(H)")
    fig.tight_layout()
    save(fig, out, "curvature_hist")


def plot_mu(mu, transition, out, staged=None):
    """Widom values (open symbols when a staged run also has staged values, filled otherwise) and
    staged values (filled, from staged.csv) against n_P; unconverged staged points are marked x."""
    groups = groups_of(mu)
    fig, axes = plt.subplots(1, len(groups), figsize=(4 * len(groups), 3.2), squeeze=False)
    for ax, (key, members) in zip(axes[0], groups.items()):
        members = sorted(members, key=lambda i: mu["n_p"][i])
        n = mu["n_p"][members]
        rows = [list(staged["point"]).index(mu["point"][i]) for i in members if mu["point"][i] in list(staged["point"])] if staged else []
        for name, colour, label in (("mu_ex", "k", "mu_ex"), ("mu_p", "C0", "mu_p"), ("mu_t", "C3", "mu_t")):
            y = mu[name][members].astype(float)
            e = np.nan_to_num(mu[name + "_err"][members].astype(float))
            finite = np.isfinite(y)
            ax.errorbar(n[finite], y[finite], yerr=e[finite], marker="o", ms=3, color=colour,
                        label=label + (" Widom" if rows else ""), capsize=2, mfc="none" if rows else colour,
                        ls=":" if rows else "-")
            if rows:
                sn = staged["n_p"][rows].astype(float)
                sy = staged[name][rows].astype(float)
                se = np.nan_to_num(staged[name + "_err"][rows].astype(float))
                ok = np.isfinite(sy)
                ax.errorbar(sn[ok], sy[ok], yerr=se[ok], marker="s", ms=3, color=colour, label=label + " staged", capsize=2)
                bad = ok & (staged["converged"][rows].astype(float) < 1)
                ax.plot(sn[bad], sy[bad], "x", color="grey", ms=7)
        for j in range(len(transition["kappa"])):
            same = (transition["kappa"][j], transition["c0"][j], transition["epsilon2"][j], transition["link_length"][j])
            if np.allclose(same, key) and transition["n_p_crit"][j] >= 0:
                ax.axvline(transition["n_p_crit"][j], color="grey", ls=":", label="n_P^crit")
        ax.set_title(f"kappa {key[0]:g}, C0 {key[1]:g}, eps2 {key[2]:g}, l {key[3]:g}", fontsize=8)
        ax.set_xlabel("n_P")
        ax.set_ylabel("mu (kT)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, out, "mu_vs_np")


def plot_spectra(tables, mu, out):
    """Equipartition check of each fit ([S] Fig. 8): A_p <|h_q - c h0_q|^2> (kappa q^4 + sigma q^2)
    with the fitted kappa, sigma (c = 0 for `simple`, c = kappa / (kappa q^2 + sigma) for `exact`)
    should scatter around 1 where the fit describes the spectrum."""
    spectrum, tension = tables["spectrum"], tables["tension"]
    points = sorted(set(int(p) for p in spectrum["point"]))
    if not points:
        return
    cols = min(4, len(points))
    rows = math.ceil(len(points) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False)
    for k, p in enumerate(points):
        ax = axes[k // cols][k % cols]
        sel = (spectrum["point"] == p) & (spectrum["source"] == "run")
        q, hh, err = spectrum["q"][sel], spectrum["hq2"][sel], spectrum["hq2_err"][sel]
        x, s0 = spectrum["h_h0q"][sel], spectrum["h0q2"][sel]
        i = list(mu["point"]).index(p)
        area = mu["projected_area"][i]
        for method, marker in (("simple", "o"), ("exact", "s")):
            t = (tension["point"] == p) & (tension["method"] == method) & (tension["selected"] == 1)
            if not t.any():
                continue
            kf, sf = float(tension["kappa_fit"][t][0]), float(tension["sigma_fit"][t][0])
            flag = "" if tension["ok"][t][0] == 1 else f" (flagged: {tension['flag'][t][0]})"
            if not (kf > 0):
                continue  # no stiffness to test equipartition with
            stiffness = kf * q**4 + sf * q**2
            c = kf / (kf * q**2 + sf) if method == "exact" else 0 * q
            conditional = hh - 2 * c * x + c**2 * s0
            ax.errorbar(q, area * conditional * stiffness, yerr=np.abs(area * err * stiffness), fmt=marker, ms=3,
                        capsize=2, mfc="none" if flag else None,
                        label=f"{method}: kappa {kf:.1f}, sigma {sf:.2f}{flag}")
        ax.axhline(1.0, color="grey", lw=0.8)
        ax.set_ylim(0, 3)
        ax.set_title(f"point {p}: n_P {int(mu['n_p'][i])}", fontsize=8)
        ax.set_xlabel("q (1/a0)")
        ax.set_ylabel("A_p <|h_q - c h0_q|^2> (kappa q^4 + sigma q^2)", fontsize=6)
        ax.legend(fontsize=6)
    for k in range(len(points), rows * cols):
        axes[k // cols][k % cols].axis("off")
    fig.tight_layout()
    save(fig, out, "spectra")


def plot_tubes(tables, mu, out):
    tubes, micelle = tables["tubes"], tables["micelle"]
    groups = groups_of(mu)
    fig, axes = plt.subplots(1, 4, figsize=(14, 3))
    for key, members in groups.items():
        members = sorted(members, key=lambda i: mu["n_p"][i])
        label = f"C0 {key[1]:g}, eps2 {key[2]:g}, l {key[3]:g}"
        rows = [list(tubes["point"]).index(mu["point"][i]) for i in members]
        n = tubes["n_p"][rows]
        for ax, name in zip(axes, ("n_tubes", "n_vpt", "n_ppt", "n_1")):
            ax.errorbar(n, tubes[name][rows], yerr=np.nan_to_num(tubes[name + "_err"][rows]), marker="o", ms=3,
                        capsize=2, label=label)
            ax.set_xlabel("n_P")
            ax.set_ylabel(name)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    save(fig, out, "tubes")

    fig, ax = plt.subplots(figsize=(4, 3.2))
    for key, members in groups.items():
        members = sorted(members, key=lambda i: mu["n_p"][i])
        rows = [list(tubes["point"]).index(mu["point"][i]) for i in members]
        n, n1 = tubes["n_p"][rows], tubes["n_1"][rows]
        ax.plot(n, n1, "o", ms=4, label=f"C0 {key[1]:g}, eps2 {key[2]:g}")
        for j in range(len(micelle["kappa"])):
            same = (micelle["kappa"][j], micelle["c0"][j], micelle["epsilon2"][j])
            if np.allclose(same, key[:3]) and np.isfinite(micelle["zeta"][j]):
                zeta, n_star = micelle["zeta"][j], micelle["n_p_star"][j]
                ppt = np.nanmean(np.where(tubes["n_ppt"][rows] > 0, tubes["n_ppt"][rows], np.nan))
                if np.isfinite(ppt):
                    grid = np.linspace(0.01, max(n) * 1.05, 200)
                    free = [bisect_free(x, zeta, ppt, n_star) for x in grid]
                    ax.plot(grid, free, "-", label=f"micelle: M {zeta * ppt:.1f}, n_P* {n_star:.1f}")
    ax.plot([0, max(tubes["n_p"])], [0, max(tubes["n_p"])], color="grey", lw=0.8, ls=":")
    ax.set_xlabel("n_P")
    ax.set_ylabel("n_1 (fields outside tubes)")
    ax.legend(fontsize=7)
    save(fig, out, "micelle")


def bisect_free(n_p, zeta, n_ppt, n_star):
    def total(n1):
        return n1 * (1 + (2 * n1 / n_star) ** (zeta * n_ppt - 1))

    lo, hi = 0.0, n_p
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if total(mid) < n_p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("tables", help="folder with the CSV tables of memtube analyze")
    parser.add_argument("--out", default=None, help="folder for the plots (default: the tables folder)")
    args = parser.parse_args()
    out = args.out or args.tables
    os.makedirs(out, exist_ok=True)
    names = ("mu_ex", "transition", "micelle", "spectrum", "tension", "tubes", "curvature_hist", "curvature_modes")
    tables = {name: read_table(args.tables, name + ".csv") for name in names}
    mu = tables["mu_ex"]
    plot_curvature(tables, mu, out)
    staged_path = os.path.join(args.tables, "staged.csv")
    staged = read_table(args.tables, "staged.csv") if os.path.exists(staged_path) else None
    plot_mu(mu, tables["transition"], out, staged)
    plot_spectra(tables, mu, out)
    plot_tubes(tables, mu, out)


if __name__ == "__main__":
    main()
