#!/usr/bin/python3
"""Impossible stored values (ctest fuzz.stored_values, label long): one value of every numeric
dataset of a plain and a staged results file rewritten through h5py (so every HDF5 checksum is
valid) as NaN, +inf, -inf, a negative number, 2^31-1, 2^63-1, 1e300, or the dataset retyped or
reshaped; each damaged file goes through `memtube info`, `memtube analyze`, `memtube run --resume`
and `memtube run --extend`, and through the Python reader (`memtube.open`), which must decide
as `memtube info` does, with the same message.

What each case must give is judged here, from the dataset's documented meaning (docs/output.md),
not from the readers' own layout table: an impossible value or layout must be refused with exit 2
and one line by all four commands; a possible one may be read (exit 0) or refused. Never a signal,
a hang, another exit code, and never exit 0 with a changed output for an impossible value.

Usage: fuzz_values.py MEMTUBE WORK_DIR
"""
import concurrent.futures
import fnmatch
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

# The Python reader from this source tree: it must refuse what `memtube info` refuses, with the
# same message (docs/python.md names the one check it leaves to C++: the stored config's table).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
import memtube as python_reader  # noqa: E402

BASE = """
[membrane]
nx = 8
ny = 8
[proteins]
c0 = 0.5
count = [0, 2]
[run]
steps = 200
replicas = 1
seed = 5
[widom]
interval = 20
insertions = 4
block_samples = 2
[output]
sample_interval = 20
snapshot_interval = 0
checkpoint_interval = 100
test_area_epsilon = 0.001
"""
STAGED = BASE + """
[insertion]
method = "both"
windows = 2
interval = 10
exchange_interval = 10
"""

# Values each dataset may hold (docs/output.md). Keys are fnmatch patterns, first match wins.
#   neg: a negative number is possible; big: any large finite value is possible (no bound the
#   file states); nan / pinf / ninf: NaN, +inf, -inf are possible.
POSSIBLE = [
    ("replicas/sigma_bare", {"neg"}),
    ("replicas/c0", {"neg"}),
    ("series/energy", {"neg", "big"}),
    ("series/area", {"big"}),
    ("series/excess_area", {"big"}),
    ("series/mean_curvature_squared", {"big"}),
    ("series/test_area_*", {"neg", "big", "pinf"}),
    ("widom/mu_ex", {"neg", "big", "pinf", "nan"}),
    ("widom/mu_p", {"neg", "big", "pinf", "nan"}),
    ("widom/mu_t", {"neg", "big", "pinf", "nan"}),
    ("widom/mu_*_block_error", {"big", "nan"}),
    ("widom/ess_*", {"big", "nan"}),
    ("widom/point_mu_*_mean", {"neg", "big", "pinf", "nan"}),
    ("widom/point_mu_*_std", {"big", "pinf", "nan"}),
    ("widom/mu_by_curvature", {"neg", "big", "pinf", "nan"}),
    ("widom/insertions_*", {"big"}),
    ("widom/*/log_weight_max", {"neg", "big", "ninf"}),
    ("widom/*/log_squared_weight_max", {"neg", "big", "ninf"}),
    ("widom/*/scaled_*", {"big"}),
    ("curvature_histogram/density", {"big", "nan"}),
    ("spectrum/hh", {"big", "nan"}),
    ("spectrum/h0h0", {"big", "nan"}),
    ("spectrum/h_h0", {"neg", "big", "nan"}),
    ("spectrum/hh_sum", {"big"}),
    ("spectrum/h0h0_sum", {"big"}),
    ("spectrum/h_h0_sum", {"neg", "big"}),
    ("staged/b", {"neg", "big"}),
    ("staged/a", {"big"}),
    ("staged/host_curvature", {"neg", "big"}),
    ("staged/round_trips", {"big"}),
    ("staged/exchange_attempts", {"big"}),
    ("checkpoint/move_counts", {"big"}),
    ("checkpoint/positions", {"neg"}),
    # Derived tables the readers recompute from the raw ones: any finite value is possible there
    # only as far as the rules above say; the rest of the datasets hold counts, indices, settings
    # or parameters whose bounds the config or the other datasets fix.
]


def possible(name, kind):
    for pattern, kinds in POSSIBLE:
        if fnmatch.fnmatch(name, pattern):
            return kind in kinds
    return False


