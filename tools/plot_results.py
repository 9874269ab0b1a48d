#!/usr/bin/python3
"""Plots of the paper's figures from the CSV tables of `memtube analyze` (docs/analysis.md).

Usage: tools/plot_results.py TABLE_DIR [--out DIR]

Writes PNG and PDF files: curvature_hist (P(H) per point), mu_vs_np (mu_ex, mu_p, mu_t against
n_P per parameter set, n_P^crit marked; Widom and, where staged.csv exists, staged values;
unconverged values hollow and grey), free_energy (staged runs: MBAR overlap matrix, Delta F per
window pair, <du/dlambda> against lambda, forward/backward convergence, replica flow), spectra (A_p <|h_q|^2> q^4 kappa... with both fits),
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


def fail(message):
    """Bad input: one line on stderr, exit 2 (as memtube itself)."""
    print(message, file=sys.stderr)
    sys.exit(2)


def read_table(folder, name):
    path = os.path.join(folder, name)
    if not os.path.exists(path):
        fail(f"plot_results: {path} is missing (run memtube analyze first)")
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


def draw_estimates(ax, x, y, err, converged, colour, marker, label, ls="-"):
    """A line in the quantity's colour (the legend entry), converged values as filled markers with
    error bars on it, unconverged ones as hollow grey markers with grey error bars, so no
    unconverged number looks like a result. Returns whether any value was unconverged."""
    x, y, err = np.asarray(x, float), np.asarray(y, float), np.nan_to_num(np.asarray(err, float))
    ok = np.isfinite(y)
    good = ok & np.asarray(converged, bool)
    bad = ok & ~np.asarray(converged, bool)
    if ok.any():
        ax.plot(x[ok], y[ok], color=colour, lw=1, ls=ls, marker=marker, ms=0, label=label)
    if good.any():
        ax.errorbar(x[good], y[good], yerr=err[good], marker=marker, ms=4, color=colour, capsize=2, ls="none")
    if bad.any():
        ax.errorbar(x[bad], y[bad], yerr=err[bad], marker=marker, ms=5, color="grey", mfc="none", capsize=2,
                    ls="none")
    return bool(bad.any())


def unconverged_legend_entry(ax):
    ax.errorbar([], [], yerr=[], marker="o", ms=5, color="grey", mfc="none", ls="none",
                label="unconverged (hollow grey)")


def plot_mu(mu, transition, out, staged=None):
    """Widom values (circles) and, where staged.csv exists, staged values (squares) against n_P.
    Unconverged values of either method are hollow grey markers with an "unconverged" legend entry."""
    groups = groups_of(mu)
    fig, axes = plt.subplots(1, len(groups), figsize=(4.4 * len(groups), 3.4), squeeze=False)
    for ax, (key, members) in zip(axes[0], groups.items()):
        members = sorted(members, key=lambda i: mu["n_p"][i])
        n = mu["n_p"][members]
        staged_points = list(staged["point"]) if staged else []
        rows = [staged_points.index(mu["point"][i]) for i in members if mu["point"][i] in staged_points]
        any_unconverged = False
        for name, colour, label in (("mu_ex", "k", "mu_ex"), ("mu_p", "C0", "mu_p"), ("mu_t", "C3", "mu_t")):
            kind = name.split("_")[1]
            any_unconverged |= draw_estimates(ax, n, mu[name][members], mu[name + "_err"][members],
                                              mu["converged_" + kind][members].astype(float) >= 1, colour, "o",
                                              label + " Widom", ls=":" if rows else "-")
            if rows:
                converged = staged["converged" if name == "mu_ex" else "converged_" + kind][rows].astype(float) >= 1
                any_unconverged |= draw_estimates(ax, staged["n_p"][rows], staged[name][rows],
                                                  staged[name + "_err"][rows], converged, colour, "s",
                                                  label + " staged")
        if any_unconverged:
            unconverged_legend_entry(ax)
        for j in range(len(transition["kappa"])):
            same = (transition["kappa"][j], transition["c0"][j], transition["epsilon2"][j], transition["link_length"][j])
            if np.allclose(same, key) and transition["n_p_crit"][j] >= 0:
                settled = float(transition["converged"][j]) >= 1
                ax.axvline(transition["n_p_crit"][j], color="k" if settled else "grey", ls=":",
                           label="n_P^crit" + ("" if settled else " (from unconverged mu)"))
        ax.set_title(f"kappa {key[0]:g}, C0 {key[1]:g}, eps2 {key[2]:g}, l {key[3]:g}", fontsize=8)
        ax.set_xlabel("n_P")
        ax.set_ylabel("mu (kT)")
        ax.legend(fontsize=6)
    fig.tight_layout()
    save(fig, out, "mu_vs_np")


def plot_free_energy(folder, out):
    """What alchemical tools show, per staged point (one row each): the MBAR overlap matrix, Delta F
    between neighbouring windows, <du/dlambda> against lambda (TI), forward/backward convergence
    of mu_ex, and the replica flow f(k) through the ladder."""
    staged = read_table(folder, "staged.csv")
    windows = read_table(folder, "staged_windows.csv")
    overlap = read_table(folder, "staged_overlap.csv")
    convergence = read_table(folder, "staged_convergence.csv")
    points = [int(p) for p in staged["point"]]
    fig, axes = plt.subplots(len(points), 5, figsize=(17, 3.1 * len(points)), squeeze=False)
    for row, p in zip(axes, points):
        i = points.index(p)
        converged = float(staged["converged"][i]) >= 1
        verdict = "converged" if converged else f"UNCONVERGED ({staged['unconverged_reasons'][i]})"
        w = windows["point"] == p
        lam, f = windows["lambda"][w], windows["free_energy"][w]
        K = len(lam)
        o = overlap["point"] == p
        matrix = np.full((K, K), np.nan)
        for a, b, v in zip(overlap["i"][o], overlap["j"][o], overlap["overlap"][o]):
            matrix[int(a), int(b)] = v
        image = row[0].imshow(matrix, cmap="Blues", vmin=0, vmax=max(0.3, np.nanmax(matrix)))
        for a in range(K):
            for b in range(K):
                if np.isfinite(matrix[a, b]) and matrix[a, b] >= 0.01:
                    row[0].text(b, a, f"{matrix[a, b]:.2f}", ha="center", va="center", fontsize=5)
        ticks = range(0, K, max(1, K // 8))
        row[0].set_xticks(ticks)
        row[0].set_yticks(ticks)
        row[0].set_title(f"point {p}, n_P {int(staged['n_p'][i])}: MBAR overlap", fontsize=8)
        row[0].set_xlabel("window")
        row[0].set_ylabel("window")
        fig.colorbar(image, ax=row[0], fraction=0.046)
        row[1].bar(np.arange(K - 1) + 0.5, np.diff(f), width=0.8, color="C0" if converged else "lightgrey",
                   edgecolor="C0" if converged else "grey")
        row[1].set_xticks(np.arange(K - 1) + 0.5, [f"{k}|{k + 1}" for k in range(K - 1)], fontsize=6)
        row[1].set_xlabel("window pair k|k+1")
        row[1].set_ylabel("f_{k+1} - f_k (kT)")
        row[1].set_title("Delta F per neighbouring window", fontsize=8)
        mean, err = windows["du_dlambda_mean"][w], np.nan_to_num(windows["du_dlambda_err"][w])
        row[2].errorbar(lam, mean, yerr=err, marker="o", ms=3, capsize=2, color="C2" if converged else "grey",
                        mfc=None if converged else "none")
        row[2].fill_between(lam, 0, mean, color="C2", alpha=0.12)
        row[2].axhline(0, color="grey", lw=0.6)
        row[2].set_xlabel("lambda")
        row[2].set_ylabel("<du/dlambda> (kT)")
        ti, ti_err = float(staged["ti_mu_ex"][i]), float(staged["ti_mu_ex_err"][i])
        row[2].set_title(f"TI: mu_ex {ti:.2f} +- {ti_err:.2f} kT", fontsize=8)
        c = convergence["point"] == p
        mu_ex, mu_err = float(staged["mu_ex"][i]), float(staged["mu_ex_err"][i])
        if c.any():
            row[3].plot(convergence["fraction"][c], convergence["forward_mu_ex"][c], "o-", ms=3, label="forward")
            row[3].plot(convergence["fraction"][c], convergence["backward_mu_ex"][c], "s-", ms=3, label="backward")
        if np.isfinite(mu_err):
            row[3].axhspan(mu_ex - mu_err, mu_ex + mu_err, color="grey", alpha=0.25, label="mu_ex +- error")
        row[3].set_xlabel("fraction of production")
        row[3].set_ylabel("mu_ex (kT)")
        row[3].set_title(f"MBAR mu_ex {mu_ex:.2f} +- {mu_err:.2f} kT: {verdict}", fontsize=7,
                         color="k" if converged else "grey")
        row[3].legend(fontsize=6)
        up = windows["up_fraction"][w]
        row[4].plot(np.arange(K), up, "o-", ms=3, color="C4")
        row[4].plot([0, K - 1], [1, 0], color="grey", ls=":", lw=0.8, label="ideal flow")
        row[4].set_ylim(-0.05, 1.05)
        row[4].set_xlabel("window")
        row[4].set_ylabel("f(k): share on the way up")
        row[4].set_title(f"replica flow ({int(staged['round_trips'][i])} round trips)", fontsize=8)
        row[4].legend(fontsize=6)
    fig.tight_layout()
    save(fig, out, "free_energy")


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
    if not os.path.isdir(args.tables):
        fail(f"plot_results: {args.tables} is not a folder of memtube analyze tables")
    try:
        plot_all(args)
    except SystemExit:
        raise
    except Exception as error:  # a truncated or hand-edited table: one line, exit 2
        fail(f"plot_results: the tables in {args.tables} cannot be plotted ({type(error).__name__}: {error})")


def plot_all(args):
    out = args.out or args.tables
    os.makedirs(out, exist_ok=True)
    names = ("mu_ex", "transition", "micelle", "spectrum", "tension", "tubes", "curvature_hist", "curvature_modes")
    tables = {name: read_table(args.tables, name + ".csv") for name in names}
    mu = tables["mu_ex"]
    plot_curvature(tables, mu, out)
    staged_path = os.path.join(args.tables, "staged.csv")
    staged = read_table(args.tables, "staged.csv") if os.path.exists(staged_path) else None
    plot_mu(mu, tables["transition"], out, staged)
    if staged is not None:
        plot_free_energy(args.tables, out)
    plot_spectra(tables, mu, out)
    plot_tubes(tables, mu, out)


if __name__ == "__main__":
    main()
