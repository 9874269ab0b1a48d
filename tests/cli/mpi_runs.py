#!/usr/bin/python3
"""`memtube run` under mpirun (ctest mpi.runs, docs/mpi.md), on 2 ranks oversubscribed on this machine:
 1. the same config on 1 process and on 2 ranks gives identical results datasets and snapshots
    (three window ladders of one sweep point, so the ranks split the point and its pilot);
 2. 2 ranks, kill -9 of rank 0 (the writer) or of rank 1 after a checkpoint, resumed on 1
    process: identical to 1;
 3. 1 process killed the same way, resumed on 2 ranks: identical;
 4. SIGTERM and SIGUSR1 to mpirun: one checkpoint with status interrupted, resumed on 2 ranks:
    identical;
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

# At constant frame tension: box moves, their tuner and the checkpointed boxes go through the
# ranks' split and merge like every other state (CACHE_CONFIG below keeps a fixed box).
CONFIG = """
[membrane]
nx = 10
ny = 10
frame_tension = 0.5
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

# Two points of one replica each, one per rank: 10 and 170 fields on 40 x 40 with a cutoff.
CACHE_CONFIG = """
[membrane]
nx = 40
ny = 40
[proteins]
c0 = 0.5
count = [10, 170]
cutoff = "auto"
[run]
steps = 200
replicas = 1
seed = 8
[output]
file = "r.h5"
sample_interval = 50
checkpoint_interval = 100
"""

memtube, mpiexec, work = os.path.abspath(sys.argv[1]), sys.argv[2], os.path.abspath(sys.argv[3])
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
with open(os.path.join(work, "mpi.toml"), "w") as f:
    f.write(CONFIG)
env = dict(os.environ, OMP_PROC_BIND="false", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1")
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


def memtube_processes(session):
    """Pids of the memtube processes of a session, in pid order (from /proc: no procps needed)."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                argv0 = f.read().split(b"\0")[0].decode(errors="replace")
        except OSError:
            continue
        # After the command name: state, ppid, pgrp, session.
        if fields[0] != "Z" and int(fields[3]) == session and argv0 == memtube:
            pids.append(int(entry))
    return sorted(pids)


def checkpoint_step(path):
    try:
        with h5py.File(path, "r") as f:
            return int(f["checkpoint"].attrs["step"])
    except (OSError, KeyError):
        return -1


def kill_after_checkpoint(name, ranks, victim=-1, at_least=300):
    """Starts a fresh run and kill -9s one of its memtube processes (`victim`: index in pid order,
    0 is rank 0, the writer) once a checkpoint at or past `at_least` is on disk (mpirun then ends
    the other rank)."""
    p = subprocess.Popen(command(ranks), cwd=folder(name), stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL, env=env, start_new_session=True)
    start = time.time()
    while checkpoint_step(os.path.join(work, name, "r.h5")) < at_least:
        if p.poll() is not None or time.time() - start > 120:
            sys.exit(f"mpi_runs: {name}: the run ended before it could be killed")
        time.sleep(0.05)
    ranks_found = memtube_processes(p.pid)
    os.kill(ranks_found[victim], signal.SIGKILL)
    p.wait()
    # mpirun may return before the other rank is gone (it has a second to exit after SIGTERM); its
    # lock on the output lasts as long as it does.
    while memtube_processes(p.pid):
        if time.time() - start > 180:
            sys.exit(f"mpi_runs: {name}: a rank outlived mpirun")
        time.sleep(0.05)
    step = checkpoint_step(os.path.join(work, name, "r.h5"))
    if step <= 0 or step >= 1600:
        failures.append(f"{name}: killed at checkpoint step {step}")


def compare(name, reference="one"):
    """Every dataset of name/r.h5 and of its snapshots against reference/."""
    differ, count = [], 0
    with h5py.File(os.path.join(work, reference, "r.h5"), "r") as a, h5py.File(os.path.join(work, name, "r.h5"), "r") as b:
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
            with h5py.File(os.path.join(work, reference, snap), "r") as sa, h5py.File(os.path.join(work, name, snap), "r") as sb:
                inner = []
                sa.visititems(lambda n, o: inner.append(n) if isinstance(o, h5py.Dataset) else None)
                count += len(inner)
                differ += [snap + ":" + n for n in inner if n not in sb or not np.array_equal(sa[n][()], sb[n][()])]
    print(f"mpi_runs: {name}: {count} datasets compared with {reference}, {len(differ)} differ")
    failures.extend(f"{name}: {n}" for n in differ[:10])


started = time.time()
run("one", 1)
run("two", 2)
compare("two")
# The two ranks shared the work: the file says it was written by 2 ranks, the single run by 1.
for name, ranks in (("one", 1), ("two", 2)):
    with h5py.File(os.path.join(work, name, "r.h5"), "r") as f:
        written_by = int(f.attrs["mpi_ranks"])
    if written_by != ranks:
        failures.append(f"{name}: mpi_ranks {written_by}, expected {ranks} (the ranks did not share the run)")

for name, victim in (("kill_rank0_resume_one", 0), ("kill_rank1_resume_one", 1)):
    kill_after_checkpoint(name, 2, victim)
    run(name, 1, "--resume")
    compare(name)

kill_after_checkpoint("kill_one_resume_two", 1)
run("kill_one_resume_two", 2, "--resume")
compare("kill_one_resume_two")

# SIGTERM (mpirun passes it on and kills the ranks 1 s later) and SIGUSR1 (passed on, no kill) to
# the launcher: every rank stops at one agreed step; rank 0 writes one checkpoint, interrupted.
for name, sig in (("term", signal.SIGTERM), ("usr1", signal.SIGUSR1)):
    p = subprocess.Popen(command(2), cwd=folder(name), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    while checkpoint_step(os.path.join(work, name, "r.h5")) < 200:
        if p.poll() is not None:
            sys.exit(f"mpi_runs: {name}: the run ended before the signal")
        time.sleep(0.05)
    p.send_signal(sig)
    p.wait()
    with h5py.File(os.path.join(work, name, "r.h5"), "r") as f:
        status, step = f.attrs["status"], int(f["checkpoint"].attrs["step"])
    status = status.decode() if isinstance(status, bytes) else status
    print(f"mpi_runs: {signal.Signals(sig).name} to mpirun: status {status} at step {step}, mpirun exit {p.returncode}")
    if status != "interrupted" or not 200 <= step < 1600 or (sig == signal.SIGUSR1 and p.returncode != 3):
        failures.append(f"{name}: status {status} at step {step}, exit {p.returncode}")
    run(name, 2, "--resume")
    compare(name)

# Field caches: the whole run has 170 fields on 40 x 40 (no per-field cache), rank 0's share only
# 10 (small enough for one): the run's largest count decides on every rank, so the sums agree.
with open(os.path.join(work, "cache.toml"), "w") as f:
    f.write(CACHE_CONFIG)
for name, ranks in (("cache_one", 1), ("cache_two", 2)):
    p = subprocess.run(command(ranks, config="../cache.toml"), cwd=folder(name), capture_output=True, env=env)
    if p.returncode != 0:
        sys.exit(f"mpi_runs: {name}: exit {p.returncode}: {p.stderr.decode()[-400:]}")
compare("cache_two", "cache_one")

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
