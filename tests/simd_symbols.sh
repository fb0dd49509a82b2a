#!/bin/bash
# The SIMD kernels' object files (compiled with AVX2 / AVX-512 flags: the
# fitness kernels simd_avx*.cpp, the smooth form's derivative kernels
# smooth_tangents_avx*.cpp) must not
# hand vector instructions to baseline code through the linker: an inline
# function that a SIMD file and another file both emit is one (weak) symbol,
# and the linker keeps one copy for every caller. For every weak symbol that
# one of them defines and any other object of the
# given archives (the other SIMD file too) defines, its copy must contain no VEX or
# EVEX instruction (a register %ymm/%zmm/%k, or a mnemonic starting with v).
# A symbol of the SIMD files alone is theirs (src/trajectory/simd_fitness_impl.hpp
# and src/trajectory/smooth_tangents_impl.hpp put their kernels, and xsimd, in
# namespaces of their own).
# usage: simd_symbols.sh ARCHIVE...   (the first holds the SIMD objects)
set -euo pipefail
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
i=0
for a in "$@"; do
  mkdir -p "$tmp/$i"
  a=$(realpath "$a")
  (cd "$tmp/$i" && ar x "$a")
  i=$((i + 1))
done
weak() { nm --defined-only "$1" | awk '$2 == "W" || $2 == "V" || $2 == "u" { print $3 }' | sort -u; }
simd=$(find "$tmp/0" -name '*_avx2.cpp.o' -o -name '*_avx512.cpp.o')
[ -n "$simd" ] || { echo "no SIMD object in $1"; exit 1; }
checked=0
bad=0
for o in $simd; do
  # Every other object, the other SIMD file's included.
  for f in $(find "$tmp" -name '*.o'); do [ "$f" = "$o" ] || weak "$f"; done | sort -u > "$tmp/others"
  weak "$o" > "$tmp/mine"
  for s in $(comm -12 "$tmp/mine" "$tmp/others"); do
    checked=$((checked + 1))
    objdump -d --no-show-raw-insn --disassemble="$s" "$o" > "$tmp/code"
    if grep -E '^\s+[0-9a-f]+:' "$tmp/code" | grep -E '%[yz]mm|%k[0-7]|:\s+v[a-z]' > /dev/null; then
      echo "$(basename "$o"): shared symbol with vector instructions: $(echo "$s" | c++filt)"
      bad=$((bad + 1))
    fi
  done
done
echo "$checked shared weak symbols checked in $(echo $simd | wc -w) SIMD objects, $bad with vector instructions"
[ "$bad" -eq 0 ]
