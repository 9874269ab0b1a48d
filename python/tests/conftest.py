"""Shared by the Python tests: a small staged run of memtube itself, analysed (session scope)."""
import os
import subprocess

import pytest

MEMTUBE = os.environ.get("MEMTUBE", "")
ENV = dict(os.environ, OMP_PROC_BIND="false", OMP_NUM_THREADS="1")

STAGED_CONFIG = """
[membrane]
nx = 8
ny = 8
[proteins]
c0 = 0.5
count = [0, 2]
[run]
steps = 400
replicas = 2
seed = 11
[widom]
interval = 20
insertions = 4
block_samples = 2
[insertion]
method = "both"
windows = 3
interval = 5
exchange_interval = 10
[output]
sample_interval = 20
snapshot_interval = 200
checkpoint_interval = 100
"""


def run(*args, cwd, timeout=120):
    return subprocess.run([MEMTUBE, *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, env=ENV)


@pytest.fixture(scope="session")
def work(tmp_path_factory):
    if not MEMTUBE or not os.access(MEMTUBE, os.X_OK):
        pytest.fail("set MEMTUBE to the memtube executable")
    folder = tmp_path_factory.mktemp("reader")
    (folder / "staged.toml").write_text(STAGED_CONFIG)
    done = run("run", "staged.toml", "-o", "staged.h5", "--threads", "1", cwd=folder)
    assert done.returncode == 0, done.stderr
    tables = run("analyze", "staged.h5", "--out", "tables", cwd=folder)
    assert tables.returncode == 0, tables.stderr
    return folder


