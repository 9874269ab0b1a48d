#!/usr/bin/env bash
# Refactoring check: two memtube builds must write byte-identical results files, snapshots, CSV
# tables and analyze summaries for the demo sweep, a staged-insertion point (with and without a
# pilot) and a frame-tension point (with and without Widom insertions).
# Usage: scripts/same_outputs.sh OLD_MEMTUBE NEW_MEMTUBE [WORK_FOLDER]
# (each a memtube launcher with its memtube_program beside it). Exit 0 when everything matches.
set -euo pipefail
old=$(realpath "$1")
new=$(realpath "$2")
work=${3:-$(mktemp -d)}
repo=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$work"
cd "$work"
sed 's/^steps = 200000/steps = 20000/' "$repo/configs/demo_staged.toml" > staged.toml
cp "$repo/configs/demo.toml" demo.toml
# The staged point again with a pilot (re-spaced ladder) and snapshots of the ladders.
sed -e 's/^steps = 200000/steps = 12000/' -e 's/^equilibration_fraction = 0.05/equilibration_fraction = 0.4/' \
  -e 's/^windows = 3/windows = 4\npilot_steps = 4000/' -e 's/^snapshot_interval = .*/snapshot_interval = 3000/' \
  "$repo/configs/demo_staged.toml" > pilot.toml
cat > box.toml <<'TOML'
[membrane]
nx = 12
ny = 12
frame_tension = [0.5]
kappa = 20.0
[proteins]
c0 = 0.4
epsilon2 = 6.3
count = [2]
[run]
steps = 6000
equilibration_fraction = 0.5
seed = 5
replicas = 2
[widom]
interval = 50
[output]
file = "box.h5"
sample_interval = 20
snapshot_interval = 2000
checkpoint_interval = 2000
TOML
# The frame-tension point without Widom insertions (no widom operation: the loop stops at other steps).
sed -e 's/^interval = 50/insertions = 0/' -e 's/^file = "box.h5"/file = "nowidom.h5"/' box.toml > nowidom.toml
status=0
for config in demo staged pilot box nowidom; do
  for build in old new; do
    mkdir -p "$build"
    binary=$old
    [ "$build" = new ] && binary=$new
    (cd "$build" && "$binary" run "../$config.toml" -o "$config.h5" --threads 1 > "$config.run.txt" 2>&1 &&
      "$binary" analyze "$config.h5" --out "${config}_tables" > "$config.analyze.txt" 2>&1)
  done
  compared=0
  for file in $(cd old && find . -name "$config.h5" -o -name "$config.xdmf" -o -path "./$config.snapshots/*" \
      -o -path "./${config}_tables/*" -o -name "$config.log" -o -name "$config.analyze.txt" | sort); do
    [ -f "old/$file" ] || continue
    compared=$((compared + 1))
    if [ "${file##*.}" = log ]; then
      # The text log's last column is a rate (wall time): compare the rest.
      if ! diff <(awk '{ $NF = ""; print }' "old/$file") <(awk '{ $NF = ""; print }' "new/$file") > /dev/null; then
        echo "differs: $file"; status=1
      fi
    elif ! cmp -s "old/$file" "new/$file"; then
      echo "differs: $file"; status=1
    fi
  done
  echo "$config: $compared files compared"
done
[ $status = 0 ] && echo "same outputs"
exit $status
