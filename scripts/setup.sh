#!/usr/bin/env bash
# memtube setup: Debian packages, Kokkos 5.0.2 (from the Debian archive's source tarball, cached
# outside the build tree), then configure and build memtube.
#   scripts/setup.sh            OpenMP + Serial build into build/openmp
#   scripts/setup.sh --cuda     CUDA (HOPPER90) build into build/cuda (compiles; running needs a GPU)
#   scripts/setup.sh --debug    Debug + sanitizers build into build/asan
# Environment: Kokkos_ROOT (use an existing Kokkos install, skip building one),
#              MEMTUBE_CACHE (cache prefix, default ~/.cache/memtube), MEMTUBE_JOBS (make -j).
set -euo pipefail

KOKKOS_VERSION=5.0.2
KOKKOS_TARBALL=kokkos_${KOKKOS_VERSION}.orig.tar.gz
KOKKOS_POOL_PATH=pool/main/k/kokkos/${KOKKOS_TARBALL}
KOKKOS_SHA256=188817bb452ca805ee8701f1c5adbbb4fb83dc8d1c50624566a18a719ba0fa5e

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cache="${MEMTUBE_CACHE:-${HOME}/.cache/memtube}"
jobs="${MEMTUBE_JOBS:-$(nproc)}"
flavour=openmp
for arg in "$@"; do
  case "$arg" in
    --cuda) flavour=cuda ;;
    --openmp) flavour=openmp ;;
    --debug) flavour=asan ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown argument '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

fail() { echo "setup.sh: error: $*" >&2; exit 1; }
log() { echo "setup.sh: $*"; }

# --- Debian packages -------------------------------------------------------------------------
packages=(cmake g++ make curl ca-certificates libeigen3-dev libhdf5-dev libfftw3-dev libgtest-dev
          libbenchmark-dev librandom123-dev libtomlplusplus-dev libcli11-dev python3-numpy
          python3-h5py python3-matplotlib python3-pymbar python3-pandas python3-pytest python3-venv
          python3-pip python3-setuptools python3-wheel libopenmpi-dev openmpi-bin openssh-client)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  log "installing Debian packages: ${missing[*]}"
  sudo_cmd=""
  [[ $(id -u) -eq 0 ]] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq >/dev/null || fail "apt-get update failed (no network or no apt sources?)"
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null || fail "apt-get install failed for: ${missing[*]}"
fi
command -v g++ >/dev/null || fail "no C++ compiler (g++) found"

if [[ $flavour == cuda ]]; then
  nvcc_bin="$(command -v nvcc || true)"
  [[ -z $nvcc_bin && -x /usr/local/cuda/bin/nvcc ]] && nvcc_bin=/usr/local/cuda/bin/nvcc
  [[ -n $nvcc_bin ]] || fail "--cuda needs the CUDA toolkit (nvcc not found on PATH or in /usr/local/cuda)"
  export PATH="$(dirname "$nvcc_bin"):$PATH"
fi

