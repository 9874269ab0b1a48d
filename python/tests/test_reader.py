"""The Python reader against memtube itself (ctest python.reader): the same numbers as memtube's
own tables, pymbar's MBAR on u_nk() reproducing memtube's mu_ex, history segments assembled, and
damaged files refused with memtube's own message.

Needs MEMTUBE (the memtube executable) in the environment; run by ctest with the installed package."""

import csv
import os
import shutil
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

import memtube

from conftest import ENV, MEMTUBE, STAGED_CONFIG, run  # noqa: E402


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_the_reader_is_the_installed_package_not_the_source_tree():
    # ctest runs the package pip installed; the source tree must not shadow it.
    assert "site-packages" in memtube.__file__, memtube.__file__


def test_tables_hold_the_numbers_memtube_analyze_writes(work):
    r = memtube.open(work / "staged.h5")
    assert r.status == "completed" and r.step == 400 and r.windows == 3
    # 2 points x 2 ladders x 3 windows rows.
    assert len(r.replicas) == 12 and r.point_count == 2
    assert list(r.replicas["c0 [1/a0]"].unique()) == [0.5]
    mu = read_csv(work / "tables" / "mu_ex.csv")
    points = r.points
    for row in mu:
        p = int(row["point"])
        assert int(points.loc[p, "n_p"]) == int(row["n_p"])
        assert points.loc[p, "excess_area [A/A_p]"] == pytest.approx(float(row["excess_area"]), rel=1e-9)
    series = r.series
    assert len(series) == 20 * 12 and set(series["replica"]) == set(range(12))
    assert series.loc[series["production"], "step"].min() > r.equilibration_steps
    # A value read back against h5py directly (the reader reshapes (S, R) row-major).
    with h5py.File(work / "staged.h5", "r") as f:
        energy = f["series/energy"][()]
    one = series[(series["step"] == 200) & (series["replica"] == 7)]
    assert one["energy [kT]"].item() == energy[list(f_steps(work)).index(200), 7]


def f_steps(work):
    with h5py.File(work / "staged.h5", "r") as f:
        return f["series/step"][()].tolist()


def test_pymbar_on_u_nk_reproduces_memtube_mu_ex(work):
    pymbar = pytest.importorskip("pymbar")
    r = memtube.open(work / "staged.h5")
    staged = {int(row["point"]): row for row in read_csv(work / "tables" / "staged.csv")}
    for point in range(r.point_count):
        u = r.u_nk(point)
        lambdas = list(u.columns)
        assert lambdas == sorted(lambdas) and lambdas[0] == 0 and lambdas[-1] == 1
        states = u.index.get_level_values("fep-lambda")
        n_k = np.array([(states == l).sum() for l in lambdas])
        assert n_k.sum() == len(u) and (n_k > 0).all()
        mbar = pymbar.MBAR(u.to_numpy().T, n_k, relative_tolerance=1e-14, maximum_iterations=100000)
        f = mbar.f_k[-1] - mbar.f_k[0]
        mu_ex = f + r.exclusion(point)
        assert mu_ex == pytest.approx(float(staged[point]["mu_ex"]), abs=1e-6)
        # The ladders partition the pooled samples.
        assert sum(len(r.u_nk(point, ladder=l)) for l in r.staged_ladders(point)) == len(u)


def test_widom_values_are_computed_from_the_accumulators_as_memtube_does(work):
    # The derived /widom datasets are written by memtube from the accumulators; the reader computes
    # the same numbers itself (and so does not depend on datasets the C++ reader ignores).
    r = memtube.open(work / "staged.h5")
    w = r.widom
    with h5py.File(work / "staged.h5", "r") as f:
        for name in ("mu_ex", "mu_p", "mu_t", "mu_ex_block_error", "ess_ex", "ess_t", "insertions_ex"):
            stored = f["widom/" + name][()]
            column = next(c for c in w.columns if c.split(" ")[0] == name)
            assert np.allclose(w[column].to_numpy(), stored, rtol=1e-12, atol=0, equal_nan=True), name
    # Deleting a derived dataset changes nothing for either reader.
    path = work / "no_derived.h5"
    shutil.copy(work / "staged.h5", path)
    with h5py.File(path, "r+") as f:
        del f["widom/mu_ex"]
    assert run("info", str(path), cwd=work).returncode == 0
    assert memtube.open(path).widom.equals(w)


def test_dhdl_is_the_derivative_of_u_nk(work):
    r = memtube.open(work / "staged.h5")
    u, d = r.u_nk(0), r.dHdl(0)
    assert (u.index == d.index).all()
    lambdas = np.array(u.columns, dtype=float)
    # du/dlambda of the quadratic u(lambda) at the sample's lambda, by the exact central difference.
    own = u.index.get_level_values("fep-lambda").to_numpy()
    h = 1e-3
    samples = r.staged_samples()
    samples = samples[samples["point"] == 0].sort_values(["window", "ladder", "step"], kind="stable")
    a, b = samples["a [kT]"].to_numpy(), samples["b [kT]"].to_numpy()
    numeric = (((own + h) ** 2 - (own - h) ** 2) * a - 2 * 2 * h * b) / (2 * h)
    assert np.allclose(d["fep"].to_numpy(), numeric, rtol=1e-9, atol=1e-9)
    assert len(lambdas) == r.windows


