#!/usr/bin/env bash
# Reproduce the forecasting table: every method x every dataset x 3 seeds, then evaluate.py.
#   scripts/reproduce_table.sh                      # the quick version: synthetic walkers only
#   DATASETS="synthetic_walks ntu posetrack" scripts/reproduce_table.sh   # with data/ntu, data/posetrack in place
# Environment: DATASETS, SEEDS (default 0,1,2), OUT (default outputs/table/<date>_<time>, new each time:
# a directory holds one run, so a second table goes elsewhere), EXTRA (more overrides).
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/_common.sh
. scripts/_common.sh
DATASETS=${DATASETS:-synthetic_walks}
SEEDS=${SEEDS:-0,1,2}
OUT=${OUT:-outputs/table/$(date +%Y-%m-%d_%H-%M-%S)}
EXTRA=${EXTRA:-}
METHODS=zero_velocity,constant_velocity,root_velocity,gru,dct_mlp,transformer_nogate,transformer

# one emotion network for every gated forecaster, trained on the synthetic emotional walkers:
# 3D for 3D data, on image-plane projections for 2D data (PoseTrack)
# shellcheck disable=SC2086
refuse_used_out "$OUT" $DATASETS
for data in $DATASETS; do
  if [ "$data" = posetrack ]; then ecn=ecn2d; ecn_data=synthetic_2d; else ecn=ecn; ecn_data=synthetic; fi
  if [ ! -f "$OUT/$ecn/export/ecn.pt" ]; then
    python train.py model=ecn_cpu data=$ecn_data hydra.run.dir="$OUT/$ecn" trainer.enable_progress_bar=false
  fi
  python train.py -m data="$data" model="$METHODS" seed="$SEEDS" ++model.ecn_path="$OUT/$ecn/export/ecn.pt" \
    hydra.sweep.dir="$OUT/$data" trainer.enable_progress_bar=false $EXTRA
done
runs=$(printf '%s,' $(for d in $DATASETS; do echo "$OUT/$d"; done))
python evaluate.py "runs=[${runs%,}]" hydra.run.dir="$OUT/evaluate"
echo "table: $OUT/evaluate/table.md"
