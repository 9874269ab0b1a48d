#!/usr/bin/python3
"""Damaged results files (ctest fuzz.results_files): every dataset of a real results file deleted
or reshaped, bytes flipped, the file truncated. `memtube info`, `memtube analyze` and
`memtube run --resume` must answer each with exit 2 and one line, or exactly the undamaged result;
never a signal, a hang, another exit code, or exit 0 with a changed output.

Usage: fuzz_results.py MEMTUBE WORK_DIR
"""
import os
import random
import shutil
import subprocess
import sys

import h5py
import numpy as np

CONFIG = """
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
[insertion]
method = "both"
windows = 2
interval = 10
exchange_interval = 10
[output]
sample_interval = 20
snapshot_interval = 100
checkpoint_interval = 100
"""

memtube, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
os.chdir(work)
env = dict(os.environ, OMP_PROC_BIND="false", OMP_NUM_THREADS="1")
with open("fuzz.toml", "w") as f:
    f.write(CONFIG)


def call(*args):
    try:
        p = subprocess.run([memtube, *args], capture_output=True, text=True, timeout=30, env=env)
    except subprocess.TimeoutExpired:
        return None, "", "timeout"
    return p.returncode, p.stdout, p.stderr


def info_of(path):
    """`memtube info` output with the file name taken out (the copies have other names)."""
    code, out, err = call("info", path)
    return code, out.replace(path, "FILE"), err


def tables(folder):
    if not os.path.isdir(folder):
        return {}
    return {n: open(os.path.join(folder, n)).read() for n in sorted(os.listdir(folder)) if n.endswith(".csv")}


code, _, err = call("run", "fuzz.toml", "--output", "base.h5", "--threads", "1")
assert code == 0, err
# A run that stopped exactly at its end: --resume reads everything and completes at once.
with h5py.File("base.h5", "r+") as f:
    f.attrs["status"] = np.bytes_(b"running")
shutil.copy("base.h5", "resumed.h5")
code, _, err = call("run", "fuzz.toml", "--output", "resumed.h5", "--resume", "--threads", "1")
assert code == 0, err
# Positive controls: the undamaged files are read (a reader that refused everything would pass
# every damaged case).
code, base_info, err = info_of("base.h5")
assert code == 0 and "status:" in base_info, err
code, resumed_info, err = info_of("resumed.h5")
assert code == 0 and "status: completed" in resumed_info, err
code, _, err = call("analyze", "base.h5", "--out", "base_tables")
assert code == 0, err
base_tables = tables("base_tables")
assert base_tables and "staged.csv" in base_tables

failures = []
checked = {"exit 2": 0, "unchanged": 0}


def judge(case, code, err, same):
    line = err.strip().splitlines()[-1] if err.strip() else ""
    if code is None:
        failures.append(f"{case}: hang")
    elif code < 0:
        failures.append(f"{case}: signal {-code}")
    elif code == 2:
        lines = [l for l in err.splitlines() if l.strip()]
        if len(lines) != 1 or not lines[0].startswith("memtube "):
            failures.append(f"{case}: exit 2 without one clear line: {err.strip()[:300]}")
        checked["exit 2"] += 1
    elif code == 0:
        if not same():
            failures.append(f"{case}: exit 0 with a changed output")
        checked["unchanged"] += 1
    else:
        failures.append(f"{case}: exit {code}: {line[:200]}")


def probe(case, path, resume):
    code, out, err = info_of(path)
    judge(case + " / info", code, err, lambda: out == base_info)
    shutil.rmtree("tables", ignore_errors=True)
    code, out, err = call("analyze", path, "--out", "tables")
    judge(case + " / analyze", code, err, lambda: tables("tables") == base_tables)
    if resume:
        shutil.copy(path, "resume.h5")
        code, out, err = call("run", "fuzz.toml", "--output", "resume.h5", "--resume", "--threads", "1")
        judge(case + " / resume", code, err, lambda: info_of("resume.h5")[1] == resumed_info)


datasets = []
with h5py.File("base.h5", "r") as f:
    f.visititems(lambda name, obj: datasets.append(name) if isinstance(obj, h5py.Dataset) else None)
rng = random.Random(2026)
resume_sample = set(rng.sample(datasets, min(len(datasets), 24)))
for name in datasets:
    for mutation in ("delete", "reshape"):
        shutil.copy("base.h5", "damaged.h5")
        with h5py.File("damaged.h5", "r+") as f:
            data = f[name][()]
            attrs = dict(f[name].attrs)
            del f[name]
            if mutation == "reshape":
                flat = np.ravel(np.asarray(data))
                changed = flat[:-1] if flat.size > 1 else np.concatenate([flat, flat])
                if changed.dtype.kind in "SO":
                    continue
                f.create_dataset(name, data=changed)
                for k, v in attrs.items():
                    f[name].attrs[k] = v
        probe(f"{mutation} {name}", "damaged.h5", name in resume_sample)

size = os.path.getsize("base.h5")
raw = open("base.h5", "rb").read()
for k in range(40):
    damaged = bytearray(raw)
    position = rng.randrange(size)
    damaged[position] ^= 1 << rng.randrange(8)
    open("damaged.h5", "wb").write(damaged)
    probe(f"flip byte {position}", "damaged.h5", k % 4 == 0)
