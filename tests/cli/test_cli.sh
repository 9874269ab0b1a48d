#!/usr/bin/env bash
# Command-line behaviour of memtube (docs/cli.md): version, exit codes and messages on bad input,
# SIGINT/SIGTERM checkpoints, kill -9 safety of the results file, resume.
# Usage: test_cli.sh MEMTUBE_EXECUTABLE SOURCE_DIR
set -uo pipefail
memtube="$(realpath "$1")"
source_dir="$(realpath "$2")"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
failures=0
check() {  # check DESCRIPTION COMMAND...: the command must succeed
  local what="$1"; shift
  if "$@"; then echo "ok   - $what"; else echo "FAIL - $what"; failures=$((failures + 1)); fi
}
expect_exit() {  # expect_exit CODE LOGFILE COMMAND...
  local code="$1" log="$2"; shift 2
  "$@" >"$log" 2>&1
  local got=$?
  [[ $got -eq $code ]] || { echo "  exit $got, expected $code: $(tail -3 "$log")"; return 1; }
}

check "--version prints the version" bash -c "'$memtube' --version | grep -q '^memtube [0-9]'"

printf '[membrane]\nkappa = -1\n' > bad.toml
check "bad value: exit 2" expect_exit 2 bad.log "$memtube" run bad.toml
check "bad value: message names key, value and range" \
  grep -q "membrane.kappa = -1: allowed range (0, 1e6\] kT" bad.log
printf '[run]\nstep = 10\n' > typo.toml
check "unknown key: exit 2" expect_exit 2 typo.log "$memtube" run typo.toml
check "unknown key: named" grep -q "unknown key run.step" typo.log
printf '[insertion]\nmethod = "staged"\nlambdas = [0, 0.6, 0.3, 1]\n' > ladder.toml
check "bad [insertion] key: exit 2" expect_exit 2 ladder.log "$memtube" run ladder.toml
check "bad [insertion] key: named" grep -q "insertion.lambdas\[2\]" ladder.log
check "missing config: exit 2" expect_exit 2 missing.log "$memtube" run nothing.toml
printf '[run]\nsteps = 10\n' > tiny.toml
check "output into a missing folder: exit 2" expect_exit 2 nofolder.log "$memtube" run tiny.toml --output /nonexistent/r.h5
check "output into a missing folder: explained" grep -q "does not exist" nofolder.log
check "info on a non-results file: exit 2" expect_exit 2 info_bad.log "$memtube" info bad.toml
[[ ! -e memtube_results.h5 ]]; check "nothing is written before validation passes" test $? -eq 0

cat > long.toml <<'TOML'
[membrane]
nx = 12
ny = 12
[proteins]
count = 2
[run]
steps = 400000
replicas = 1
[output]
file = "long.h5"
checkpoint_interval = 500
TOML
"$memtube" run long.toml --threads 1 >long.log 2>&1 &
pid=$!
sleep 3
kill -INT $pid
wait $pid
code=$?
check "SIGINT: exit 3 after a checkpoint" test $code -eq 3
check "SIGINT: status interrupted" bash -c "'$memtube' info long.h5 | grep -q 'status: interrupted'"
step1=$("$memtube" info long.h5 | sed -n 's/.*progress: step \([0-9]*\) of.*/\1/p')
check "SIGINT: progress recorded (step $step1)" test "${step1:-0}" -gt 0

"$memtube" run long.toml --resume --threads 1 >resume.log 2>&1 &
pid=$!
sleep 3
kill -KILL $pid
wait $pid 2>/dev/null
check "kill -9: the results file is still readable" bash -c "'$memtube' info long.h5 > after_kill.txt"
step2=$(sed -n 's/.*progress: step \([0-9]*\) of.*/\1/p' after_kill.txt)
check "kill -9: checkpoints after the resume were kept (step $step2 > $step1)" test "${step2:-0}" -gt "${step1:-0}"
check "kill -9: no temporary file is mistaken for results" bash -c "'$memtube' info long.h5 | grep -q 'status: running'"

"$memtube" run long.toml --resume --threads 1 >resume2.log 2>&1 &
pid=$!
sleep 2
kill -TERM $pid
wait $pid
check "SIGTERM after resume: exit 3" test $? -eq 3
check "resume log says where it resumed" grep -q "resuming long.h5 at step $step2" resume2.log

