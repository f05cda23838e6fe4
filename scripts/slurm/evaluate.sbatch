#!/usr/bin/env bash
# Slurm array job: a synthetic evaluation run (docs/evaluation.md), e.g. the noiseless checks of
# issue 4 or the degenerate-configuration comparison of issue 7, one scene shard per task.
#
#   SOLVERS=fguv0 SIGMAS=0 OUT=runs/fguv0-general sbatch --array=0-49 scripts/slurm/evaluate.sbatch
#   SOLVERS=ffuv0,fguvs,kruppa8,kruppa7,kruppa6 SIGMAS=0 LAYOUT=degenerate \
#       OUT=runs/degenerate sbatch --array=0-199 scripts/slurm/evaluate.sbatch
#   SOLVERS=fguv0,fguv0+second-pass SIGMAS=0,0.5,1,2 OUT=runs/passes sbatch --array=0-99 scripts/slurm/evaluate.sbatch
#
# Task i of n computes the scenes j ≡ i (mod n) into the run directory $OUT: one file per solver
# and scene, written atomically as each is done, so a requeued or preempted task resumes where
# it stopped (losing the units in flight) and a rerun of the whole array computes only what is
# missing. The task that finds every unit done writes the report (evaluation.csv, the SVG
# figures) and prints the summary to its log. Tasks that end while others still run leave the
# report to them, so when the array is over run the same script once as a single task,
#   SOLVERS=… OUT=… SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_TASK_COUNT=1 bash scripts/slurm/evaluate.sbatch
# which computes whatever is still missing and writes the report. Cost per unit: one full solve per noise level,
# about 20 CPU-s for fguv0 and 2 CPU-min for ffuv0 (docs/cluster.md §Synthetic evaluations).
#SBATCH --job-name=autocal-evaluate
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --output=autocal-evaluate-%A_%a.log
set -euo pipefail

cd "${SLURM_SUBMIT_DIR:-.}"
: "${SOLVERS:?set SOLVERS, e.g. SOLVERS=fguv0 or SOLVERS=fguv0,kruppa8}"
OUT=${OUT:-target/evaluation}
args=(--solver "$SOLVERS" --scenes "${SCENES:-1000}" --seed "${SEED:-0}"
    --layout "${LAYOUT:-general}" --out "$OUT"
    --shard "${SLURM_ARRAY_TASK_ID:-0}/${SLURM_ARRAY_TASK_COUNT:-1}")
[ -n "${SIGMAS:-}" ] && args+=(--sigma "$SIGMAS")
[ -n "${COMMON_INTRINSICS:-}" ] && args+=(--common-intrinsics)

# One unit at a time per task: the solves are the parallel work, spread over the array.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
cargo build --release -p xtask
exec target/release/xtask evaluate "${args[@]}"
