#!/usr/bin/env bash
# A reader polling a running, checkpointing and consolidating run (docs/output.md): `memtube info`
# must never call a healthy file damaged. At completion the results file is replaced by the
# consolidated one and the segments are removed; a reader between the two finds a listed segment
# gone and reads the new file instead. 500 polls over repeated short runs, 0 "damaged" allowed.
# Usage: reader_race.sh MEMTUBE
set -uo pipefail
memtube="$(realpath "$1")"
work="$(mktemp -d)"
trap 'cp "$work"/damaged.txt /tmp/race_damaged.txt 2>/dev/null; rm -rf "$work"' EXIT
cd "$work"
export OMP_PROC_BIND=false
printf '[membrane]\nnx = 8\nny = 8\n[run]\nsteps = 800\nreplicas = 2\n[widom]\ninterval = 20\ninsertions = 4\n[insertion]\nmethod = "both"\nwindows = 3\ninterval = 5\n[output]\nsample_interval = 10\ncheckpoint_interval = 100\n' > r.toml
polls=0 damaged=0 runs=0 other=0
deadline=$((SECONDS + 240))
while ((polls < 500 && SECONDS < deadline)); do
  rm -rf r.h5 r.h5.* r.log r.xdmf
  "$memtube" run r.toml -o r.h5 --threads 1 >/dev/null 2>&1 &
  pid=$!
  runs=$((runs + 1))
  while kill -0 "$pid" 2>/dev/null; do
    [[ -f r.h5 ]] || continue
    "$memtube" info r.h5 >/dev/null 2>poll.err
    code=$?
    polls=$((polls + 1))
    if grep -q damaged poll.err; then damaged=$((damaged + 1)); cp poll.err damaged.txt;
    elif ((code != 0)); then other=$((other + 1)); fi
  done
  wait "$pid" || { echo "FAIL - run $runs failed"; exit 1; }
done
echo "reader_race: $polls polls over $runs runs: $damaged called damaged, $other other failures"
[[ -f damaged.txt ]] && cat damaged.txt
((polls >= 500 && damaged == 0)) && echo "1 passed, 0 failed" && exit 0
echo "0 passed, 1 failed"
exit 1
