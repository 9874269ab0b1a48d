#!/usr/bin/python3
"""`memtube run` under mpirun (ctest mpi.runs, docs/mpi.md), on 2 ranks oversubscribed on this machine:
 1. the same config on 1 process and on 2 ranks gives identical results datasets and snapshots
    (three window ladders of one sweep point, so the ranks split the point and its pilot);
 2. 2 ranks, kill -9 of one rank after a checkpoint, resumed on 1 process: identical to 1;
 3. 1 process killed the same way, resumed on 2 ranks: identical;
 4. SIGTERM to mpirun: one checkpoint with status interrupted, resumed on 2 ranks: identical;
 5. a config error on 2 ranks: one message, exit 2, no results file.

Usage: mpi_runs.py MEMTUBE MPIEXEC WORK_DIR
"""
import os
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
c0 = 0.5
count = [2]
[run]
steps = 1600
equilibration_fraction = 0.25
replicas = 3
seed = 31
[widom]
interval = 20
insertions = 5
[insertion]
method = "both"
windows = 3
pilot_steps = 200
interval = 10
exchange_interval = 10
teleports = 2
[output]
file = "r.h5"
sample_interval = 50
snapshot_interval = 400
checkpoint_interval = 100
"""

memtube, mpiexec, work = os.path.abspath(sys.argv[1]), sys.argv[2], os.path.abspath(sys.argv[3])
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
with open(os.path.join(work, "mpi.toml"), "w") as f:
    f.write(CONFIG)
env = dict(os.environ, OMP_PROC_BIND="false", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1", OMPI_MCA_odls_base_sigkill_timeout="60")
failures = []


def command(ranks, *extra, config="../mpi.toml"):
    run = [memtube, "run", config, "--threads", "1", *extra]
    return ([mpiexec, "-n", str(ranks), "-x", "OMP_PROC_BIND"] + run) if ranks > 1 else run


def folder(name):
    path = os.path.join(work, name)
    os.makedirs(path, exist_ok=True)
    return path


def run(name, ranks, *extra):
    p = subprocess.run(command(ranks, *extra), cwd=folder(name), capture_output=True, env=env)
    if p.returncode != 0:
        sys.exit(f"mpi_runs: {name}: exit {p.returncode}: {p.stderr.decode()[-400:]}")


def checkpoint_step(path):
    try:
        with h5py.File(path, "r") as f:
            return int(f["checkpoint"].attrs["step"])
    except (OSError, KeyError):
        return -1


def kill_after_checkpoint(name, ranks, at_least=300):
    """Starts a fresh run and kill -9s one of its memtube processes once a checkpoint at or past
    `at_least` is on disk (mpirun then ends the other rank)."""
    p = subprocess.Popen(command(ranks), cwd=folder(name), stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL, env=env, start_new_session=True)
    start = time.time()
    while checkpoint_step(os.path.join(work, name, "r.h5")) < at_least:
        if p.poll() is not None or time.time() - start > 120:
            sys.exit(f"mpi_runs: {name}: the run ended before it could be killed")
        time.sleep(0.05)
    ranks_found = subprocess.run(["pgrep", "-f", "-s", str(p.pid), memtube], capture_output=True).stdout.split()
    os.kill(int(ranks_found[-1]), signal.SIGKILL)
    p.wait()
    step = checkpoint_step(os.path.join(work, name, "r.h5"))
    if step <= 0 or step >= 1600:
        failures.append(f"{name}: killed at checkpoint step {step}")


def compare(name):
    """Every dataset of name/r.h5 and of its snapshots against one/."""
    differ, count = [], 0
    with h5py.File(os.path.join(work, "one", "r.h5"), "r") as a, h5py.File(os.path.join(work, name, "r.h5"), "r") as b:
        names = []
        a.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        for n in names:
            x, y = a[n][()], b[n][()] if n in b else None
            same = y is not None and (np.array_equal(x.view(np.uint8), y.view(np.uint8)) if isinstance(x, np.ndarray)
                                      and x.dtype.kind == "f" and x.shape == y.shape else np.array_equal(x, y))
            if not same:
                differ.append(n)
        count += len(names)
        for key in ("status", "total_steps", "message"):
            if a.attrs[key] != b.attrs[key]:
                differ.append("attribute " + key)
        for snap in a["snapshots/files"][()].decode().split("\n"):
            if not snap:
                continue
            with h5py.File(os.path.join(work, "one", snap), "r") as sa, h5py.File(os.path.join(work, name, snap), "r") as sb:
                inner = []
                sa.visititems(lambda n, o: inner.append(n) if isinstance(o, h5py.Dataset) else None)
                count += len(inner)
                differ += [snap + ":" + n for n in inner if n not in sb or not np.array_equal(sa[n][()], sb[n][()])]
    print(f"mpi_runs: {name}: {count} datasets compared with one process, {len(differ)} differ")
    failures.extend(f"{name}: {n}" for n in differ[:10])


started = time.time()
run("one", 1)
run("two", 2)
compare("two")

kill_after_checkpoint("kill_two_resume_one", 2)
run("kill_two_resume_one", 1, "--resume")
compare("kill_two_resume_one")

kill_after_checkpoint("kill_one_resume_two", 1)
run("kill_one_resume_two", 2, "--resume")
compare("kill_one_resume_two")

# SIGTERM to the launcher: mpirun passes it to every rank, which stop at one agreed step.
p = subprocess.Popen(command(2), cwd=folder("term"), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
while checkpoint_step(os.path.join(work, "term", "r.h5")) < 200:
    time.sleep(0.05)
p.send_signal(signal.SIGTERM)
p.wait()
with h5py.File(os.path.join(work, "term", "r.h5"), "r") as f:
    status, step = f.attrs["status"].decode() if isinstance(f.attrs["status"], bytes) else f.attrs["status"], \
        int(f["checkpoint"].attrs["step"])
print(f"mpi_runs: SIGTERM to mpirun: status {status} at step {step}")
if status != "interrupted" or not 200 <= step < 1600:
    failures.append(f"term: status {status} at step {step}")
run("term", 2, "--resume")
compare("term")

# A config error: one line from rank 0, exit 2 on every rank, nothing written.
bad = os.path.join(work, "bad", "bad.toml")
os.makedirs(os.path.dirname(bad), exist_ok=True)
with open(bad, "w") as f:
    f.write(CONFIG.replace("replicas = 3", "replicas = 3\nreplica = 4"))
p = subprocess.run(command(2, config="bad.toml"), cwd=folder("bad"), capture_output=True, env=env)
lines = [l for l in p.stderr.decode().splitlines() if l.startswith("memtube")]
print(f"mpi_runs: config error on 2 ranks: exit {p.returncode}, {len(lines)} line(s): {lines[:2]}")
if p.returncode != 2 or len(lines) != 1 or os.path.exists(os.path.join(work, "bad", "r.h5")):
    failures.append(f"bad config: exit {p.returncode}, lines {lines}, file {os.listdir(os.path.join(work, 'bad'))}")

print(f"mpi_runs: {time.time() - started:.1f} s")
for f in failures:
    print("  FAILED: " + f)
sys.exit(1 if failures else 0)
