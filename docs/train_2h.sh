#!/bin/sh
# The recipe of the shipped weights, sized for the issue's 2-hour budget (docs/training.md,
# "The recipe"): stages 1-2 of docs/train_shipped.sh (27 min), then a fine level added to
# stage 2's weights and trained on the 320x240 and 640x480 sets together (docs/train_mixed.sh,
# about 80 min). The mixed stage runs 2 epochs of a 6-epoch cosine decay, is then cut to 5
# epochs in all (the rest of the decay compressed: session 7 cut it so that the run would fit
# 2 hours on a slower machine), and is then resumed to 6 epochs: a 6th epoch on the tail of a
# 6-epoch decay (session 8, docs/training.md finding 25). About 109 min in all on session 8's
# machine. Re-running resumes.
# Usage: sh docs/train_2h.sh [PILESEG_BINARY] [DATASET_320] [DATASET_640] [RUN_DIR]
set -e
P=${1:-target/release/pileseg}
D1=${2:-/work/runs/ds_train}
D2=${3:-/work/runs/ds_train_640}
R=${4:-/work/runs/r2h}
STAGES=2 sh "$(dirname "$0")/train_shipped.sh" $P $D1 $R
if [ ! -f $R/mix_a.done ]; then
  LR=1e-3 INIT_OPTIONS="--fine 8" EPOCHS=6 STOP_AFTER=2 \
    sh "$(dirname "$0")/train_mixed.sh" $P $D1 $D2 $R/dual.safetensors $R
  touch $R/mix_a.done
fi
if [ ! -f $R/mix_b.done ]; then
  EPOCHS=5 sh "$(dirname "$0")/train_mixed.sh" $P $D1 $D2 $R/dual.safetensors $R
  touch $R/mix_b.done
fi
EPOCHS=6 sh "$(dirname "$0")/train_mixed.sh" $P $D1 $D2 $R/dual.safetensors $R
