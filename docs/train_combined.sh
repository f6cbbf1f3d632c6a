#!/bin/sh
# An experiment for a recipe within 2 hours (docs/research-log.md, 2026-12-22, finding 28):
# stages 1-2 of docs/train_shipped.sh, then ONE stage that adds the fine level and the
# corrective-click inputs to stage 2's weights at once and trains them with simulated
# corrections on the five training sets of docs/train_corrections.sh (EPOCHS, default 2,
# of one cosine decay). It replaces the mixed stage and the corrections stage of the
# shipped recipe (169 min): 102 min in all on 2 cores beside dataset generation, builds
# and a CI run; about 77 min on idle cores. Not the shipped weights: one click on the
# default setup lost 1.4 points of IoU (finding 28).
# Re-running resumes.
# Usage: sh docs/train_combined.sh PILESEG_BINARY DATA_ROOT RUN_DIR
# DATA_ROOT holds ds_train, ds_train_640, V320, V640, V1280 (docs/training.md, "Datasets").
set -e
P=${1:?PILESEG_BINARY}
D=${2:?DATA_ROOT}
R=${3:?RUN_DIR}
STAGES=2 sh "$(dirname "$0")/train_shipped.sh" $P $D/ds_train $R
LR=1e-3 INIT_OPTIONS="--fine 8" EPOCHS=${EPOCHS:-2} \
  sh "$(dirname "$0")/train_corrections.sh" $P $R/dual.safetensors $D $R
