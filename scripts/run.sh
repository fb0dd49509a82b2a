#!/usr/bin/env bash
# armplan's one entry point on a Debian 12 machine:
#   scripts/run.sh main   install what is missing, build, run the paper's case study
#   scripts/run.sh test   install what is missing, build, run the whole test suite
#   scripts/run.sh build  install what is missing, build
#   scripts/run.sh tsan   install what is missing, build armplan with ThreadSanitizer
#                         (build-tsan/) and run a parallel bench of thread-using
#                         solvers (GA, Ceres, Ipopt in worker processes, NLopt,
#                         pagmo): any data race fails it
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(g++ cmake make pkg-config
  libeigen3-dev libnlopt-cxx-dev coinor-libipopt-dev libceres-dev libpagmo-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox chromium libopenmpi-dev openmpi-bin)

install() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "installing: ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

build() {
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build -j"$(nproc)"
}

case "${1:-}" in
  main)
    install
    build
    build/bin/armplan paper --seeds 5 --out results/paper
    ;;
  test)
    install
    build
    ctest --test-dir build --output-on-failure -j"$(nproc)"
    ;;
  build)
    install
    build
    ;;
  tsan)
    install
    cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS="-fsanitize=thread -O1" \
      -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" -DARMPLAN_BUILD_TESTS=OFF -DARMPLAN_BUILD_BENCH=OFF >/dev/null
    cmake --build build-tsan -j"$(nproc)" --target armplan
    out=$(mktemp -d)
    # A report makes the process (or the worker process, and with it the
    # bench) exit non-zero (TSan's exitcode 66).
    TSAN_OPTIONS="halt_on_error=0 history_size=2" build-tsan/bin/armplan bench \
      --scenarios paper-free,paper-obstacle --solvers "ga,ceres:lbfgs,ipopt,ga>ipopt,nlopt:LD_SLSQP,pagmo:sade" \
      --seeds 2 --budget 600 --jobs 2 --out "$out/bench" >/dev/null
    rm -rf "$out"
    echo "tsan: the parallel bench ran without a ThreadSanitizer report"
    ;;
  *)
    echo "usage: scripts/run.sh main|test|build|tsan" >&2
    exit 2
    ;;
esac
