#!/bin/bash
# usage: long.sh RES TRAVEL_IN LENGTH_IN NAME [extra --set ...]
cd "$(dirname "$0")/../.."  # the repository root
r=$1; tr=$2; L=$3; name=$4; shift 4
fr=$(python3 -c "print(int(round($tr/0.005)))")   # one frame per 0.5 t0
hs=$(python3 -c "print(int(round($tr/0.06*400)))") # 400 rows per 6 t0, as the baseline
CUTBENCH_THREADS=1 PYTHONPATH=$PWD exec /work/main/.venv/bin/cutbench run ${SCENE:-baseline} --method sph --resolution $r --out ${OUT_ROOT:-/tmp/sph10}/$name --quiet --set 'effects.mass_scaling={factor = 25}' --set workpiece.length="$L in" --set process.travel="$tr in" --set outputs.frames=$fr --set outputs.history_samples=$hs "$@"
