#!/bin/sh
# The whole recipe in one script, sized for the 2-hour budget on 2 cores (docs/training.md,
# "The recipe"; research log, finding 31): stages 1-2 of docs/train_shipped.sh (32.5 min
# idle), the fine level added and trained with one click for 3 epochs on the 320x240 and
# 640x480 default sets (docs/train_mixed.sh, ~49 min idle), then the corrective-click,
# metric stage for one epoch on the five training sets (docs/train_corrections.sh, ~22 min
# idle): about 104 min on idle cores.
# Re-running resumes.
# Usage: sh docs/train_recipe.sh PILESEG_BINARY DATA_ROOT RUN_DIR
# DATA_ROOT holds ds_train, ds_train_640, V320, V640, V1280 (docs/training.md, "Datasets").
# The weights: RUN_DIR/corr.safetensors.
set -e
P=${1:?PILESEG_BINARY}
D=${2:?DATA_ROOT}
R=${3:?RUN_DIR}
STAGES=2 sh "$(dirname "$0")/train_shipped.sh" $P $D/ds_train $R
LR=1e-3 INIT_OPTIONS="--fine 8" EPOCHS=3 \
  sh "$(dirname "$0")/train_mixed.sh" $P $D/ds_train $D/ds_train_640 $R/dual.safetensors $R
EPOCHS=1 sh "$(dirname "$0")/train_corrections.sh" $P $R/mix.safetensors $D $R