def test_snapshots_read_with_their_display_triangles(work):
    r = memtube.open(work / "staged.h5")
    assert [s for s, _ in r.snapshots] == [200, 400]
    snap = memtube.read_snapshot(r.snapshots[-1][1])
    assert snap["positions"].shape == (12, 64, 3)
    assert snap["triangles"].shape == (128, 3)
    # Every display triangle is small: unwrapped, none spans the box.
    p = snap["display"][0]["points"][snap["triangles"]]
    assert np.linalg.norm(p[:, 1] - p[:, 0], axis=1).max() < 2
    checked = r.read_snapshot(len(r.snapshots) - 1)
    assert np.array_equal(checked["positions"], snap["positions"])


def test_a_snapshot_the_run_did_not_write_is_refused(work, tmp_path):
    """The listed hash catches a snapshot replaced by another valid one (the run's own, of another
    step, renamed) and a damaged copy, in both readers."""
    folder = tmp_path / "swapped"
    shutil.copytree(work, folder, ignore=shutil.ignore_patterns("interrupted", "*.csv"))
    r = memtube.open(folder / "staged.h5")
    (first, a), (_, b) = r.snapshots
    shutil.copyfile(a, b)  # a valid snapshot file, another step's
    with pytest.raises(memtube.ResultsError, match="content differs"):
        r.read_snapshot(1)
    analyzed = subprocess.run([MEMTUBE, "analyze", str(folder / "staged.h5"), "--out", str(folder / "t")],
                              env=ENV, capture_output=True, text=True)
    assert analyzed.returncode == 2 and "content differs" in analyzed.stderr
    assert len(analyzed.stderr.strip().splitlines()) == 1


