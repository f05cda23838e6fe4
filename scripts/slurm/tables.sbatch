#!/usr/bin/env bash
# Slurm array job: the certified solution counts of every minimal class (Tables 1, 4, 5).
#
#   sbatch --array=0-99 scripts/slurm/tables.sbatch            # 100 shards, all tables
#   PARAM=K PRIOR=fguvs sbatch --array=0-499 scripts/slurm/tables.sbatch
#   TRACE=depth CERTIFY_ROUNDS=6 RETRY=1 TABLE=1 VIEWS=2 sbatch --array=0-19 scripts/slurm/tables.sbatch
#
# Each array task runs shard ${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}. Shards are
# independent and deterministic; results are one JSON file per class under $OUT, written
# atomically, and a class in flight checkpoints to class_NNNNN.partial.ron after every batch
# that found solutions, so a requeued or preempted task resumes where it stopped (losing at
# most one batch). With TRACE (the --trace-on slice: intrinsics, depth, all or indices) each
# class is certified by the trace test and saves class_NNNNN.certify.ron after every loop, so a
# requeued task goes on exactly where it stopped; RETRY=1 redoes uncertified classes (continuing
# them from class_NNNNN.continue.ron when CERTIFY_ROUNDS is above the rounds they ran).
# The log gets one progress line per class per minute. Merge afterwards with
#   cargo xtask tables --merge "$OUT" --format markdown
# See docs/cluster.md for the cost of each row.
#SBATCH --job-name=autocal-tables
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --output=autocal-tables-%A_%a.log
set -euo pipefail

cd "${SLURM_SUBMIT_DIR:-.}"
OUT=${OUT:-docs/tables/results}
SEED=${SEED:-1}
args=(--counts --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" --out "$OUT" --seed "$SEED")
[ -n "${PARAM:-}" ] && args+=(--param "$PARAM")
[ -n "${PRIOR:-}" ] && args+=(--prior "$PRIOR")
[ -n "${VIEWS:-}" ] && args+=(--views "$VIEWS")
[ -n "${TABLE:-}" ] && args+=(--table "$TABLE")
[ -n "${TRACE:-}" ] && args+=(--trace --trace-on "$TRACE")
[ -n "${CERTIFY_ROUNDS:-}" ] && args+=(--certify-rounds "$CERTIFY_ROUNDS")
[ -n "${RETRY:-}" ] && args+=(--retry-uncertified)

# Build once per node (cargo's lock serialises concurrent builds in one target directory).
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-4}
cargo build --release -p xtask
exec target/release/xtask tables "${args[@]}"