for fraction in (0.02, 0.3, 0.6, 0.9, 0.999):
    open("damaged.h5", "wb").write(raw[: int(size * fraction)])
    probe(f"truncate to {fraction:.0%}", "damaged.h5", True)

# A running file with history segments (a run killed with SIGKILL after a few checkpoints): each
# segment deleted, truncated, flipped or with a dataset deleted or reshaped, and the segment list
# of the results file changed. info and analyze must refuse with exit 2 or give the undamaged
# output.
import signal
import time

with open("long.toml", "w") as f:
    f.write(CONFIG.replace("steps = 200", "steps = 10000000\nequilibration_fraction = 0.00001")
            .replace("checkpoint_interval = 100", "checkpoint_interval = 60"))


def run_and_kill(config, output):
    """Runs `config` into `output` and kills it with SIGKILL once five segments exist."""
    runner = subprocess.Popen([memtube, "run", config, "--output", output, "--threads", "1"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    folder, deadline = output + ".history", time.time() + 60
    while time.time() < deadline and not (os.path.isdir(folder) and len(os.listdir(folder)) >= 5):
        time.sleep(0.05)
    runner.send_signal(signal.SIGKILL)
    runner.wait()


run_and_kill("long.toml", "killed.h5")
with h5py.File("killed.h5", "r") as f:
    listed = f["history/files"][()].decode().split()
assert len(listed) >= 3, listed
code, killed_info, err = info_of("killed.h5")
assert code == 0, err
code, _, err = call("analyze", "killed.h5", "--out", "killed_tables")
assert code == 0, err
killed_tables = tables("killed_tables")
assert killed_tables and "staged.csv" in killed_tables


def probe_segmented(case):
    code, out, err = info_of("damaged.h5")
    judge(case + " / info", code, err, lambda: out == killed_info)
    shutil.rmtree("tables", ignore_errors=True)
    code, out, err = call("analyze", "damaged.h5", "--out", "tables")
    judge(case + " / analyze", code, err, lambda: tables("tables") == killed_tables)


def damaged_copy():
    """damaged.h5 with a copy of killed.h5's history folder; the paths of its listed segments."""
    shutil.rmtree("damaged.h5.history", ignore_errors=True)
    shutil.copytree("killed.h5.history", "damaged.h5.history")
    shutil.copy("killed.h5", "damaged.h5")
    return [os.path.join("damaged.h5.history", n) for n in listed]


segment_cases = 0
for k, name in enumerate(damaged_copy()):
    for mutation in ("delete", "truncate", "flip"):
        damaged_copy()
        if mutation == "delete":
            os.remove(name)
        elif mutation == "truncate":
            data = open(name, "rb").read()
            open(name, "wb").write(data[: len(data) // 2])
        else:
            data = bytearray(open(name, "rb").read())
            for _ in range(4):
                position = rng.randrange(len(data))
                data[position] ^= 1 << rng.randrange(8)
            open(name, "wb").write(data)
        probe_segmented(f"segment {k} {mutation}")
        segment_cases += 1
    members = []
    damaged_copy()
    with h5py.File(name, "r") as f:
        f.visititems(lambda n, obj: members.append(n) if isinstance(obj, h5py.Dataset) else None)
    for member in members:
        segment = damaged_copy()[k]
        with h5py.File(segment, "r+") as f:
            data = np.ravel(f[member][()])
            del f[member]
            f.create_dataset(member, data=data[:-1] if data.size > 1 else np.concatenate([data, data]))
        probe_segmented(f"segment {k} reshape {member}")
        segment_cases += 1
# A segment of another run (same layout, another seed) in place of one of this run's.
with open("other.toml", "w") as f:
    f.write(open("long.toml").read().replace("seed = 5", "seed = 6"))
run_and_kill("other.toml", "other.h5")
for name in sorted(os.listdir("other.h5.history")):
    for k, mine in enumerate(damaged_copy()):
        if os.path.basename(mine).split("_")[1:3] == name.split("_")[1:3]:
            shutil.copy(os.path.join("other.h5.history", name), mine)
            probe_segmented(f"segment {k} from another run")
            segment_cases += 1
for change in ("drop first", "swap", "duplicate", "rows", "no history"):
    damaged_copy()
    with h5py.File("damaged.h5", "r+") as f:
        names = f["history/files"][()].decode().split()
        rows = f["history/series_rows"][()]
        if change == "drop first":
            names, rows = names[1:], rows[1:]
        elif change == "swap":
            names[0], names[1] = names[1], names[0]
            rows[0], rows[1] = rows[1], rows[0]
        elif change == "duplicate":
            names[1], rows[1] = names[0], rows[0]
        elif change == "rows":
            rows[0] += 1
        if change == "no history":
            del f["history"]
        else:
            for key, value in (("files", np.bytes_("\n".join(names).encode())), ("series_rows", rows)):
                del f["history/" + key]
                f["history/" + key] = value
        if change == "drop first":
            staged = f["history/staged_rows"][()][1:]
            del f["history/staged_rows"]
            f["history/staged_rows"] = staged
    probe_segmented(f"history list {change}")
    segment_cases += 1
print(f"fuzz: {segment_cases} damaged history segments or segment lists")

print(f"fuzz: {len(datasets)} datasets, {checked['exit 2']} refusals (exit 2), "
      f"{checked['unchanged']} unchanged results, {len(failures)} failures")
for line in failures[:60]:
    print("  " + line)
sys.exit(1 if failures else 0)
