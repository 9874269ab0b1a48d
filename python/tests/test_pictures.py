"""The pictures a scientist sees first (ctest python.reader): tools/render_snapshots.py renders
every point's surface and the collage; tools/plot_results.py writes the free-energy figure and
draws unconverged values as hollow grey markers."""

import importlib.util
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

TOOLS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools")


def load_tool(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(TOOLS, name + ".py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def picture(path):
    """The PNG as an array; asserts it holds a picture, not a blank canvas."""
    image = matplotlib.image.imread(path)
    assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 200, image.shape
    assert image[..., :3].std() > 0.05, f"{path} is nearly uniform"
    return image


def test_snapshots_render_each_point_and_a_collage(work):
    out = work / "pictures"
    done = subprocess.run([sys.executable, os.path.join(TOOLS, "render_snapshots.py"), str(work / "staged.h5"),
                           "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    for p in (0, 1):
        for quantity in ("H0", "H"):
            picture(out / f"snapshot_point{p}_{quantity}.png")
    collage = picture(out / "collage.png")
    # Two points (n_P 0 and 2) side by side: wider than tall.
    assert collage.shape[1] > collage.shape[0]
    # The point with fields shows colour (H0 > 0) where the bare one is grey: the two H0 pictures differ.
    bare, fields = picture(out / "snapshot_point0_H0.png"), picture(out / "snapshot_point1_H0.png")
    saturation = lambda im: (im[..., :3].max(axis=2) - im[..., :3].min(axis=2)).mean()  # noqa: E731
    assert saturation(fields) > saturation(bare)


def test_a_missing_snapshot_step_is_one_line_and_exit_2(work):
    done = subprocess.run([sys.executable, os.path.join(TOOLS, "render_snapshots.py"), str(work / "staged.h5"),
                           "--step", "7"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and done.stderr.strip().count("\n") == 0
    assert "no snapshot at step 7" in done.stderr


def test_the_free_energy_figure_is_written_from_the_staged_tables(work):
    out = work / "plots"
    done = subprocess.run(["/usr/bin/python3", os.path.join(TOOLS, "plot_results.py"), str(work / "tables"),
                           "--out", str(out)], capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr
    picture(out / "free_energy.png")
    picture(out / "mu_vs_np.png")


def test_unconverged_values_are_hollow_grey_markers_with_a_legend_entry():
    plot = load_tool("plot_results")
    fig, ax = plt.subplots()
    any_bad = plot.draw_estimates(ax, [0, 1, 2], [1.0, 2.0, 3.0], [0.1, 0.1, 0.1], [True, False, True], "C3", "o",
                                  "mu_ex Widom")
    assert any_bad
    plot.unconverged_legend_entry(ax)
    markers = [line for line in ax.lines if line.get_marker() == "o" and len(line.get_xdata())]
    hollow = [m for m in markers if m.get_markerfacecolor() == "none"]
    filled = [m for m in markers if m.get_markerfacecolor() != "none" and m.get_markersize() > 0]
    assert len(hollow) == 1 and list(hollow[0].get_xdata()) == [1.0]
    assert matplotlib.colors.to_hex(hollow[0].get_color()) == matplotlib.colors.to_hex("grey")
    assert sorted(x for m in filled for x in m.get_xdata()) == [0.0, 2.0]
    labels = [t.get_text() for t in ax.legend().get_texts()]
    assert "unconverged (hollow grey)" in labels and "mu_ex Widom" in labels
    plt.close(fig)
    # Everything converged: no unconverged entry is needed.
    fig, ax = plt.subplots()
    assert not plot.draw_estimates(ax, [0, 1], [1.0, 2.0], [0.1, 0.1], [True, True], "k", "o", "x")
    plt.close(fig)
    assert np.isfinite(1.0)
