#!/usr/bin/env bash
# Copies the shared libraries the binaries of a build folder need (HDF5, FFTW, toml++, the
# CUDA runtime, libstdc++ and their dependencies; not glibc and not the GPU driver) into
# BUILD/runtime-libs, so that the folder runs on a bare machine that has only a GPU driver
# (bench/gpu_check.sh sets LD_LIBRARY_PATH to it). Usage: scripts/bundle_runtime.sh [BUILD [TARGET]]
# (TARGET: another folder, to share one bundle between two builds).
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$repo_root/build/cuda}"
[[ -d $build ]] || { echo "bundle_runtime.sh: error: no build folder $build" >&2; exit 1; }
target="${2:-$build/runtime-libs}"
mkdir -p "$target"
binaries=()
for b in memtube memtube_bench tests/memtube_tests tests/memtube_host_tests; do
  [[ -x $build/$b ]] && binaries+=("$build/$b")
done
[[ ${#binaries[@]} -gt 0 ]] || { echo "bundle_runtime.sh: error: no binaries in $build" >&2; exit 1; }
# glibc and the driver come from the machine that runs the binaries.
skip='^(linux-vdso|libc\.so|libm\.so|libdl\.so|libpthread\.so|librt\.so|ld-linux|libcuda\.so)'
for b in "${binaries[@]}"; do
  ldd "$b" | awk '$3 ~ /^\// {print $1, $3}' | while read -r name path; do
    [[ $name =~ $skip ]] && continue
    cp -L -u "$path" "$target/$name"
  done
done
echo "bundle_runtime.sh: $(ls "$target" | wc -l) libraries, $(du -sh "$target" | cut -f1) in $target"
