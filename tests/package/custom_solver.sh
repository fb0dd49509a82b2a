#!/usr/bin/env bash
# The C++ package as a user gets it: `cmake --install` into a temporary
# prefix, which is then moved (the package is relocatable); the public
# headers installed are exactly include/armplan/ of the source tree (no
# internal header); examples/custom-solver, which includes only
# <armplan/armplan.hpp>, configured against it with find_package, built, and
# run; then its bench is checked: the new solver's runs are there,
# verified, and counted exactly (the (1+1)-ES with restarts stops at its
# budget: 16,200 penalized-fitness calls in each run), and `armplan list` of
# the installed command works.
# Usage: custom_solver.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$(realpath "$2")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/installed" >/dev/null
mv "$work/installed" "$work/prefix"
diff <(cd "$src/include" && find . -type f | sort) <(cd "$work/prefix/include" && find . -type f | sort) ||
  { echo "the installed headers are not include/ of the source tree"; exit 1; }
if grep -rn "$work/installed\|$src" "$work/prefix/lib/cmake/armplan"; then
  echo "the package names the install or source folder"; exit 1
fi
grep -h '#include' "$src/examples/custom-solver/"*.cpp | grep -v '^#include <[a-z]*>$' |
  grep -qvx '#include <armplan/armplan.hpp>' && { echo "the example includes more than <armplan/armplan.hpp>"; exit 1; }
test -f "$work/prefix/lib/cmake/armplan/armplanConfig.cmake"
"$work/prefix/bin/armplan" list >"$work/list.txt"
grep -q "^  ga " "$work/list.txt"
# The installed Python package, when the module was built.
if [ -d "$build/python/armplan" ]; then
  PYTHONPATH="$work/prefix/lib/python3/dist-packages" /usr/bin/python3 -c \
    'import armplan, sys; p = armplan.Problem("paper-free"); sys.exit(p.dimension != 9)'
fi
cmake -S "$src/examples/custom-solver" -B "$work/example" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release >"$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/example" -j2 >"$work/build.log" || { cat "$work/build.log"; exit 1; }
# Built on the package, the program loads the reference LAPACK and BLAS as armplan does
# (ARMPLAN_REFERENCE_BLAS_LAPACK; the loader's own answer, ldd).
if grep -q "^ARMPLAN_REFERENCE_BLAS_LAPACK:BOOL=ON" "$build/CMakeCache.txt"; then
  # ldd once, then grep its text: `ldd | grep -q` fails under pipefail when
  # grep's early exit cuts ldd off (SIGPIPE; seen once in a clean-clone run).
  loaded=$(ldd "$work/example/custom_solver")
  for lib in lapack blas; do
    grep -q "lib$lib.so.3 => /usr/lib/[^ ]*/$lib/lib$lib.so.3" <<<"$loaded" ||
      { echo "custom_solver does not load the reference lib$lib:"; echo "$loaded"; exit 1; }
  done
fi
"$work/example/custom_solver" "$work/bench" 2 >"$work/summary.md" 2>"$work/progress.log" ||
  { cat "$work/progress.log"; exit 1; }
cat "$work/summary.md"
grep -q "^| es |\|^| \*\*es\*\* |" "$work/summary.md"
/usr/bin/env python3 - "$work/bench/runs.jsonl" <<'PY'
import json, sys
runs = [json.loads(l) for l in open(sys.argv[1])]
es = [r for r in runs if r["solver"] == "es"]
assert len(es) == 4, len(es)                     # 2 scenarios x 2 seeds
for r in es:
    assert r["evaluations"] == 16200, r["evaluations"]
    assert r["calls"]["penalized"] == 16200, r["calls"]
    assert r["peak_torque_ratio"] is not None    # verified on the dense grid
print("es: 4 runs, 16200 counted calls each; feasible:", sum(r["feasible"] for r in es))
PY
