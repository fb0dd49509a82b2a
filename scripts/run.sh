#!/usr/bin/env bash
# armplan's one entry point on a Debian 12 machine:
#   scripts/run.sh main   install what is missing, build, run the paper's case study
#   scripts/run.sh test   install what is missing, build, run the whole test suite
#   scripts/run.sh build  install what is missing, build
#   scripts/run.sh tsan   install what is missing (and clang), build armplan with
#                         ThreadSanitizer under clang (build-tsan/), run a parallel
#                         bench of thread-using solvers (GA, Ceres, Ipopt in worker
#                         processes, NLopt, pagmo) and a GA on two OpenMP threads:
#                         any data race fails it
#   scripts/run.sh lean   install what is missing, build armplan with every optional
#                         backend OFF (build-lean/) and check that it runs the GA
#                         and lists no backend's solver
#   scripts/run.sh asan   install what is missing (and clang), build everything with
#                         AddressSanitizer + UndefinedBehaviorSanitizer under clang
#                         (build-asan/), run the whole test suite in it (the CLI
#                         tests run the sanitized armplan), then each libFuzzer
#                         target for FUZZ_SECONDS (default 60): any report fails it
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(g++ cmake make pkg-config
  libeigen3-dev libnlopt-cxx-dev coinor-libipopt-dev libceres-dev libpagmo-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox chromium libopenmpi-dev openmpi-bin
  python3-dev pybind11-dev python3-numpy python3-scipy python3-pytest libxsimd-dev
  liblapack3 libblas3 libboost-dev ccache)

# The sanitizer stage's compiler: clang with its sanitizer and libFuzzer
# runtimes and its OpenMP.
ASAN_PACKAGES=(clang libclang-rt-14-dev)

