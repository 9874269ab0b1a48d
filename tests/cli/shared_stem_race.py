#!/usr/bin/python3
"""Two runs started at the same moment on r.h5 and r.hdf5, which share r.log, r.xdmf and
r.snapshots/ (ctest cli.shared_stem_race): in every trial exactly one runs and the other is refused
with exit 2 and one line naming the results file beside it; the one that runs then stops on SIGTERM
with a checkpoint (exit 3). Without the folder's setup lock and the held-lock check, 12 of 12 trials ran both.

Usage: shared_stem_race.py MEMTUBE WORK_DIR
"""
import os
import shutil
import signal
import subprocess
import sys
import time

CONFIG = """
[membrane]
nx = 8
ny = 8
[run]
steps = 10000000
replicas = 1
seed = 5
[output]
sample_interval = 100
checkpoint_interval = 1000
"""

memtube, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
env = dict(os.environ, OMP_PROC_BIND="false")
failures = []
for trial in range(12):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    with open(os.path.join(work, "c.toml"), "w") as f:
        f.write(CONFIG)
    names = ["r.h5", "r.hdf5"] if trial % 2 == 0 else ["r.hdf5", "r.h5"]
    runs = [subprocess.Popen([memtube, "run", "c.toml", "-o", name, "--threads", "1"], cwd=work,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env) for name in names]
    deadline = time.time() + 60
    while time.time() < deadline and all(r.poll() is None for r in runs):
        time.sleep(0.02)
    time.sleep(0.5)  # a second refusal, if any, comes within the setup time
    refused = [r for r in runs if r.poll() is not None]
    for r in runs:
        if r.poll() is None:
            r.send_signal(signal.SIGTERM)
    outcomes = [(r.wait(timeout=60), r.stderr.read().decode()) for r in runs]
    codes = sorted(code for code, _ in outcomes)
    messages = [text.strip() for code, text in outcomes if code == 2]
    if codes != [2, 3] or len(messages) != 1 or len(messages[0].splitlines()) != 1 or \
            "beside it" not in messages[0]:
        failures.append(f"trial {trial}: exits {codes}, refusals {messages}")
print(f"shared_stem_race: {12 - len(failures)} of 12 trials ran exactly one of r.h5 and r.hdf5")
if failures:
    sys.exit("shared_stem_race: " + "; ".join(failures))
