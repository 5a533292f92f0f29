#!/usr/bin/env bash
# Compile-cost benchmark of ase (numbers in docs/performance.md, "Compile cost").
#
# Times the compile (-c at -O1, one process at a time) with g++ and clang of
#   (a) every public header alone, (b) the umbrella <ase/ase.hpp>, header-only and compiled mode,
#   (c) the README's first program and (d) the demo, header-only and compiled mode,
# and prints each as a ratio to a reference translation unit:
#   headers and umbrella : ref_eigen_dense.cpp  (#include <Eigen/Dense>, nothing called)
#   JSON headers         : ref_eigen_json.cpp   (<Eigen/Dense> and <nlohmann/json.hpp>)
#   first program        : ref_first_program.cpp (the Eigen decompositions and products the first
#                          program's call graph instantiates, called directly)
#   demo                 : ref_demo.cpp          (the same for the demo)
#
# usage: bench/compile_cost/compile_cost.sh [--quick] [--no-demo] [--compiled-only] [--no-clang] [--cxx g++] [--clang clang++-14]
#   --quick          skip (a), the per-header rows
#   --no-demo        skip (d), the demo rows (the header-only demo alone takes minutes of g++)
#   --compiled-only  skip the header-only rows of (b)-(d) and of the JSON headers (together
#                    about ten CPU minutes of g++; header-only is opt-in, not a bar)
# Compiled-mode rows compile with -DASE_COMPILED=1 (what target ase::compiled adds); the library's
# own objects are not part of a user's edit-compile cycle and are not timed here.
# Times are CPU seconds (user + system) of one compiler process, which a loaded machine
# disturbs far less than wall-clock time; run it on a quiet machine all the same.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cxx=g++
clang=clang++-14
quick=0
demo=1
header_only=1
for a in "$@"; do
  case "$a" in
    --quick) quick=1 ;;
    --no-demo) demo=0 ;;
    --compiled-only) header_only=0 ;;
    --no-clang) clang="" ;;
    --cxx=*) cxx="${a#--cxx=}" ;;
    --clang=*) clang="${a#--clang=}" ;;
    *) echo "usage: $0 [--quick] [--no-demo] [--compiled-only] [--no-clang] [--cxx=g++] [--clang=clang++-14]" >&2; exit 2 ;;
  esac