def interrupted_file(work):
    """A running file with history segments: SIGINT once two segments exist."""
    folder = work / "interrupted"
    if (folder / "long.h5").exists():
        return folder / "long.h5"
    folder.mkdir()
    (folder / "long.toml").write_text(STAGED_CONFIG.replace("steps = 400", "steps = 1000000")
                                      .replace("snapshot_interval = 200", "snapshot_interval = 0"))
    process = subprocess.Popen([MEMTUBE, "run", "long.toml", "-o", "long.h5", "--threads", "1"], cwd=folder,
                               env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    history = folder / "long.h5.history"
    deadline = time.time() + 60
    while time.time() < deadline and (not history.is_dir() or len(list(history.iterdir())) < 2):
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 3, err
    return folder / "long.h5"


def test_history_segments_are_assembled_like_memtube_does(work):
    path = interrupted_file(work)
    r = memtube.open(path)
    assert r.status == "interrupted"
    with h5py.File(path, "r") as f:
        segments = len(f["history/files"][()].split(b"\n")) if "history" in f else 0
    assert segments >= 2
    info = run("info", str(path), cwd=work)
    assert info.returncode == 0, info.stderr
    # memtube info's count of series samples equals the rows the reader assembled.
    line = next(l for l in info.stdout.splitlines() if l.strip().startswith("series:"))
    assert int(line.split()[1]) == len(r.series) // len(r.replicas)
    steps = r.series["step"].unique()
    assert (np.diff(steps) == 20).all() and steps[0] == 20


# Damage, each applied to a fresh copy; memtube info and the reader must refuse it alike.
def delete(dataset):
    def damage(f):
        del f[dataset]
    return damage


def set_attr(name, value):
    def damage(f):
        f.attrs[name] = value
    return damage


def rewrite(dataset, change):
    def damage(f):
        data = change(f[dataset][()])
        del f[dataset]
        f.create_dataset(dataset, data=data)
    return damage


DAMAGES = {
    "no staged a": delete("staged/a"),
    "no replicas kappa": delete("replicas/kappa"),
    "format": set_attr("format", np.bytes_(b"other")),
    "newer format": set_attr("format_version", np.int64(99)),
    "point out of range": rewrite("replicas/point", lambda x: x + 5),
    "short series": rewrite("series/energy", lambda x: x[:-1]),
    "staged members": rewrite("staged/members", lambda x: x[:, ::-1]),
    "lambdas not ending at 1": rewrite("staged/lambdas", lambda x: x * 0.5),
    "snapshot steps": rewrite("snapshots/step", lambda x: x[::-1]),
    "negative histogram": rewrite("curvature_histogram/counts", lambda x: -x),
    # A mode index out of the transform grid crashed --extend (issue: nothing silently wrong).
    "spectrum mode out of range": rewrite("spectrum/m", lambda x: x + 1000),
    "spectrum mode negative": rewrite("spectrum/m", lambda x: -1 - x),
    "NaN kappa": rewrite("replicas/kappa", lambda x: x * np.nan),
    "negative kappa": rewrite("replicas/kappa", lambda x: -x),
    "inf link length": rewrite("replicas/link_length", lambda x: x * np.inf),
    "status bogus": set_attr("status", np.bytes_(b"bogus")),
    "completed early": set_attr("total_steps", np.int64(800)),
    "negative move count": rewrite("checkpoint/move_counts", lambda x: -1 - x),
    # From the independent review's fuzz: each was a crash, a hang or accepted by one reader only.
    "empty widom edges": rewrite("widom/curvature_edges", lambda x: x[:0]),
    "empty histogram edges": rewrite("curvature_histogram/edges", lambda x: x[:0]),
    "huge q_max": lambda f: f["spectrum"].attrs.__setitem__("q_max", np.float64(1e5)),
    "series column deleted": delete("series/energy"),
    "NaN staged a": rewrite("staged/a", lambda x: x * np.nan),
    "widom accumulator NaN": rewrite("widom/accumulators/scaled_weight_sum", lambda x: x * np.nan),
    "neighbors out of range": rewrite("checkpoint/neighbors", lambda x: x + 1000),
    "NaN positions": rewrite("checkpoint/positions", lambda x: x * np.nan),
    "no counter names": delete("checkpoint/move_counter_names"),
    "status as a variable-length string": lambda f: f.attrs.__setitem__("status", "completed"),
    "NaN vertex step": rewrite("checkpoint/vertex_step", lambda x: x * np.nan),
    "checkerboard zero": rewrite("replicas/checkerboard_cells_x", lambda x: x * 0),
}

def damaged_copy(work, prefix, case, damage):
    """A copy of the staged file with `damage` applied through h5py, and memtube info's answer."""
    path = work / f"{prefix}_{case.replace(' ', '_')}.h5"
    shutil.copy(work / "staged.h5", path)
    with h5py.File(path, "r+") as f:
        damage(f)
    return path, run("info", str(path), cwd=work)


# Refused by both, the messages worded by each reader's own layer (HDF5 conversion, Python types).
REFUSED_BY_BOTH = {
    "NaN total_steps": set_attr("total_steps", np.float64(np.nan)),
    "inf windows": lambda f: f["staged"].attrs.__setitem__("windows", np.float64(np.inf)),
}


@pytest.mark.parametrize("case", sorted(REFUSED_BY_BOTH))
def test_damage_refused_by_both_readers_as_results_errors(work, case):
    path, info = damaged_copy(work, "refused", case, REFUSED_BY_BOTH[case])
    assert info.returncode == 2 and info.stderr.strip().count("\n") == 0, (case, info.stdout, info.stderr)
    with pytest.raises(memtube.ResultsError):
        memtube.open(path)


@pytest.mark.parametrize("case", sorted(DAMAGES))
def test_damaged_files_are_refused_with_memtubes_message(work, case):
    path, info = damaged_copy(work, "damaged", case, DAMAGES[case])
    assert info.returncode == 2, (case, info.stdout)
    message = info.stderr.strip()
    assert message.startswith("memtube info: ") and "\n" not in message
    with pytest.raises(memtube.ResultsError) as refused:
        memtube.open(path)
    assert str(refused.value) == message[len("memtube info: "):]


def test_a_damaged_history_segment_is_refused_with_memtubes_message(work):
    source = interrupted_file(work)
    folder = work / "segment_damage"
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir()
    shutil.copy(source, folder / "long.h5")
    shutil.copytree(str(source) + ".history", folder / "long.h5.history")
    first = sorted((folder / "long.h5.history").iterdir())[0]
    data = bytearray(first.read_bytes())
    data[len(data) // 2] ^= 0x40
    first.write_bytes(bytes(data))
    info = run("info", str(folder / "long.h5"), cwd=folder)
    assert info.returncode == 2
    with pytest.raises(memtube.ResultsError) as refused:
        memtube.open(folder / "long.h5")
    assert str(refused.value) == info.stderr.strip()[len("memtube info: "):]
    assert "history segment" in str(refused.value)


def test_a_missing_file_is_refused_like_memtube_does(work):
    info = run("info", "nothing.h5", cwd=work)
    with pytest.raises(memtube.ResultsError) as refused:
        memtube.open(work / "nothing.h5")
    assert info.returncode == 2
    assert str(refused.value).replace(str(work) + "/", "") == info.stderr.strip()[len("memtube info: "):]


def test_a_spectrum_mode_out_of_the_grid_is_refused_by_extend_not_a_crash(work):
    # It passed info and analyze and then segfaulted `run --extend` (exit 139) before.
    path = work / "extend_mode.h5"
    shutil.copy(work / "staged.h5", path)
    with h5py.File(path, "r+") as f:
        rewrite("spectrum/m", lambda x: x + 1000)(f)
    done = run("run", "staged.toml", "-o", str(path), "--extend", "100", "--threads", "1", cwd=work)
    assert done.returncode == 2, done.stderr
    assert "spectrum/n, m, qx, qy, q" in done.stderr
