#!/usr/bin/env bash
# A roadtrain sweep as a Slurm array job: array task K of N runs shard K/N of the sweep
# (`roadtrain sweep --shard K/N`, docs/sweeps.md); afterwards `bash sweep-array.sh merge`
# joins the shards into the sweep.csv one unsharded run writes, byte for byte.
#
#   sbatch --array=1-16 examples/slurm/sweep-array.sh        # 16 shards, one per task
#   sbatch --dependency=afterok:<jobid> --wrap "bash examples/slurm/sweep-array.sh merge"
#
# What to sweep comes from the environment (sbatch passes it on; defaults in brackets):
#   ROADTRAIN  the roadtrain binary [roadtrain on PATH]
#   VEHICLE    preset or vehicle file [ems-truck-dolly-semitrailer]
#   VARY       the --vary specs, space-separated [units.semitrailer.cog_x_m=5.5:7.5:0.01]
#   JOB        what each case runs [--manoeuvre pbs-lane-change]
#   OUT        the shards' shared directory [shards]
#
#SBATCH --job-name=roadtrain-sweep
#SBATCH --cpus-per-task=8
#SBATCH --mem-per-cpu=1G
#SBATCH --time=01:00:00
#SBATCH --output=roadtrain-sweep-%A_%a.out
set -euo pipefail

ROADTRAIN=${ROADTRAIN:-roadtrain}
VEHICLE=${VEHICLE:-ems-truck-dolly-semitrailer}
VARY=${VARY:-units.semitrailer.cog_x_m=5.5:7.5:0.01}
JOB=${JOB:---manoeuvre pbs-lane-change}
OUT=${OUT:-shards}

if [[ ${1:-} == merge ]]; then
  shopt -s nullglob
  shards=("$OUT"/sweep-shard-*-of-*.csv)
  if (( ${#shards[@]} == 0 )); then
    echo "error: no shards in $OUT/" >&2
    exit 1
  fi
  n=${shards[0]##*-of-}; n=${n%.csv}
  if (( ${#shards[@]} != n )); then
    echo "error: $OUT/ has ${#shards[@]} of the $n shards" >&2
    exit 1
  fi
  # The header once, then every shard's rows in case order; written whole, then renamed.
  { head -n 1 "${shards[0]}"
    tail -q -n +2 "${shards[@]}" | sort -t, -k1,1n; } > "$OUT/sweep.csv.part"
  mv "$OUT/sweep.csv.part" "$OUT/sweep.csv"
  echo "$OUT/sweep.csv: $(( $(wc -l < "$OUT/sweep.csv") - 1 )) cases from $n shards"
  exit 0
fi

K=${SLURM_ARRAY_TASK_ID:?run under sbatch --array=1-N (or set SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT)}
N=${SLURM_ARRAY_TASK_COUNT:?run under sbatch --array=1-N}
# One roadtrain per task, using the task's cores.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
mkdir -p "$OUT"
vary=()
for v in $VARY; do vary+=(--vary "$v"); done
# shellcheck disable=SC2086 # JOB is a list of arguments
"$ROADTRAIN" sweep "$VEHICLE" "${vary[@]}" $JOB --shard "$K/$N" --out "$OUT"