printf '[membrane]\nnx = 12\nny = 12\n[run]\nsteps = 400001\nreplicas = 1\n[output]\nfile = "long.h5"\n' > other.toml
check "resume with another config: exit 2" expect_exit 2 other.log "$memtube" run other.toml --resume
check "resume with another config: explained" grep -q "config differs" other.log

cat > short.toml <<'TOML'
[membrane]
nx = 12
ny = 12
[proteins]
count = [0, 3]
[run]
steps = 400
replicas = 2
[output]
file = "short.h5"
sample_interval = 20
snapshot_interval = 100
TOML
check "short run completes" expect_exit 0 short.run.log "$memtube" run short.toml
check "text log: a header and one line per sample (20)" bash -c "[[ \$(grep -vc '^#' short.log) -eq 20 && \$(head -1 short.log | cut -c1) == '#' ]]"
check "progress: a line per 10 % on a file" bash -c "[[ \$(grep -c '^step ' short.run.log) -eq 10 ]]"
check "info: pooled mu_ex with its ESS per point" bash -c "[[ \$('$memtube' info short.h5 | grep -c '(ESS ') -eq 2 ]]"
check "info: detected equilibration next to the fixed one" bash -c "'$memtube' info short.h5 | grep -q 'equilibrated from step'"
check "info: a 400-step Widom estimate is flagged unconverged" bash -c "'$memtube' info short.h5 | grep -q 'UNCONVERGED'"
check "analyze: exit 0" expect_exit 0 analyze.log "$memtube" analyze short.h5 --out tables
for t in mu_ex observables transition micelle spectrum tension tubes curvature_hist curvature_modes; do
  check "analyze wrote $t.csv with rows" bash -c "[[ \$(wc -l < tables/$t.csv) -ge 2 ]]"
done
check "analyze on a missing file: exit 2" expect_exit 2 analyze_bad.log "$memtube" analyze none.h5

# A full disk (a 300 kB tmpfs, where the machine lets us mount one): exit 1 with "No space left
# on device", no signal, no stale .tmp left to keep the disk full.
mkdir -p small_disk
if mount -t tmpfs -o size=300k tmpfs small_disk 2>/dev/null; then
  printf '[membrane]\nnx = 20\nny = 20\n[run]\nsteps = 400\nreplicas = 4\n[output]\nsample_interval = 10\ncheckpoint_interval = 100\n' > full.toml
  check "full disk: exit 1" expect_exit 1 full.log "$memtube" run full.toml --output small_disk/r.h5 --threads 1
  check "full disk: says so" grep -q "No space left on device" full.log
  check "full disk: no stale .tmp" test ! -e small_disk/r.h5.tmp
  umount small_disk
  check "full disk: analyze exits 1 with one line, writes no empty table" \
    bash -c "mount -t tmpfs -o size=8k tmpfs small_disk; \
             '$memtube' analyze short.h5 --out small_disk/t >fa.out 2>fa.log; code=\$?; \
             umount small_disk; [[ \$code -eq 1 && \$(wc -l < fa.log) -eq 1 ]] && grep -q 'No space left' fa.log && ! grep -q wrote fa.out"
elif [[ $(id -u) -eq 0 ]]; then
  check "full disk: root could mount a tmpfs to test it" false
else
  echo "  (full-disk check skipped: no tmpfs mount without root)"
fi

# A file-size limit (ulimit -f) fails the write like a full disk: exit 1 and one line, never SIGXFSZ.
check "ulimit -f: run exits 1 (not SIGXFSZ), one line" \
  bash -c "ulimit -f 20; '$memtube' run tiny.toml --output limited.h5 --threads 1 >/dev/null 2>lim.log; [[ \$? -eq 1 ]] && grep -q 'File too large' lim.log && [[ \$(grep -c 'failed:' lim.log) -eq 1 ]]"
check "ulimit -f: analyze exits 1, one line, no 'wrote'" \
  bash -c "ulimit -f 1; '$memtube' analyze short.h5 --out limited_tables >la.out 2>la.log; [[ \$? -eq 1 && \$(wc -l < la.log) -eq 1 ]] && ! grep -q wrote la.out"