# --- Kokkos ----------------------------------------------------------------------------------
debian_mirror() {
  # The first Debian archive URI of the machine's own apt sources (deb822 or one-line format).
  local uri=""
  for f in /etc/apt/sources.list.d/*.sources; do
    [[ -r $f ]] || continue
    uri=$(awk '/^URIs:/ {for (i = 2; i <= NF; i++) if ($i !~ /security/) {print $i; exit}}' "$f")
    [[ -n $uri ]] && { echo "${uri%/}"; return; }
  done
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [[ -r $f ]] || continue
    uri=$(awk '$1 == "deb" {for (i = 2; i <= NF; i++) if ($i ~ /^(https?|ftp):/ && $i ~ /debian/ && $i !~ /security/) {print $i; exit}}' "$f")
    [[ -n $uri ]] && { echo "${uri%/}"; return; }
  done
}

build_kokkos() {
  # build_kokkos PREFIX: download (cached), verify, build and install Kokkos for $flavour.
  local prefix=$1
  local src_root="$cache/src"
  mkdir -p "$src_root"
  local tarball="$src_root/$KOKKOS_TARBALL"
  if [[ ! -f $tarball ]] || ! echo "$KOKKOS_SHA256  $tarball" | sha256sum -c --status; then
    local mirror
    mirror="$(debian_mirror)"
    [[ -n $mirror ]] || fail "could not read a Debian mirror from /etc/apt/sources.list*; set Kokkos_ROOT to an existing Kokkos ${KOKKOS_VERSION}"
    log "downloading $mirror/$KOKKOS_POOL_PATH"
    curl -fsSL --retry 3 -o "$tarball.part" "$mirror/$KOKKOS_POOL_PATH" ||
      fail "download of $KOKKOS_TARBALL failed (no network?); set Kokkos_ROOT to an existing Kokkos ${KOKKOS_VERSION}"
    echo "$KOKKOS_SHA256  $tarball.part" | sha256sum -c --status ||
      { rm -f "$tarball.part"; fail "checksum mismatch for $KOKKOS_TARBALL (expected sha256 $KOKKOS_SHA256)"; }
    mv "$tarball.part" "$tarball"
  fi
  local work
  work="$(mktemp -d "$cache/kokkos-build.XXXXXX")"
  tar -xzf "$tarball" -C "$work" || fail "could not unpack $tarball"
  local src
  src="$(find "$work" -maxdepth 1 -mindepth 1 -type d | head -1)"
  local backend_flags=(-DKokkos_ENABLE_OPENMP=ON -DCMAKE_CXX_COMPILER=g++)
  if [[ $flavour == cuda ]]; then
    backend_flags=(-DKokkos_ENABLE_CUDA=ON -DKokkos_ARCH_HOPPER90=ON
                   -DCMAKE_CXX_COMPILER="$src/bin/nvcc_wrapper")
  fi
  log "building Kokkos ${KOKKOS_VERSION} ($flavour) into $prefix (log in $work)"
  cmake -S "$src" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$prefix" \
    -DCMAKE_CXX_STANDARD=20 -DKokkos_ENABLE_SERIAL=ON -DKokkos_ENABLE_TESTS=OFF \
    -DKokkos_ENABLE_EXAMPLES=OFF "${backend_flags[@]}" >"$work/configure.log" 2>&1 ||
    { tail -30 "$work/configure.log" >&2; fail "Kokkos configure failed (log above)"; }
  cmake --build "$work/build" -j "$jobs" >"$work/build.log" 2>&1 ||
    { tail -30 "$work/build.log" >&2; fail "Kokkos build failed (log above)"; }
  cmake --install "$work/build" >/dev/null || fail "Kokkos install failed"
  touch "$prefix/.memtube-complete"
  rm -rf "$work"
}

kokkos_flavour=$flavour
[[ $flavour == asan ]] && kokkos_flavour=openmp
if [[ -n ${Kokkos_ROOT:-} ]]; then
  [[ -d $Kokkos_ROOT ]] || fail "Kokkos_ROOT=$Kokkos_ROOT is not a directory"
  kokkos_prefix="$Kokkos_ROOT"
  log "using existing Kokkos at $kokkos_prefix"
else
  kokkos_prefix="$cache/kokkos-${KOKKOS_VERSION}-openmp"
  [[ $kokkos_flavour == cuda ]] && kokkos_prefix="$cache/kokkos-${KOKKOS_VERSION}-cuda-hopper90"
  if [[ -f $kokkos_prefix/.memtube-complete ]]; then
    log "Kokkos ${KOKKOS_VERSION} ($kokkos_flavour) already in $kokkos_prefix"
  else
    rm -rf "$kokkos_prefix"
    flavour=$kokkos_flavour build_kokkos "$kokkos_prefix"
  fi
fi

# --- memtube ---------------------------------------------------------------------------------
build_dir="$repo_root/build/$flavour"
log "configuring memtube ($flavour) in $build_dir"
cd "$repo_root"
cmake --preset "$flavour" -DKokkos_ROOT="$kokkos_prefix" >"$cache/configure-$flavour.log" 2>&1 ||
  { tail -40 "$cache/configure-$flavour.log" >&2; fail "memtube configure failed (log above)"; }
cmake --build "$build_dir" -j "$jobs" || fail "memtube build failed (compiler output above)"
log "built $build_dir/memtube and $build_dir/memtube_bench"

# --- the Python reader (python/, docs/python.md) ---------------------------------------------
# A virtual environment that sees Debian's numpy, h5py and pandas, with the package installed from
# the source tree offline (--no-deps: Debian's h5py does not register under the name "h5py").
python_env="$repo_root/build/python-env"
if [[ ! -x $python_env/bin/python ]]; then
  /usr/bin/python3 -m venv --system-site-packages "$python_env" || fail "could not create $python_env"
fi
"$python_env/bin/pip" install --quiet --no-index --no-build-isolation --no-deps --disable-pip-version-check \
  "$repo_root/python" >"$cache/python-install.log" 2>&1 ||
  { tail -20 "$cache/python-install.log" >&2; fail "pip install ./python failed (log above)"; }
log "installed the memtube Python package into $python_env (docs/python.md)"
