#!/usr/bin/python3
"""Signals in the first milliseconds (ctest cli.early_signals): SIGINT, SIGTERM or SIGUSR1 sent to
`memtube run` at any moment from its exec on is held until memtube's handler is installed, and the
run stops at its first step boundary with a checkpoint (exit 3, status "interrupted"), never killed
by the signal's default action. Delays count from the launcher's first instruction, which blocks
the signals (seen in /proc/PID/status); before it, between the kernel's exec and that instruction
(0-0.3 ms on this VM), no program can hold a signal.

The `memtube` launcher (host/cli/launcher.c) is what makes this hold in the first 1-5 ms, while the
dynamic loader maps memtube_program's libraries. For comparison the same signals are sent to
memtube_program started directly, which the loader leaves open to them; that count is printed,
not asserted (it depends on how busy the machine is).

Usage: early_signals.py MEMTUBE WORK_DIR
"""
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py

CONFIG = """
[membrane]
nx = 8
ny = 8
[run]
steps = 100000
replicas = 1
seed = 5
[output]
sample_interval = 100
checkpoint_interval = 1000
"""

DELAYS_MS = [0, 0.05, 0.1, 0.2, 0.5, 1, 2, 3, 5, 10, 20, 40]
SIGNALS = [signal.SIGINT, signal.SIGTERM, signal.SIGUSR1]

memtube, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
program = os.path.join(os.path.dirname(memtube), "memtube_program")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
os.chdir(work)
with open("c.toml", "w") as f:
    f.write(CONFIG)
env = dict(os.environ, OMP_PROC_BIND="false")


def status_of(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            return dict(line.split(":\t", 1) for line in f.read().splitlines() if ":\t" in line)
    except OSError:
        return None


def wait_for_start(pid, executable, blocked):
    """Waits until the child has exec'd `executable` (Popen returns before the exec), and with
    blocked=True until its first instruction ran (the stop signals are blocked)."""
    while True:
        status = status_of(pid)
        if status is None:
            return
        # "memtube" (the launcher) or "memtube_program", whichever is running when looked at.
        if status["Name"].startswith("memtube") and (not blocked or int(status["SigBlk"], 16) != 0):
            return


def signal_at(executable, output, number, delay_ms, blocked):
    """Starts a run, sends `number` delay_ms after its start, returns (exit status, stderr)."""
    p = subprocess.Popen([executable, "run", "c.toml", "-o", output, "--threads", "1"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    wait_for_start(p.pid, executable, blocked)
    deadline = time.perf_counter() + delay_ms / 1000.0
    while time.perf_counter() < deadline:
        pass
    os.kill(p.pid, number)
    try:
        _, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        p.kill()
        sys.exit(f"early_signals: {executable} with {number.name} at {delay_ms} ms did not stop in 120 s")
    return p.returncode, err.decode()


failures, trials = [], 0
for repeat in range(2):
    for number in SIGNALS:
        for delay in DELAYS_MS:
            trials += 1
            output = f"r{trials}.h5"
            code, err = signal_at(memtube, output, number, delay, True)
            where = f"{number.name} at {delay} ms"
            if code != 3:
                failures.append(f"{where}: exit {code} (expected 3) {err.strip()[-200:]}")
                continue
            with h5py.File(output, "r") as f:
                status = f.attrs["status"]
                status = status.decode() if isinstance(status, bytes) else str(status)
            if status != "interrupted":
                failures.append(f"{where}: status {status!r} (expected 'interrupted')")

killed_directly = 0
for number in SIGNALS:
    for delay in DELAYS_MS[:8]:
        code, _ = signal_at(program, f"direct_{number.name}_{delay}.h5", number, delay, False)
        killed_directly += code == -number
print(f"early_signals: through the launcher {trials - len(failures)} of {trials} runs stopped with a "
      f"checkpoint; memtube_program started directly was killed {killed_directly} of "
      f"{len(SIGNALS) * 8} times within 3 ms")
if failures:
    sys.exit("early_signals: " + "; ".join(failures[:10]))
