#!/usr/bin/env bash
# Runs the benchmarks (Google Benchmark, JSON output) and prints the tables of
# docs/performance.md: one Markdown table per benchmark program, every row with the
# ratios the program measures against its baseline in the same run (Google Benchmark
# user counters such as `ours/slicot`, `eig_over_sweep`, `ratio_vs_double`), headed by
# the date, the commit, the compiler and the machine's load average.
#
# usage: bench/performance.sh [--build DIR] [--out DIR] [--no-build] [--repetitions N]
#                             [--compile-cost] [BENCH[:FILTER] ...]
#   BENCH          a program of bench/ without the prefix (lyapunov, rfa, dual, margins, flutter,
#                  pk, large, analysis, statespace); FILTER a --benchmark_filter regex.
#                  Default: every program, with the filters of docs/performance.md.
#   --build DIR    the build directory of the bench preset (default build/bench; configured and
#                  built with `cmake --preset bench` and `cmake --build DIR --target bench_<name>`
#                  unless --no-build)
#   --out DIR      where the JSON files and tables.md go (default DIR/performance)
#   --repetitions N  Google Benchmark repetitions (default 1; the tables show the mean)
#   --compile-cost also run bench/compile_cost/compile_cost.sh --quick --no-demo --no-clang
#                  (the two compile-cost bars of docs/performance.md) and append its table
#
# Times are the benchmarks' CPU times (thread CPU time where a benchmark asks for it), which a
# loaded machine disturbs far less than wall-clock time; the ratios interleave both sides in
# one loop. Run it on a quiet machine all the same, and say the load when you quote it.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
build="$root/build/bench"
out=""
do_build=1
reps=1
compile_cost=0
benches=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift ;;
    --build=*) build="${1#--build=}" ;;
    --out) out="$2"; shift ;;
    --out=*) out="${1#--out=}" ;;
    --no-build) do_build=0 ;;
    --repetitions) reps="$2"; shift ;;
    --repetitions=*) reps="${1#--repetitions=}" ;;
    --compile-cost) compile_cost=1 ;;
    -h|--help) sed -n '2,25p' "$0"; exit 0 ;;
    -*) echo "performance.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) benches+=("$1") ;;
  esac
  shift
done
[ -n "$out" ] || out="$build/performance"
if [ ${#benches[@]} -eq 0 ]; then
  # the rows of docs/performance.md; the heavy baselines (p-k at 80+ modes, the large plant
  # at 200 velocities) are left to an explicit filter
  benches=("lyapunov:BM_Ratio|BM_Backends|BM_Output|BM_Reuse" "rfa" "dual" "margins" "flutter"
           "pk" "large" "analysis" "statespace")
fi
python="${PYTHON:-/usr/bin/python3}"
command -v "$python" >/dev/null 2>&1 || python=python3
mkdir -p "$out"

if [ "$do_build" = 1 ] && [ ! -f "$build/CMakeCache.txt" ]; then
  (cd "$root" && cmake --preset bench >/dev/null)
fi
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"  # both sides of the SB03MD / dgeev ratios on one thread
jsons=()
for b in "${benches[@]}"; do
  name="${b%%:*}"
  filter=""
  [ "$name" = "$b" ] || filter="${b#*:}"
  exe="$build/bench/bench_$name"
  if [ "$do_build" = 1 ]; then
    cmake --build "$build" --target "bench_$name" >/dev/null
  fi
  [ -x "$exe" ] || { echo "performance.sh: $exe is not built (drop --no-build, or build bench_$name)" >&2; exit 1; }
  json="$out/bench_$name.json"
  args=(--benchmark_format=console --benchmark_out="$json" --benchmark_out_format=json
        --benchmark_repetitions="$reps")
  [ -z "$filter" ] || args+=(--benchmark_filter="$filter")
  [ "$reps" -le 1 ] || args+=(--benchmark_report_aggregates_only=true)
  echo "performance.sh: bench_$name ${filter:+(filter $filter)}" >&2
  echo "OPENBLAS_NUM_THREADS=$OPENBLAS_NUM_THREADS bench/bench_$name${filter:+ --benchmark_filter='$filter'}" \
       "--benchmark_repetitions=$reps" >"$out/bench_$name.cmd"
  "$exe" "${args[@]}" >&2
  jsons+=("$json")
done

cc_table=""
if [ "$compile_cost" = 1 ]; then
  cc_table="$out/compile_cost.txt"
  "$here/compile_cost/compile_cost.sh" --quick --no-demo --no-clang >"$cc_table"
fi

commit="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
"$python" "$here/performance_tables.py" --commit "$commit" ${cc_table:+--compile-cost "$cc_table"} "${jsons[@]}" \
  >"$out/tables.md"
cat "$out/tables.md"
echo "performance.sh: tables in $out/tables.md, JSON in $out/" >&2