def mutations(dataset):
    """(label, kind, function of the numpy array giving the damaged array) for one dataset."""
    data = dataset[()]
    out = []
    if data.dtype.kind == "f":
        for label, value, kind in (("NaN", np.nan, "nan"), ("+inf", np.inf, "pinf"), ("-inf", -np.inf, "ninf"),
                                   ("1e300", 1e300, "big")):
            out.append((label, kind, value))
        middle = np.ravel(data)[np.ravel(data).size // 2]
        out.append(("negative", "neg", -(abs(float(middle)) + 1) if np.isfinite(middle) else -1.0))
        out.append(("retyped float32", "layout", "float32"))
    elif data.dtype.kind in "iu":
        out.append(("negative", "neg", -2))
        out.append(("2^31-1", "big", 2**31 - 1))
        out.append(("2^63-1", "big", 2**63 - 1))
        out.append(("retyped", "layout", "int64" if data.dtype.itemsize == 4 else "int32"))
    out.append(("reshaped", "layout", "reshape"))
    return out


def damage(path, name, value):
    with h5py.File(path, "r+") as f:
        data = f[name][()]
        attrs = dict(f[name].attrs)
        if isinstance(value, str) and value == "reshape":
            changed = data.T if data.ndim >= 2 and data.shape[0] != data.shape[-1] else data.reshape(data.shape + (1,))
        elif isinstance(value, str):
            changed = data.astype(value)
        else:
            flat = np.ravel(data).copy()
            if value == 2**63 - 1 or (isinstance(value, float) and flat.dtype.kind in "iu"):
                flat = flat.astype(np.int64 if value == 2**63 - 1 else np.float64)
            elif flat.dtype.kind == "u" and value < 0:
                flat = flat.astype(np.int64)
            flat[flat.size // 2] = value
            changed = flat.reshape(data.shape)
        del f[name]
        f.create_dataset(name, data=changed)
        for k, v in attrs.items():
            f[name].attrs[k] = v


memtube, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
os.chdir(work)
env = dict(os.environ, OMP_PROC_BIND="false", OMP_NUM_THREADS="1")


def call(*args, cwd=None):
    try:
        p = subprocess.run([memtube, *args], capture_output=True, text=True, timeout=60, env=env, cwd=cwd)
    except subprocess.TimeoutExpired:
        return None, "", "timeout"
    return p.returncode, p.stdout, p.stderr


def info_text(path, cwd):
    code, out, err = call("info", path, cwd=cwd)
    return code, out.replace(path, "FILE"), err


def tables(folder):
    if not os.path.isdir(folder):
        return {}
    return {n: open(os.path.join(folder, n)).read() for n in sorted(os.listdir(folder)) if n.endswith(".csv")}


def outputs(path, config, cwd):
    """The four commands on `path`: [(command, code, stderr, output)]."""
    results = []
    code, out, err = info_text(path, cwd)
    results.append(("info", code, err, out))
    shutil.rmtree(os.path.join(cwd, "tables"), ignore_errors=True)
    code, _, err = call("analyze", path, "--out", "tables", cwd=cwd)
    results.append(("analyze", code, err, tables(os.path.join(cwd, "tables"))))
    for command, extra in (("resume", ["--resume"]), ("extend", ["--extend", "20"])):
        copy = os.path.join(cwd, command + ".h5")
        shutil.copy(os.path.join(cwd, path), copy)
        with h5py.File(copy, "r+") as f:
            if command == "resume":
                f.attrs["status"] = np.bytes_(b"running")
        code, _, err = call("run", config, "--output", command + ".h5", *extra, "--threads", "1", cwd=cwd)
        after = info_text(command + ".h5", cwd)[1] if code == 0 else ""
        results.append((command, code, err, after))
    return results


def python_agrees(case, path, info_result):
    """[] when memtube.open decides as `memtube info` did, with the same message."""
    _, code, err, _ = info_result
    lines = [line for line in err.splitlines() if line.startswith("memtube info: ")]
    expected = lines[-1][len("memtube info: "):] if code == 2 and lines else None
    try:
        python_reader.open(path)
        got = None
    except python_reader.ResultsError as error:
        got = str(error)
    except Exception as error:  # anything but ResultsError is a defect
        return [f"{case} / python: {type(error).__name__}: {error}"]
    if got == expected:
        return []
    if got is None and expected and "the stored config" in expected:
        return []  # the check only C++ makes (docs/python.md)
    return [f"{case} / python: {got!r}, memtube info: {expected!r}"]


def judge(case, impossible, results, baseline):
    problems, counts = [], {"refused": 0, "unchanged": 0, "read as possible": 0}
    for (command, code, err, out), (_, _, _, base_out) in zip(results, baseline):
        label = f"{case} / {command}"
        lines = [line for line in err.splitlines() if line.strip() and not line.startswith(("Kokkos", "  "))]
        if code is None:
            problems.append(f"{label}: hang")
        elif code < 0:
            problems.append(f"{label}: signal {-code}")
        elif code == 2:
            if len(lines) != 1 or not lines[0].startswith("memtube "):
                problems.append(f"{label}: exit 2 without one clear line: {err.strip()[:300]}")
            counts["refused"] += 1
        elif code == 0:
            if out == base_out:
                counts["unchanged"] += 1
            elif impossible:
                problems.append(f"{label}: exit 0 with a changed output")
            else:
                counts["read as possible"] += 1
        else:
            problems.append(f"{label}: exit {code}: {(lines or [''])[-1][:200]}")
    return problems, counts


def run_cases(job):
    """One worker: its own folder, the base files copied in, its share of the cases."""
    kind, cases, worker = job
    folder = os.path.join(work, f"{kind}_{worker}")
    os.makedirs(folder, exist_ok=True)
    for name in ("base.h5", "c.toml"):
        shutil.copy(os.path.join(work, kind, name), folder)
    baseline = outputs("base.h5", "c.toml", folder)
    problems, totals, read_possible = [], {"refused": 0, "unchanged": 0, "read as possible": 0}, []
    for name, label, value_kind, value in cases:
        shutil.copy(os.path.join(folder, "base.h5"), os.path.join(folder, "damaged.h5"))
        damage(os.path.join(folder, "damaged.h5"), name, value)
        impossible = value_kind == "layout" or not possible(name, value_kind)
        case = f"{kind}: {name} {label}"
        results = outputs("damaged.h5", "c.toml", folder)
        found, counts = judge(case, impossible, results, baseline)
        problems += found + python_agrees(case, os.path.join(folder, "damaged.h5"), results[0])
        for k in totals:
            totals[k] += counts[k]
        if counts["read as possible"]:
            read_possible.append(f"{name} {label}")
    return problems, totals, read_possible


jobs = []
for kind, text in (("plain", BASE), ("staged", STAGED)):
    os.makedirs(kind)
    with open(os.path.join(kind, "c.toml"), "w") as f:
        f.write(text)
    code, _, err = call("run", "c.toml", "--output", "base.h5", "--threads", "1", cwd=kind)
    assert code == 0, err
    # Positive controls: the undamaged file goes through all four commands (a reader that
    # refused everything would pass every damaged case).
    for command, code, err, out in outputs("base.h5", "c.toml", kind):
        assert code == 0 and out, f"{kind} {command}: {err}"
    cases = []
    with h5py.File(os.path.join(kind, "base.h5"), "r") as f:
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) and o.dtype.kind in "fiu" else None)
        for name in names:
            if f[name].size == 0:
                continue
            for label, value_kind, value in mutations(f[name]):
                cases.append((name, label, value_kind, value))
    workers = 2
    jobs += [(kind, cases[w::workers], w) for w in range(workers)]

