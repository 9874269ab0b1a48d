#!/usr/bin/python3
"""kill -9 at 20 random moments (ctest cli.kill_resume): each time `memtube run --resume` goes on
from the last checkpoint, and the finished file equals, dataset by dataset and bit for bit, the
file of a run that was never interrupted.

Usage: kill_resume.py MEMTUBE WORK_DIR
"""
import os
import random
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

CONFIG = """
[membrane]
nx = 10
ny = 10
[proteins]
c0 = 0.6
count = [0, 3]
[run]
steps = 20000
replicas = 2
seed = 77
[widom]
interval = 50
insertions = 5
block_samples = 4
[output]
sample_interval = 50
snapshot_interval = 2500
checkpoint_interval = 100
"""

memtube, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
os.chdir(work)
with open("kill.toml", "w") as f:
    f.write(CONFIG)
env = dict(os.environ, OMP_PROC_BIND="false")
base = [memtube, "run", "kill.toml", "--threads", "1"]
subprocess.run(base + ["--output", "whole.h5"], check=True, capture_output=True, env=env)

rng = random.Random(9)
kills, started = 0, time.time()
first = True
while kills < 20:
    args = base + ["--output", "killed.h5"] + ([] if first else ["--resume"])
    p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    time.sleep(rng.uniform(0.15, 0.9))
    if p.poll() is not None:
        err = p.stderr.read().decode()
        if p.returncode != 0:
            sys.exit(f"kill_resume: a resume failed (exit {p.returncode}): {err.strip()[-300:]}")
        break  # the run finished before this kill
    p.send_signal(signal.SIGKILL)
    p.wait()
    if os.path.exists("killed.h5"):
        first = False
    kills += 1
code = subprocess.run(base + ["--output", "killed.h5", "--resume"], capture_output=True, env=env)
if code.returncode != 0:
    sys.exit(f"kill_resume: the final resume failed: {code.stderr.decode()[-300:]}")

differ = []
with h5py.File("whole.h5", "r") as a, h5py.File("killed.h5", "r") as b:
    names = []
    a.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
    for n in names:
        if n not in b:
            differ.append(n + " missing")
            continue
        x, y = a[n][()], b[n][()]
        if n == "snapshots/files":  # names follow the results file's stem
            x, y = x.replace(b"whole.", b"STEM."), y.replace(b"killed.", b"STEM.")
        same = np.array_equal(x, y, equal_nan=True) if isinstance(x, np.ndarray) and x.dtype.kind == "f" else np.array_equal(x, y)
        if not same:
            differ.append(n)
    # The snapshots themselves (written again on resume where the kill lost them).
    for name in a["snapshots/files"][()].decode().split("\n"):
        if not name:
            continue
        with h5py.File(name, "r") as sa, h5py.File(name.replace("whole.", "killed.", 1), "r") as sb:
            inner = []
            sa.visititems(lambda n, o: inner.append(n) if isinstance(o, h5py.Dataset) else None)
            for n in inner:
                if n not in sb or not np.array_equal(sa[n][()], sb[n][()]):
                    differ.append(name + ":" + n)
    for key in ("status", "total_steps", "equilibration_steps"):
        if a.attrs[key] != b.attrs[key]:
            differ.append("attribute " + key)
print(f"kill_resume: {kills} kills in {time.time() - started:.1f} s; {len(names)} datasets compared, "
      f"{len(differ)} differ")
for n in differ[:20]:
    print("  differs: " + n)
sys.exit(1 if differ or kills < 5 else 0)