# Files a run does not own are never deleted, overwritten or written through (docs/cli.md).
mkdir -p own && cp tiny.toml own/c.toml
( cd own
  mkdir out.snapshots && echo notes > out.snapshots/n.txt && cp c.toml out.snapshots/
  expect_exit 2 a.log "$memtube" run out.snapshots/c.toml -o out.h5 && grep -q "not a memtube snapshot" a.log \
    && [[ $(cat out.snapshots/n.txt) == notes && -f out.snapshots/c.toml && ! -e out.h5 ]] ) \
  && echo "ok   - a snapshot folder holding other files: exit 2, nothing deleted" \
  || { echo "FAIL - a snapshot folder holding other files"; failures=$((failures + 1)); }
for sidecar in log xdmf; do
  ( cd own && rm -rf out.* && cp c.toml out.$sidecar && cp c.toml keep.toml
    expect_exit 2 b.log "$memtube" run out.$sidecar -o out.h5 && cmp -s out.$sidecar keep.toml ) \
    && echo "ok   - a config named like the run's .$sidecar: exit 2, config kept" \
    || { echo "FAIL - a config named like the run's .$sidecar"; failures=$((failures + 1)); }
done
for sidecar in tmp lock; do
  ( cd own && rm -rf out.* && echo precious > v.txt && ln -s v.txt out.h5.$sidecar
    expect_exit 2 c.log "$memtube" run c.toml -o out.h5 && grep -q "symbolic link" c.log && [[ $(cat v.txt) == precious ]] ) \
    && echo "ok   - out.h5.$sidecar as a symlink: exit 2, its target untouched" \
    || { echo "FAIL - out.h5.$sidecar as a symlink"; failures=$((failures + 1)); }
done
( cd own && rm -rf out.* && echo "my notes" > out.log
  expect_exit 2 d.log "$memtube" run c.toml -o out.h5 && [[ $(cat out.log) == "my notes" ]] ) \
  && echo "ok   - a foreign out.log: exit 2, kept" || { echo "FAIL - a foreign out.log"; failures=$((failures + 1)); }
( cd own && rm -rf out.* && printf '[output]\nsnapshot_interval = 5\n' >> c.toml
  expect_exit 0 e.log "$memtube" run c.toml -o out.h5 --threads 1 && echo 4242 > out.h5.lock \
    && expect_exit 0 f.log "$memtube" run c.toml -o out.h5 --force --threads 1 && ls out.snapshots/step_*.h5 >/dev/null ) \
  && echo "ok   - its own log, xdmf, snapshots and a stale lock: --force replaces them" \
  || { echo "FAIL - its own sidecars with --force"; failures=$((failures + 1)); }