problems, totals, read_possible = [], {"refused": 0, "unchanged": 0, "read as possible": 0}, []
with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
    for found, counts, possible_cases in pool.map(run_cases, jobs):
        problems += found
        read_possible += possible_cases
        for k in totals:
            totals[k] += counts[k]
# Targeted cases of the independent review (2026-12-22), each impossible: rows off the stored
# config's schedule, a ladder with two replicas in one window, a format 2 file relabelled 1, a
# status with a newline, and damaged snapshot files (read by analyze only).
def swap_ladder_windows(f):
    """From the middle sample on, the two members of ladder 0 exchange their windows."""
    assert not f["staged/exchange_accepts"][()].any(), "the staged base must accept no swap"
    members = f["staged/members"][()][0]
    window = f["staged/window"][()]
    half = window.shape[0] // 2
    window[half:, members] = window[half:, members[::-1]]
    f["staged/window"][...] = window


targeted = {
    "series row off the schedule": ("plain", lambda f: f["series/step"].__setitem__(0, 10)),
    "a sample beyond the checkpoint step": ("plain", lambda f: f["checkpoint"].attrs.__setitem__("step", np.array([100]))
                                              or f.attrs.__setitem__("status", np.bytes_(b"running"))),
    "staged row in equilibration": ("staged", lambda f: f["staged/step"].__setitem__(0, 100)),
    "two replicas of a ladder in one window": ("staged", lambda f: f["staged/window"].__setitem__((3, 1), 0)),
    "format 2 relabelled 1": ("plain", lambda f: f.attrs.__setitem__("format_version", np.array([1]))),
    "format 3 relabelled 2": ("plain", lambda f: f.attrs.__setitem__("format_version", np.array([2]))),
    "status with a newline": ("plain", lambda f: f.attrs.__setitem__("status", np.bytes_(b"bo\ngus"))),
    # Within their ranges, but not the stored config's equilibration (format 3).
    "equilibration_steps moved by one": ("plain", lambda f: f.attrs.__setitem__(
        "equilibration_steps", np.array([int(f.attrs["equilibration_steps"]) + 1]))),
    "first_run_steps doubled": ("plain", lambda f: f.attrs.__setitem__(
        "first_run_steps", np.array([2 * int(f.attrs["first_run_steps"])]))),
    "first_run_steps removed": ("plain", lambda f: f.attrs.__delitem__("first_run_steps")),
    "snapshot hashes removed": ("plain", lambda f: f["snapshots"].__delitem__("content_fnv1a64")),
    # Windows that change between samples while the ladder accepted no swap (the staged base
    # accepts none): each member crosses the boundary, more crossings than accepted swaps.
    "windows swapped without an accepted swap": ("staged", swap_ladder_windows),
    # The checkpoint's ladder state against the sample at the checkpoint step (review 3, F2).
    "replica_of_window permuted": ("staged", lambda f: f["staged/replica_of_window"].__setitem__(
        0, f["staged/replica_of_window"][0][::-1])),
}
for case, (kind, edit) in targeted.items():
    folder = os.path.join(work, f"{kind}_0")
    shutil.copy(os.path.join(folder, "base.h5"), os.path.join(folder, "damaged.h5"))
    with h5py.File(os.path.join(folder, "damaged.h5"), "r+") as f:
        edit(f)
    found, counts = judge(f"{kind}: {case}", True, outputs("damaged.h5", "c.toml", folder),
                          outputs("base.h5", "c.toml", folder))
    # Each targeted case is impossible and visible to memtube's readers: an unchanged output would
    # mean the damage went unseen.
    if counts["refused"] == 0:
        found.append(f"{kind}: {case}: not refused by any command")
    problems += found
