#!/bin/sh
# A recipe sized for the issue's 2-hour budget (docs/training.md, "The 2-hour budget"):
# stages 1-2 of docs/train_shipped.sh (27 min), then the fine level added to stage 2's
# weights and trained on the 320x240 and 640x480 sets together (docs/train_mixed.sh,
# 6 epochs, about 90 min), skipping stages 3 and 4. Re-running resumes from the checkpoints.
# Usage: sh docs/train_2h.sh [PILESEG_BINARY] [DATASET_320] [DATASET_640] [RUN_DIR]
set -e
P=${1:-target/release/pileseg}
D1=${2:-/work/runs/ds_train}
D2=${3:-/work/runs/ds_train_640}
R=${4:-/work/runs/r2h}
STAGES=2 sh "$(dirname "$0")/train_shipped.sh" $P $D1 $R
LR=1e-3 INIT_OPTIONS="--fine 8" sh "$(dirname "$0")/train_mixed.sh" $P $D1 $D2 $R/dual.safetensors $R
