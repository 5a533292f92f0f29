#!/bin/sh
# One machine: a parameter study as one `ase run` per case, N at a time (docs/scale-out.md).
#
#   examples/study/run_study.sh BASE_MODEL.json STUDY.json DIR [JOBS]
#
# Environment: ASE (the ase program, default `ase` on PATH), ASE_STUDY (default `ase_study`),
# RUNNER=xargs (default) or RUNNER=parallel (GNU parallel). JOBS defaults to the number of
# processors; each `ase run` gets --threads 1, so JOBS cases fill JOBS cores. Every case
# writes DIR/results/<id>.json, its exit code to DIR/results/<id>.rc and its standard error
# to DIR/logs/<id>.log; a case that fails does not stop the others. The merge's exit code is
# 0 when every case has a result (whatever its exit code, recorded in the merged files), 4
# when some case has none.
set -eu
if [ $# -lt 3 ]; then
  echo "usage: $0 BASE_MODEL.json STUDY.json DIR [JOBS]" >&2
  exit 2
fi
base=$1 study=$2 dir=$3
jobs=${4:-$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo 2)}
ASE=${ASE:-ase}
ASE_STUDY=${ASE_STUDY:-ase_study}
RUNNER=${RUNNER:-xargs}
mkdir -p "$dir/cases" "$dir/results" "$dir/logs"
"$ASE_STUDY" generate "$base" "$study" "$dir"
export ASE dir
# one case: MODEL -> results/<id>.json, .rc, logs/<id>.log
one_case='id=$(basename "$1" .json); "$ASE" run "$1" -o "$dir/results/$id.json" --quiet --threads 1 2>"$dir/logs/$id.log"; echo $? >"$dir/results/$id.rc"'
case $RUNNER in
  xargs) xargs -P "$jobs" -n 1 sh -c "$one_case" sh <"$dir/cases.txt" ;;
  parallel) parallel -j "$jobs" sh -c "'$one_case'" sh :::: "$dir/cases.txt" ;;
  *) echo "$0: RUNNER must be xargs or parallel; found '$RUNNER'" >&2; exit 2 ;;
esac
"$ASE_STUDY" merge "$dir"
