#!/usr/bin/env bash
# One command per job on a fresh Debian 12 machine: installs what is missing, configures, builds, runs.
#   ./run.sh test       build and run the test suite (ctest, long validation runs excluded)
#   ./run.sh pipeline   build and run the main job on the built-in `quick` scene into out/quick/
#   ./run.sh bench      build and run the benchmark programs (figures for docs/benchmarks.md)
#   ./run.sh validate   build and run the long validation runs and the browser check (ctest -L 'long|browser')
#   ./run.sh sanitize   clang-14 ASan+UBSan build (preset sanitize, build-sanitize/), unit tests under it
#   ./run.sh fuzz       the same build, each libFuzzer target for FUZZ_SECONDS (default 20) and its regressions
#   ./run.sh format-check   list the C++ files clang-format-14 (.clang-format) would change [FILE...]; not in CI
#   ./run.sh function-sizes list the functions over 80 lines (clang-tidy-14 readability-function-size) [FILE...]
# Environment: BUILD_DIR (default build), JOBS (default nproc), CMAKE_ARGS (extra configure flags).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

PACKAGES=(cmake g++ ninja-build pkg-config libeigen3-dev libboost-dev libsundials-dev libgsl-dev libhdf5-dev
          catch2 librandom123-dev libsleef-dev libtomlplusplus-dev libcli11-dev libfmt-dev libbenchmark-dev nlohmann-json3-dev libopenmpi-dev openmpi-bin
          python3 python3-mpmath python3-matplotlib python3-h5py python3-numpy
          python3-dev pybind11-dev python3-pybind11 python3-pytest)  # the Python module (python/, docs/python.md)
VALIDATE_PACKAGES=(chromium)  # ./run.sh validate: the report in headless Chromium (ctest label browser)
SANITIZE_PACKAGES=(clang-14 libclang-rt-14-dev libomp-14-dev)  # ./run.sh sanitize / fuzz: clang, libFuzzer, OpenMP
STYLE_PACKAGES=(clang-format-14 clang-tidy-14)  # ./run.sh format-check / function-sizes
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}

usage() { sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; }

install_packages() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "run.sh: missing Debian packages; install them with:" >&2
    echo "  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
  echo "run.sh: installing ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
}

configure_and_build() {
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" ${CMAKE_ARGS:-}
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

cmd=${1:-}
[ $# -gt 0 ] && shift
case "$cmd" in
  test)
    install_packages "${PACKAGES[@]}"
    configure_and_build -DJANSSEN_LONG_TESTS=OFF
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" -LE long "$@"
    ;;
  validate)
    install_packages "${PACKAGES[@]}" "${VALIDATE_PACKAGES[@]}" lammps  # lammps: the LAMMPS cross-check (validation/peers/lammps/)
    configure_and_build -DJANSSEN_LONG_TESTS=ON
    ctest --test-dir "$BUILD_DIR" --output-on-failure -L 'long|browser' "$@"
    ;;
  sanitize)
    install_packages "${PACKAGES[@]}" "${SANITIZE_PACKAGES[@]}"
    cmake --preset sanitize ${CMAKE_ARGS:-}
    cmake --build --preset sanitize -j "$JOBS"
    ctest --preset sanitize -j "$JOBS" "$@"
    ;;
  fuzz)
    install_packages "${PACKAGES[@]}" "${SANITIZE_PACKAGES[@]}"
    cmake --preset sanitize -DJANSSEN_FUZZ_SECONDS="${FUZZ_SECONDS:-20}" ${CMAKE_ARGS:-}
    cmake --build --preset sanitize -j "$JOBS"
    ctest --preset fuzz -j "$JOBS" "$@"
    ;;
  pipeline)
    install_packages "${PACKAGES[@]}"
    configure_and_build
    "$BUILD_DIR/bin/janssen" pipeline --scene quick --out out/quick --threads "$JOBS" "$@"
    ;;
  bench)
    install_packages "${PACKAGES[@]}" lammps
    configure_and_build -DJANSSEN_BUILD_BENCHMARKS=ON
    for b in "$BUILD_DIR"/bench/*_benchmark; do
      [ -x "$b" ] || continue
      echo "== $b"
      "$b"
    done
    ;;
  format-check)
    install_packages "${STYLE_PACKAGES[@]}"
    files=("$@")
    [ ${#files[@]} -gt 0 ] || mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h')
    differ=0
    for f in "${files[@]}"; do
      n=$(clang-format-14 --style=file "$f" | diff "$f" - | grep -c '^[<>]' || true)
      [ "$n" -eq 0 ] || { echo "$f: $n lines differ"; differ=$((differ + 1)); }
    done
    echo "format-check: $differ of ${#files[@]} files differ from .clang-format (clang-format-14 -i FILE applies it)"
    ;;
  function-sizes)
    install_packages "${PACKAGES[@]}" "${STYLE_PACKAGES[@]}"
    [ -f "$BUILD_DIR/compile_commands.json" ] || cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-}
    files=("$@")
    [ ${#files[@]} -gt 0 ] ||
      mapfile -t files < <(git ls-files 'janssen/*.cpp' 'estimation/*.cpp' 'md/*.cpp' 'silo/*.cpp' 'cli/*.cpp' 'validation/*.cpp')
    printf '%s\n' "${files[@]}" |
      xargs -P "$JOBS" -n 4 clang-tidy-14 -p "$BUILD_DIR" --quiet --checks='-*,readability-function-size' \
        --header-filter='/(janssen|estimation|md|silo|cli|validation)/' \
        --config='{CheckOptions: [{key: readability-function-size.LineThreshold, value: 80}]}' 2>/dev/null |
      awk -v root="$PWD/" '{ loc = $1; sub(root, "", loc); sub(/:$/, "", loc) }
           /warning: function .*readability-function-size/ { split($0, q, "'"'"'"); name[loc] = q[2] }
           / note: [0-9]+ lines including/ { size[loc] = $3 }
           END { for (l in size) print size[l], l, name[l] }' |
      sort -u | sort -k1,1nr
    ;;
  *)
    usage
    [ -z "$cmd" ] || { echo "run.sh: unknown command '$cmd'" >&2; exit 2; }
    exit 2
    ;;
esac