done
if [ -n "$clang" ] && ! command -v "$clang" >/dev/null 2>&1; then clang=""; fi
eigen_inc=""
for d in /usr/include/eigen3 /usr/local/include/eigen3; do [ -d "$d" ] && eigen_inc="$d" && break; done
[ -n "$eigen_inc" ] || { echo "compile_cost: Eigen 3.4 headers not found (looked in /usr/include/eigen3, /usr/local/include/eigen3)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# time_tu COMPILER FILE [EXTRA FLAGS...] -> prints "seconds peak_MB"
time_tu() {
  local c="$1" f="$2"; shift 2
  if ! /usr/bin/time -o "$tmp/time" -f "%U %S %M" "$c" -std=c++17 -O1 -w -I "$root/include" -isystem "$eigen_inc" \
         "$@" -c "$f" -o "$tmp/out.o" 2>"$tmp/err"; then
    echo "compile_cost: $c failed on $f:" >&2; cat "$tmp/err" >&2; exit 1
  fi
  local u sy kb
  read -r u sy kb <"$tmp/time"
  echo "$(echo "$u + $sy" | bc -l) $((kb / 1024))"
}
header_tu() {  # header -> TU path
  local h="$1" id
  id="$(echo "$h" | tr '/.' '__')"
  printf '#include <%s>\nint main() { return 0; }\n' "$h" >"$tmp/$id.cpp"
  echo "$tmp/$id.cpp"
}

printf '%-44s %9s %7s %7s' "translation unit" "g++ cpu s" "MB" "ratio"
[ -n "$clang" ] && printf ' %9s %7s' "clang cpu s" "ratio"
printf '   reference\n'
row() {  # name file ref_g ref_c reference-name [flags...]
  local name="$1" f="$2" rg="$3" rc="$4" rname="$5"; shift 5
  local g gm
  read -r g gm <<<"$(time_tu "$cxx" "$f" "$@")"
  printf '%-44s %9.2f %7d %7.2f' "$name" "$g" "$gm" "$(echo "$g / $rg" | bc -l)"
  if [ -n "$clang" ]; then
    local c cm
    read -r c cm <<<"$(time_tu "$clang" "$f" "$@")"
    printf ' %9.2f %7.2f' "$c" "$(echo "$c / $rc" | bc -l)"
  fi
  printf '   %s\n' "$rname"
}
ref() {  # file -> "g clang"
  local g gm c=1 cm
  read -r g gm <<<"$(time_tu "$cxx" "$1")"
  if [ -n "$clang" ]; then read -r c cm <<<"$(time_tu "$clang" "$1")"; fi
  echo "$g $c"
}

read -r eg ec <<<"$(ref "$here/ref_eigen_dense.cpp")"
row "reference: <Eigen/Dense>" "$here/ref_eigen_dense.cpp" "$eg" "$ec" "Eigen/Dense"
if [ "$quick" = 0 ]; then
  while read -r h; do
    case "$h" in ase/io/*) [ -f /usr/include/nlohmann/json.hpp ] || continue ;; esac
    row "$h" "$(header_tu "$h")" "$eg" "$ec" "Eigen/Dense"
  done < <(cd "$root/include" && find ase -name '*.hpp' | sort)
fi
if [ "$header_only" = 1 ]; then
  row "ase/ase.hpp (umbrella)" "$(header_tu ase/ase.hpp)" "$eg" "$ec" "Eigen/Dense"
fi
# what a user of ase::compiled includes: the declarations of the double-only code, the templates
row "ase/ase.hpp (umbrella, compiled mode)" "$(header_tu ase/ase.hpp)" "$eg" "$ec" "Eigen/Dense" -DASE_COMPILED=1

# The JSON headers (ase::io and the results writer) against <Eigen/Dense> + nlohmann/json.
if [ -f /usr/include/nlohmann/json.hpp ]; then
  read -r jg jc <<<"$(ref "$here/ref_eigen_json.cpp")"
  row "reference: <Eigen/Dense> + nlohmann/json" "$here/ref_eigen_json.cpp" "$jg" "$jc" "itself"
  for h in ase/io/model.hpp ase/io/results_json.hpp ase/io.hpp; do
    if [ "$header_only" = 1 ]; then row "$h" "$(header_tu "$h")" "$jg" "$jc" "Eigen/Dense + json"; fi
    row "$h (compiled mode)" "$(header_tu "$h")" "$jg" "$jc" "Eigen/Dense + json" -DASE_COMPILED=1
  done
fi

read -r fg fc <<<"$(ref "$here/ref_first_program.cpp")"
row "reference: first program's Eigen" "$here/ref_first_program.cpp" "$fg" "$fc" "itself"
if [ "$header_only" = 1 ]; then
  row "README first program (header-only)" "$root/examples/example_first_program.cpp" "$fg" "$fc" "first program's Eigen"
fi
row "README first program (compiled mode)" "$root/examples/example_first_program.cpp" "$fg" "$fc" "first program's Eigen" -DASE_COMPILED=1

[ "$demo" = 1 ] || exit 0
read -r dg dc <<<"$(ref "$here/ref_demo.cpp")"
row "reference: demo's Eigen" "$here/ref_demo.cpp" "$dg" "$dc" "itself"
if [ "$header_only" = 1 ]; then
  row "demo (header-only)" "$root/examples/demo.cpp" "$dg" "$dc" "demo's Eigen"
fi
row "demo (compiled mode)" "$root/examples/demo.cpp" "$dg" "$dc" "demo's Eigen" -DASE_COMPILED=1
