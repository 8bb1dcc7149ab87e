# Shared by scripts/demo and scripts/test: install what is missing (Debian packages only), then
# configure and build. Idempotent; works as root with no prompt.
set -euo pipefail

FLUIDIZE_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
FLUIDIZE_BUILD="${FLUIDIZE_BUILD:-$FLUIDIZE_ROOT/build}"
# Debian's interpreter: its python3-matplotlib and python3-vtk9 live there (a pyenv python3 on
# PATH would not see them).
FLUIDIZE_PYTHON="${FLUIDIZE_PYTHON:-/usr/bin/python3}"
export FLUIDIZE_PYTHON

FLUIDIZE_PACKAGES=(
  build-essential cmake pkg-config
  libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev libsuitesparse-dev libmetis-dev zlib1g-dev
  libopenblas0-pthread
  python3 python3-numpy python3-matplotlib python3-vtk9
  pybind11-dev python3-pybind11 python3-pytest
  snakemake slurm-wlm munge
  clang
)

fluidize_install() {
  local missing=()
  for p in "${FLUIDIZE_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "fluidize: installing ${missing[*]}" >&2
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  if ! $sudo apt-get install -y -q --no-install-recommends "${missing[@]}" >&2; then
    $sudo apt-get update -q >&2
    $sudo apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
  fi
}

# ccache as the compiler launcher when it is installed (a rebuild, or a second build folder of
# the same sources, then costs little); nothing otherwise.
fluidize_launcher() {
  command -v ccache >/dev/null 2>&1 && echo "-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache"
  return 0
}

fluidize_build() {
  cmake -S "$FLUIDIZE_ROOT" -B "$FLUIDIZE_BUILD" -DCMAKE_BUILD_TYPE=Release $(fluidize_launcher) >&2
  cmake --build "$FLUIDIZE_BUILD" -j "$(nproc)" >&2
}

# The sanitizer build (scripts/test --sanitize): AddressSanitizer and UndefinedBehaviorSanitizer,
# plus float-cast-overflow (a NaN or huge double cast to an integer), which GCC's `undefined` leaves
# out; every finding stops the program (no recovery), so the test that met it fails. Its own build
# folder, optimised (-O1) so that the suite stays within CI's time. Without the benchmark programs
# (not tests) and the Python module (a sanitized extension needs libasan preloaded into
# /usr/bin/python3; the module's tests run in the normal build).
FLUIDIZE_SANITIZE_BUILD="${FLUIDIZE_SANITIZE_BUILD:-$FLUIDIZE_ROOT/build-sanitize}"
FLUIDIZE_SANITIZE_FLAGS="-O1 -g -DNDEBUG -fno-omit-frame-pointer -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all"
fluidize_build_sanitize() {
  cmake -S "$FLUIDIZE_ROOT" -B "$FLUIDIZE_SANITIZE_BUILD" -DCMAKE_BUILD_TYPE=None \
        $(fluidize_launcher) -DFLUIDIZE_BUILD_BENCH=OFF -DFLUIDIZE_BUILD_PYTHON=OFF \
        -DCMAKE_CXX_FLAGS="$FLUIDIZE_SANITIZE_FLAGS" -DCMAKE_C_FLAGS="$FLUIDIZE_SANITIZE_FLAGS" \
        -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined,float-cast-overflow" \
        -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined,float-cast-overflow" >&2
  cmake --build "$FLUIDIZE_SANITIZE_BUILD" -j "$(nproc)" >&2
}
