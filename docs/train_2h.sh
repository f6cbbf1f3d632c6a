#!/bin/sh
# The one-click base of the shipped weights, sized for a 2-hour budget on 2 cores
# (docs/training.md, "The recipe"): stages 1-2 of docs/train_shipped.sh (32.5 min), then
# a fine level added to stage 2's weights and trained for 5 epochs of one cosine decay on
# the 320x240 set and the 600-scene 640x480 set together (docs/train_mixed.sh, 81.7 min,
# its first two epochs slowed by builds beside it). About 114 min in all.
# docs/train_corrections.sh goes on from its weights.
# Re-running resumes; on a finished run it trains nothing and writes the same weights.
# Usage: sh docs/train_2h.sh PILESEG_BINARY DATASET_320 DATASET_640 RUN_DIR
# The datasets (docs/training.md, "Datasets"):
#   target/release/examples/model_dataset DATASET_320 255 1 multi
#   pileseg generate --out DATASET_640 --scenes 600 --seed 1 --kind multi
set -e
P=${1:?PILESEG_BINARY}
D1=${2:?DATASET_320}
D2=${3:?DATASET_640}
R=${4:?RUN_DIR}
STAGES=2 sh "$(dirname "$0")/train_shipped.sh" $P $D1 $R
LR=1e-3 INIT_OPTIONS="--fine 8" EPOCHS=5 \
  sh "$(dirname "$0")/train_mixed.sh" $P $D1 $D2 $R/dual.safetensors $R