os.makedirs("snapshots")
with open("snapshots/c.toml", "w") as f:
    f.write(BASE.replace("snapshot_interval = 0", "snapshot_interval = 50"))
code, _, err = call("run", "c.toml", "--output", "base.h5", "--threads", "1", cwd="snapshots")
assert code == 0, err
snapshot = os.path.join("snapshots", "base.snapshots", "step_000000000150.h5")
tube_args = ["--tube-cut", "0.05", "--tube-min-size", "2"]
code, _, err = call("analyze", "base.h5", "--out", "t0", *tube_args, cwd="snapshots")
assert code == 0, err
snapshot_cases = 0
with h5py.File(snapshot, "r") as f:
    members = [n for n in ("positions", "neighbors", "box_length", "protein_vertex", "mean_curvature",
                           "spontaneous_curvature")]
    shapes = {n: f[n].shape for n in members}
original = open(snapshot, "rb").read()
for name in members:
    for label, value in (("NaN", np.nan), ("-2", -2), ("2^31-1", 2**31 - 1), ("reshaped", "reshape"),
                         ("retyped", "retype")):
        open(snapshot, "wb").write(original)
        with h5py.File(snapshot, "r+") as f:
            data, attrs = f[name][()], dict(f[name].attrs)
            if isinstance(value, str):
                changed = data.reshape(-1) if value == "reshape" else data.astype(
                    np.float32 if data.dtype.kind == "f" else np.int64)
            else:
                changed = data.astype(np.float64 if isinstance(value, float) else data.dtype).copy()
                if not np.isfinite(value) and data.dtype.kind != "f":
                    continue
                changed.reshape(-1)[changed.size // 2] = value
            del f[name]
            f.create_dataset(name, data=changed)
        code, _, err = call("analyze", "base.h5", "--out", "t1", *tube_args, cwd="snapshots")
        lines = [line for line in err.splitlines() if line.strip() and not line.startswith(("Kokkos", "  "))]
        snapshot_cases += 1
        # A curvature or a coordinate of -2 is a possible value (read, or refused by the mesh check).
        if label == "-2" and name in ("mean_curvature", "spontaneous_curvature", "positions") and code in (0, 2):
            continue
        if code != 2 or len(lines) != 1:
            problems.append(f"snapshot {name} {label} / analyze: exit {code}: {err.strip()[:200]}")
open(snapshot, "wb").write(original)
print(f"fuzz.stored_values: {len(targeted)} targeted files, {snapshot_cases} damaged snapshot files through analyze")

cases = sum(len(j[1]) for j in jobs)
print(f"fuzz.stored_values: {cases} damaged files x 4 commands: {totals['refused']} refused (exit 2), "
      f"{totals['unchanged']} unchanged outputs, {totals['read as possible']} possible values read, "
      f"{len(problems)} failures")
print("possible values read (" + str(len(read_possible)) + "): " + ", ".join(sorted(read_possible)))
for line in problems[:80]:
    print("  " + line)
sys.exit(1 if problems else 0)