install() {
  local missing=()
  for p in "${PACKAGES[@]}" "$@"; do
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

# Every build through ccache: a clone anywhere on this machine reuses the
# objects any earlier build of the same sources made (paths taken relative
# to the clone; the cache in ccache's default folder).
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true
CACHE=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

build() {
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${CACHE[@]}" >/dev/null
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
    install "${ASAN_PACKAGES[@]}"
    # The GA's parallel evaluation is a pool of std::threads (src/util/workers.cpp):
    # TSan sees all of its synchronization (with OpenMP it needed libomp's
    # Archer, and with GCC's libgomp every barrier was invisible to it).
    # tests/tsan.supp would hold a false positive with its reason (none now).
    CC=clang CXX=clang++ cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo "${CACHE[@]}" \
      -DCMAKE_CXX_FLAGS="-fsanitize=thread -O1" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" \
      -DARMPLAN_BUILD_TESTS=OFF -DARMPLAN_BUILD_BENCH=OFF -DARMPLAN_WITH_PYTHON=OFF >/dev/null
    cmake --build build-tsan -j"$(nproc)" --target armplan
    out=$(mktemp -d)
    # A report makes the process (or the worker process, and with it the
    # bench) exit non-zero (TSan's exitcode 66).
    export TSAN_OPTIONS="halt_on_error=0 history_size=2 suppressions=$PWD/tests/tsan.supp"
    build-tsan/bin/armplan bench \
      --scenarios paper-free,paper-obstacle --solvers "ga,ceres:lbfgs,ipopt,ga>ipopt,nlopt:LD_SLSQP,pagmo:sade" \
      --seeds 2 --budget 600 --jobs 2 --out "$out/bench" >/dev/null
    # One run on two threads: the GA's parallel evaluation, then a gradient polish.
    build-tsan/bin/armplan solve --scenario paper-obstacle --solver "ga>ceres:lbfgs" --threads 2 \
      --budget 2000 --out "$out/solve" >/dev/null
    rm -rf "$out"
    echo "tsan: the parallel bench and the two-thread GA ran without a ThreadSanitizer report"
    ;;
  lean)
    # The backends are optional (docs/extending.md): without NLopt, Ipopt,
    # Ceres' solvers and pagmo, armplan still builds and runs.
    install
    cmake -S . -B build-lean -DCMAKE_BUILD_TYPE=Release "${CACHE[@]}" -DARMPLAN_WITH_NLOPT=OFF \
      -DARMPLAN_WITH_IPOPT=OFF -DARMPLAN_WITH_CERES=OFF -DARMPLAN_WITH_PAGMO=OFF \
      -DARMPLAN_WITH_MPI=OFF -DARMPLAN_WITH_PYTHON=OFF -DARMPLAN_BUILD_TESTS=OFF \
      -DARMPLAN_BUILD_BENCH=OFF >/dev/null
    cmake --build build-lean -j"$(nproc)" --target armplan
    listing=$(build-lean/bin/armplan list)
    if grep -qE "^  (ipopt|nlopt:|ceres:|pagmo:)" <<<"$listing"; then
      echo "lean: a backend that was left out is listed"; exit 1
    fi
    out=$(mktemp -d)
    build-lean/bin/armplan solve --scenario paper-free --solver ga --budget 2000 --out "$out/ga" >/dev/null
    rc=0
    build-lean/bin/armplan solve --scenario paper-free --solver ipopt --out "$out/ip" 2>"$out/err" || rc=$?
    grep -q "unknown solver 'ipopt'" "$out/err" && [ $rc -eq 2 ] ||
      { echo "lean: ipopt should be an unknown solver (exit 2), got $rc: $(cat "$out/err")"; exit 1; }
    rm -rf "$out"
    echo "lean: armplan without its optional backends builds, runs the GA and refuses ipopt"
    ;;
  asan)
    install "${ASAN_PACKAGES[@]}"
    # Debug (assertions on, Eigen's among them) at -O1. Every target gets
    # libFuzzer's coverage instrumentation (fuzzer-no-link) so that the
    # fuzz targets see the readers' branches. EIGEN_MALLOC_ALREADY_ALIGNED=1:
    # the allocator Debian's libpagmo was built with (glibc's malloc, 16-byte
    # aligned); Eigen would otherwise switch to its hand-made aligned
    # allocator under ASan (GCC defines __SANITIZE_ADDRESS__) and blocks
    # allocated on one side and freed on the other would be reported in
    # handmade_aligned_free (pagmo:cmaes, pagmo:xnes). Eigen's own assertion
    # checks that ASan's malloc gives 16-byte aligned blocks.
    flags="-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all"
    flags+=" -fsanitize=fuzzer-no-link -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
    CC=clang CXX=clang++ cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug "${CACHE[@]}" -DCMAKE_CXX_FLAGS="$flags" \
      -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DARMPLAN_BUILD_BENCH=OFF \
      -DARMPLAN_BUILD_FUZZERS=ON -DARMPLAN_WITH_PYTHON=OFF -DARMPLAN_TEST_PACKAGE=OFF >/dev/null
    cmake --build build-asan -j"$(nproc)"
    logs=$(mktemp -d)
    # Every report, of a test or of an armplan a CLI test started (whose exit
    # status may be expected to be non-zero), goes to a file in $logs: any
    # file there fails the stage. Timing-bound tests get 10x their limits (Ipopt under ASan: 7 s for a run of 1 s).
    export ASAN_OPTIONS="log_path=$logs/asan:detect_leaks=1"
    export UBSAN_OPTIONS="log_path=$logs/ubsan:print_stacktrace=1"
    export ARMPLAN_TEST_TIME_SCALE=10
    status=0
    ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -E '^(Mpi|HangOrDeath/MpiLostRank)' || status=1
    # Open MPI's components (dlopen'ed, closed at MPI_Finalize) leak about
    # 120 KB per process, in frames LeakSanitizer can no longer name: the MPI
    # tests run with leak detection off, every other ASan check on.
    ASAN_OPTIONS="log_path=$logs/asan:detect_leaks=0" \
      ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -R '^(Mpi|HangOrDeath/MpiLostRank)' || status=1
    # Each fuzz target from the seeds (tests/fuzz/README.md), for a bounded time.
    for t in scenario solution runs bench_files; do
      corpus=$(mktemp -d)
      case $t in
        scenario) seeds=(scenarios tests/bad-inputs tests/fuzz/seeds/scenario); dict=tests/fuzz/scenario.dict ;;
        solution) seeds=(tests/fuzz/seeds/solution); dict=tests/fuzz/json.dict ;;
        runs) seeds=(tests/fuzz/seeds/runs); dict=tests/fuzz/json.dict ;;
        bench_files) seeds=(tests/fuzz/seeds/bench_files); dict=tests/fuzz/json.dict ;;
      esac
      [ -d tests/fuzz/regressions/$t ] && seeds+=(tests/fuzz/regressions/$t)
      if ! build-asan/bin/${t}_fuzz -max_total_time="${FUZZ_SECONDS:-60}" -timeout=10 -rss_limit_mb=4096 \
          -dict="$dict" -artifact_prefix="$logs/$t-" -print_final_stats=1 "$corpus" "${seeds[@]}" \
          >"$logs/fuzz-$t.out" 2>&1; then
        tail -40 "$logs/fuzz-$t.out"
        status=1
      fi
      grep -E "^stat::number_of_executed_units|^Done [0-9]+ runs" "$logs/fuzz-$t.out" | sed "s/^/fuzz $t: /"
      rm -rf "$corpus"
    done
    if compgen -G "$logs/asan*" >/dev/null || compgen -G "$logs/ubsan*" >/dev/null; then
      echo "asan: sanitizer reports:"
      for f in "$logs"/asan* "$logs"/ubsan*; do [ -e "$f" ] && { echo "== $f"; head -40 "$f"; }; done
      status=1
    fi
    if [ $status -ne 0 ]; then
      echo "asan: FAILED (reports and inputs in $logs)"
      exit 1
    fi
    rm -rf "$logs"
    echo "asan: the test suite and the fuzz targets ran without a sanitizer report"
    ;;
  *)
    echo "usage: scripts/run.sh main|test|build|lean|tsan|asan" >&2
    exit 2
    ;;
esac