# Ownership cases of the independent review (2026-12-22): names that share sidecars, unlisted
# snapshot files, hard-linked logs, user files named like segments, a log begun by --extend.
( cd own && rm -rf out.* r.* && printf '[run]\nsteps = 10\nseed = 6\n[output]\nsnapshot_interval = 5\n' > r.toml
  expect_exit 0 g.log "$memtube" run r.toml -o r.h5 --threads 1 && sha1sum r.log r.snapshots/* > before.sha \
    && expect_exit 2 h.log "$memtube" run c.toml -o r.hdf5 --threads 1 && grep -q "those of the results file r.h5" h.log \
    && sha1sum -c --quiet before.sha && [[ ! -e r.hdf5 ]] ) \
  && echo "ok   - r.hdf5 beside r.h5 (shared sidecars): exit 2, r.h5's log and snapshots untouched" \
  || { echo "FAIL - shared sidecars r.hdf5 / r.h5"; failures=$((failures + 1)); }
( cd own && rm -rf out.* && mkdir out.snapshots && echo notes > out.snapshots/step_000000000005.h5
  expect_exit 2 i.log "$memtube" run c.toml -o out.h5 --threads 1 && grep -q "does not list" i.log \
    && [[ $(cat out.snapshots/step_000000000005.h5) == notes ]] ) \
  && echo "ok   - a user file named like a snapshot: exit 2, kept" \
  || { echo "FAIL - a user file named like a snapshot"; failures=$((failures + 1)); }
( cd own && rm -rf out.* && printf '# memtube run of another output\n' > a.log && ln a.log out.log
  expect_exit 2 j.log "$memtube" run c.toml -o out.h5 --threads 1 && grep -q "hard link" j.log \
    && [[ $(cat a.log) == "# memtube run of another output" ]] ) \
  && echo "ok   - a hard-linked out.log: exit 2, the other name's file kept" \
  || { echo "FAIL - a hard-linked out.log"; failures=$((failures + 1)); }
( cd own && rm -rf out.* && mkdir out.h5.history && echo notes > out.h5.history/segment_0_5_1_0.h5
  expect_exit 2 k.log "$memtube" run c.toml -o out.h5 --threads 1 && grep -q "not a memtube history segment" k.log \
    && [[ $(cat out.h5.history/segment_0_5_1_0.h5) == notes ]] ) \
  && echo "ok   - a user file named like a history segment: exit 2, kept" \
  || { echo "FAIL - a user file named like a history segment"; failures=$((failures + 1)); }
( cd own && rm -rf out.* copy.* && expect_exit 0 l.log "$memtube" run c.toml -o out.h5 --threads 1 && cp out.h5 copy.h5 \
    && expect_exit 0 m.log "$memtube" run c.toml -o copy.h5 --extend 5 --threads 1 \
    && expect_exit 0 n.log "$memtube" run c.toml -o copy.h5 --extend 5 --threads 1 ) \
  && echo "ok   - a log begun by --extend is the run's own: a second --extend continues it" \
  || { echo "FAIL - a log begun by --extend"; failures=$((failures + 1)); }
( cd own && rm -rf out.* && printf '[widom]\nhistogram_max = 1.7976931348623157e308\n' > wide.toml
  expect_exit 2 o.log "$memtube" run wide.toml -o out.h5 && [[ ! -e out.h5 ]] ) \
  && echo "ok   - widom.histogram_max = DBL_MAX: exit 2 before any work" \
  || { echo "FAIL - widom.histogram_max = DBL_MAX"; failures=$((failures + 1)); }
check "analyze --staged-from beyond the run: exit 0, no signal" \
  bash -c "'$memtube' analyze short.h5 --out late_tables --staged-from 1000000 >/dev/null 2>late.log"


# Command-line errors: exit 2 and one line, numbers readable, NaN refused, no contradictory flags.
for args in "analyze short.h5 --q-max nan" "analyze short.h5 --bin-width inf" "analyze short.h5 --tube-cut nan" \
            "run tiny.toml --resume --force" "run tiny.toml --extend 10 --force" "info --threads -1" "bogus" \
            "run tiny.toml -o ''" "info ''" "info --link-length nan" "analyze short.h5 --tube-cut ''" \
            "info --nx 10000"; do
  check "memtube $args: exit 2, one line" \
    bash -c "eval \"'$memtube' $args\" >cl.out 2>cl.log; [[ \$? -eq 2 && \$(wc -l < cl.log) -eq 1 ]] && ! grep -q '1797693' cl.log"
done

# Integer keys are range-checked as 64-bit values, before any narrowing; --extend gets the length
# checks of a fresh run.
printf '[membrane]\nnx = 4294967312\n' > wide.toml
check "nx = 2^32 + 16: exit 2 naming the key" bash -c "'$memtube' run wide.toml -o wide.h5 2>wide.log; [[ \$? -eq 2 ]] && grep -q 'membrane.nx = 4294967312' wide.log"
printf '[run]\nreplicas = 4294967295\n' > wide2.toml
check "replicas = 2^32 - 1: named as itself, not -1" bash -c "'$memtube' run wide2.toml -o wide.h5 2>wide2.log; [[ \$? -eq 2 ]] && grep -q 'run.replicas = 4294967295' wide2.log"
check "--extend to more than 2^50 steps: exit 2 at once" \
  bash -c "timeout 20 '$memtube' run short.toml -o short.h5 --extend 1125899906842624 >/dev/null 2>ext.log; [[ \$? -eq 2 ]] && grep -q '2^50' ext.log"

# Hostile paths: refused up front with exit 2 and one line, nothing overwritten.
check "output = the config: exit 2" expect_exit 2 self.log "$memtube" run tiny.toml --output tiny.toml
check "output = the config: explained, config kept" bash -c "grep -q 'is the config file itself' self.log && grep -q steps tiny.toml"
mkdir -p a_folder
check "output is a directory: exit 2" expect_exit 2 dir.log "$memtube" run tiny.toml --output a_folder
check "output is a directory: explained" grep -q "is a directory" dir.log
ln -sf short.h5 link.h5
check "output is a symlink: exit 2" expect_exit 2 link.log "$memtube" run tiny.toml --output link.h5
echo "not hdf5" > notes.txt
check "output is another file: exit 2" expect_exit 2 foreign.log "$memtube" run tiny.toml --output notes.txt
check "output is another file: explained, kept" bash -c "grep -q 'not hdf5' notes.txt && grep -q 'not a memtube results file' foreign.log"
check "existing results without --force: exit 2" expect_exit 2 again.log "$memtube" run short.toml
check "existing results without --force: explained" grep -q "replace it with --force" again.log
check "config is a directory: exit 2" expect_exit 2 cfgdir.log "$memtube" run .
check "config is a directory: explained" grep -q "is a directory" cfgdir.log
mkfifo results.fifo
check "info on a FIFO: exit 2, no hang" expect_exit 2 fifo.log timeout 20 "$memtube" info results.fifo
printf '[membrane]\nnx = 4096\nny = 4096\n[run]\nreplicas = 64\n' > huge.toml
check "a run beyond the machine's memory: exit 2 at once" expect_exit 2 huge.log timeout 20 "$memtube" run huge.toml --output huge.h5
check "a run beyond the machine's memory: the estimate" grep -q "GiB of host memory" huge.log
check "--threads 600: exit 2" expect_exit 2 threads.log "$memtube" run tiny.toml --output t.h5 --threads 600
# info validates --threads as run does: before any work, one line (it aborted or hung before).
for n in 600 513; do
  check "info --threads $n (self-check): exit 2, one line" bash -c "timeout 20 '$memtube' info --threads $n >ti.out 2>ti.log; [[ \$? -eq 2 && \$(wc -l < ti.log) -eq 1 ]] && grep -q 'hardware threads' ti.log"
  check "info FILE --threads $n: exit 2" expect_exit 2 tif.log timeout 20 "$memtube" info short.h5 --threads $n
done
check "run ends with the convergence of every point and the --extend to continue" \
  bash -c "grep -q 'convergence of mu_ex per point' short.run.log && grep -q 'point 1  Widom' short.run.log && grep -q -- '--extend [0-9]' short.run.log"
printf '[membrane]\nlink_length = 1.725\ninitial_noise = 0.1\n' > tether.toml
check "link length with noise beyond the tether: exit 2" expect_exit 2 tether.log "$memtube" run tether.toml
check "link length with noise: one line naming both keys" bash -c "[[ \$(wc -l < tether.log) -eq 1 ]] && grep -q 'membrane.initial_noise' tether.log"
printf '[membrane]\nnx = 12\nny = 12\n[run]\nsteps = 400000\nreplicas = 1\n[output]\nfile = "locked.h5"\ncheckpoint_interval = 500\n' > locked.toml
"$memtube" run locked.toml --threads 1 >locked.log 2>&1 &
holder=$!
sleep 2
check "a second run on a locked output: exit 2" expect_exit 2 second.log "$memtube" run locked.toml --force --threads 1
check "a second run on a locked output: names the holder" grep -q "pid $holder" second.log
kill -TERM $holder
wait $holder 2>/dev/null
if /usr/bin/python3 -c "import matplotlib, numpy" 2>/dev/null; then
  check "plots from the tables" /usr/bin/python3 "$source_dir/tools/plot_results.py" tables --out plots
  for p in curvature_hist mu_vs_np spectra tubes micelle; do
    check "plot $p.png and $p.pdf" test -s plots/$p.png -a -s plots/$p.pdf
  done
fi

[[ $failures -eq 0 ]] && echo "all CLI checks passed" || { echo "$failures CLI checks failed"; exit 1; }
