#!/usr/bin/python3
"""Membrane snapshots rendered to PNG without ParaView (matplotlib, Debian python3-matplotlib).

Usage: tools/render_snapshots.py RESULTS.h5 [--out DIR] [--step STEP] [--points P,P,...]

For the chosen snapshot (default: the last) and the first replica of every sweep point (the
lambda = 0 window in staged runs), writes snapshot_point<P>_H0.png (the surface coloured by the
proteins' spontaneous curvature H0; white where there is none) and snapshot_point<P>_H.png
(coloured by the mean curvature H), and collage.png: every point's surface coloured by H0, in a
grid of n_P (columns) against the excess area and C0 (rows), like Fig. 1 of Tourdot et al.,
PRE 2015. Reads through the memtube Python package (python/, docs/python.md)."""
import argparse
import os
import sys

import numpy as np

try:
    import memtube
except ImportError:  # run from the repository without the package installed
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
    import memtube

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import cm, colors  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402


def fail(message):
    """Bad input: one line on stderr, exit 2 (as memtube itself)."""
    print(message, file=sys.stderr)
    sys.exit(2)


def draw_surface(ax, snapshot, replica, quantity, norm, cmap):
    """The replica's display triangles (unwrapped corners), each coloured by the mean of its corners'
    `quantity` ("spontaneous_curvature" or "mean_curvature"), lit from above."""
    display = snapshot["display"][replica]
    corners = display["points"][snapshot["triangles"]].copy()  # (F, 3 corners, 3)
    box = snapshot["box_length"][replica]
    # Each triangle moved by whole box lengths so that its centroid lies in [0, L): one periodic
    # sheet in the box, not triangles scattered where they were unwrapped.
    centroid = corners.mean(axis=1)
    for axis in (0, 1):
        corners[:, :, axis] -= (np.floor(centroid[:, axis] / box[axis]) * box[axis])[:, None]
    values = display[quantity][snapshot["triangles"]].mean(axis=1)
    face = cmap(norm(values))
    if quantity == "spontaneous_curvature":
        face[values == 0] = (0.93, 0.93, 0.93, 1)  # bare membrane
    # Simple shading: brightness from the face normal's z component.
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    shade = 0.55 + 0.45 * np.abs(normal[:, 2:3] / np.maximum(length, 1e-12))
    face[:, :3] *= shade
    ax.add_collection3d(Poly3DCollection(corners, facecolors=face, edgecolors="none", linewidths=0))
    z = corners[..., 2]
    middle = 0.5 * (z.max() + z.min())
    half = max(box) / 2
    ax.set_xlim(0, box[0])
    ax.set_ylim(0, box[1])
    ax.set_zlim(middle - half, middle + half)
    ax.set_box_aspect((1, box[1] / box[0], 0.8), zoom=1.2)
    ax.view_init(elev=28, azim=-60)
    ax.set_axis_off()


def first_replicas(results, points):
    table = results.replicas
    chosen = {}
    for p in points:
        rows = table[(table["point"] == p) & (table["window"] <= 0)]
        if len(rows):
            chosen[p] = int(rows.index[0])
    return chosen


def main():
    try:
        render(parse_arguments())
    except SystemExit:
        raise
    except Exception as error:  # a damaged snapshot, an unwritable --out: one line, exit 2
        fail(f"render_snapshots: {type(error).__name__}: {error}")


def parse_arguments():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results", help="memtube results file (.h5)")
    parser.add_argument("--out", default=".", help="folder for the PNG files (default: .)")
    parser.add_argument("--step", type=int, default=None, help="snapshot step (default: the last)")
    parser.add_argument("--points", default=None, help="comma-separated sweep points (default: all)")
    return parser.parse_args()


