#!/usr/bin/env bash
# Installs memtube from BUILD_DIR into a temporary prefix and builds a downstream project against
# it with find_package(memtube) (ctest install.package). Usage: test_install.sh BUILD_DIR SOURCE_DIR KOKKOS_DIR
set -euo pipefail
build="$1" source="$2" kokkos="$3"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
test -x "$work/prefix/bin/memtube"
"$work/prefix/bin/memtube" --version | grep -q '^memtube '
cmake -S "$source/tests/install/consumer" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix;$kokkos" >"$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/consumer" -j 2 >"$work/build.log" || { tail -30 "$work/build.log"; exit 1; }
out="$("$work/consumer/consumer")"
echo "$out"
[[ "$out" == "points 3 df 1.500000" ]]
