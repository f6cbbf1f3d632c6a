#!/bin/sh
# An experiment for a recipe within 2 hours (docs/research-log.md, 2026-12-22, finding 31):
# the shipped recipe with its mixed stage cut from 5 epochs to 3 and its corrective stage
# run for one whole epoch: stages 1-2 of docs/train_shipped.sh (32.5 min idle), the fine
# level added and trained with one click for 3 epochs on the 320x240 and 640x480 default
# sets (docs/train_mixed.sh), then the corrective-click, metric stage for one epoch on the
# five training sets (docs/train_corrections.sh): about 97 min on idle cores (158 min here
# beside other work). Not the shipped weights: one click on the default setup within
# 0.005 IoU of them, corrections weaker (finding 31).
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
