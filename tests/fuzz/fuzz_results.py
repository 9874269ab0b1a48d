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
base_info = info_of("base.h5")[1]
resumed_info = info_of("resumed.h5")[1]
call("analyze", "base.h5", "--out", "base_tables")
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

print(f"fuzz: {len(datasets)} datasets, {checked['exit 2']} refusals (exit 2), "
      f"{checked['unchanged']} unchanged results, {len(failures)} failures")
for line in failures[:60]:
    print("  " + line)
sys.exit(1 if failures else 0)
