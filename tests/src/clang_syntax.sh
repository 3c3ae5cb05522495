#!/usr/bin/env bash
# The library and its unit tests compile under clang too (CI builds with
# GCC): the public headers with -Wall -Wextra -Wpedantic -Werror, every
# tests/src/*.cpp syntax-checked (clang 14 rejected two C++20 forms GCC
# takes: a lambda capturing a structured binding, parenthesised aggregate
# initialisation). Usage: clang_syntax.sh CLANGXX SOURCE_DIR
set -uo pipefail
if [[ $# -ne 2 ]]; then
  echo "usage: clang_syntax.sh CLANGXX SOURCE_DIR" >&2
  exit 2
fi
cxx=$1 root=$2
fail=0
for h in qc/qc.hpp qc/batch.hpp; do
  if ! echo "#include \"$h\"" | "$cxx" -std=c++20 -fsyntax-only -Wall -Wextra -Wpedantic -Werror -I "$root/src" -x c++ -; then
    echo "clang_syntax: $h does not compile warning-free under $cxx" >&2
    fail=1
  fi
done
for f in "$root"/tests/src/*.cpp; do
  extra=()
  [[ $f == *nosse2_check.cpp ]] && extra=(-U__SSE2__)
  if ! "$cxx" -std=c++20 -fsyntax-only "${extra[@]}" -I "$root/src" -I "$root/tests/src" -I "$root" \
      -isystem /usr/include/eigen3 "$f"; then
    echo "clang_syntax: $f does not compile under $cxx" >&2
    fail=1
  fi
done
exit $fail