def render(args):
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        fail(f"render_snapshots: --out {args.out} exists and is not a folder")
    try:
        results = memtube.open(args.results)
    except memtube.ResultsError as error:
        fail(f"render_snapshots: {error}")
    if not results.snapshots:
        fail(f"render_snapshots: {args.results} has no snapshots (set output.snapshot_interval)")
    steps = [s for s, _ in results.snapshots]
    if args.step is None:
        index = len(steps) - 1
    elif args.step in steps:
        index = steps.index(args.step)
    else:
        fail(f"render_snapshots: no snapshot at step {args.step} (snapshots at {steps})")
    step = steps[index]
    try:
        snapshot = results.read_snapshot(index)
    except memtube.ResultsError as error:
        fail(f"render_snapshots: {error}")
    try:
        points = ([int(p) for p in args.points.split(",")] if args.points else list(range(results.point_count)))
    except ValueError:
        fail(f"render_snapshots: --points {args.points!r} is not a list of point numbers")
    bad = [p for p in points if not 0 <= p < results.point_count]
    if bad:
        fail(f"render_snapshots: no sweep point {bad[0]} (the run has {results.point_count})")
    os.makedirs(args.out, exist_ok=True)
    chosen = first_replicas(results, points)
    info = results.points
    h0_values = np.concatenate([snapshot["display"][r]["spontaneous_curvature"] for r in chosen.values()])
    h0_top = float(np.percentile(h0_values[h0_values > 0], 99)) if (h0_values > 0).any() else 1.0
    # Light for a bare membrane, dark red where the fields' spontaneous curvature is largest.
    h0_norm, h0_map = colors.Normalize(0, h0_top), matplotlib.colormaps["YlOrRd"]
    h_values = np.concatenate([snapshot["display"][r]["mean_curvature"] for r in chosen.values()])
    h_limit = float(np.percentile(np.abs(h_values), 99)) or 1.0
    h_norm, h_map = colors.TwoSlopeNorm(0, -h_limit, h_limit), matplotlib.colormaps["coolwarm"]

    def title(p):
        row = info.loc[p]
        return (f"point {p}: n_P {int(row['n_p'])}, C0 {row['c0 [1/a0]']:g}, "
                f"A/A_p {row['excess_area [A/A_p]']:.3f}")

    for p, r in chosen.items():
        for quantity, norm, cmap, name, label in (
                ("spontaneous_curvature", h0_norm, h0_map, "H0", "H0 (1/a0)"),
                ("mean_curvature", h_norm, h_map, "H", "H (1/a0)")):
            fig = plt.figure(figsize=(5, 4.4))
            ax = fig.add_subplot(projection="3d")
            draw_surface(ax, snapshot, r, quantity, norm, cmap)
            ax.set_title(f"{title(p)}\nstep {step}, replica {r}", fontsize=8)
            fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.6, label=label)
            name_out = os.path.join(args.out, f"snapshot_point{p}_{name}.png")
            fig.savefig(name_out, dpi=130, bbox_inches="tight")
            plt.close(fig)
            print(f"render_snapshots: wrote {name_out}")

    # The collage: n_P across, the frame (link length or excess-area target) and C0 down; each panel
    # gives its measured A/A_p.
    def row_key(p):
        return (float(info.loc[p, "link_length [a0]"]), float(info.loc[p, "excess_area_target"]),
                float(info.loc[p, "c0 [1/a0]"]))

    rows = sorted({row_key(p) for p in chosen}, key=lambda x: (x[2], x[1], x[0]))
    row_of = {p: rows.index(row_key(p)) for p in chosen}
    counts = sorted({int(info.loc[p, "n_p"]) for p in chosen})
    fig = plt.figure(figsize=(3.0 * len(counts) + 1, 2.8 * len(rows)))
    for p, r in chosen.items():
        column = counts.index(int(info.loc[p, "n_p"]))
        ax = fig.add_subplot(len(rows), len(counts), row_of[p] * len(counts) + column + 1, projection="3d")
        draw_surface(ax, snapshot, r, "spontaneous_curvature", h0_norm, h0_map)
        ax.set_title(f"n_P {int(info.loc[p, 'n_p'])}, A/A_p {info.loc[p, 'excess_area [A/A_p]']:.3f}", fontsize=8)
        if column == 0:
            link, target, c0 = rows[row_of[p]]
            frame = f"target A/A_p {target:g}" if target > 0 else f"l {link:g} a0"
            ax.text2D(-0.05, 0.5, f"{frame}\nC0 {c0:g}", transform=ax.transAxes, fontsize=8, ha="right",
                      va="center")
    fig.suptitle(f"{os.path.basename(args.results)}, step {step}: surfaces coloured by H0", fontsize=10)
    fig.colorbar(cm.ScalarMappable(norm=h0_norm, cmap=h0_map), ax=fig.axes, shrink=0.5, label="H0 (1/a0)")
    name_out = os.path.join(args.out, "collage.png")
    fig.savefig(name_out, dpi=110, bbox_inches="tight")
    plt.close(fig)
    print(f"render_snapshots: wrote {name_out}")


if __name__ == "__main__":
    main()
