#!/bin/sh
# Stage 5 (session 5, docs/training.md "The recipe"): the stage-4 weights trained further on
# the 320x240 and the 640x480 training sets together, so that the model learns the depth of
# both sizes (stage 5 of session 4, on 640x480 scenes alone, forgot the 320x240 one).
# Re-running resumes from the checkpoint.
# Usage: [LR=5e-4] [INIT_OPTIONS=...] [EPOCHS=6] [STOP_AFTER=N] sh docs/train_mixed.sh [PILESEG_BINARY] [DATASET_320] [DATASET_640] [BASE_WEIGHTS] [RUN_DIR]
# (docs/train_2h.sh runs it with LR=1e-3 INIT_OPTIONS="--fine 8" on stage 2's weights, and
# EPOCHS and STOP_AFTER to cut the run: --stop-after-epoch, then --resume with fewer epochs.)
# The datasets:
#   cargo run --release --example model_dataset -- /work/runs/ds_train 255 1 multi
#   pileseg generate --out /work/runs/ds_train_640 --scenes 400 --seed 1 --kind multi
# (Session 5 ran it with --data on one folder linking a_scene_* to the first set's scenes
# and b_scene_* to the second's: the same scenes in the same order as the two --data here.)
set -e
P=${1:-target/release/pileseg}
D1=${2:-/work/runs/ds_train}
D2=${3:-/work/runs/ds_train_640}
B=${4:-/work/runs/f2/fine.safetensors}
R=${5:-/work/runs/f4}
LR=${LR:-5e-4}
mkdir -p $R
# See docs/train_shipped.sh: keeping freed blocks makes training about 1.5x faster.
export MALLOC_MMAP_THRESHOLD_=33554432 MALLOC_TRIM_THRESHOLD_=4294967296 MALLOC_TOP_PAD_=268435456
if [ -f $R/mix.ckpt.safetensors ]; then START=--resume; else START="--init $B ${INIT_OPTIONS:-}"; fi
$P --quiet train --phase dual --lambda-contour 1 --lambda-mask 4 --boundary-weight 5 --lr $LR \
   --lr-schedule cosine --batch 4 --seed 1 --checkpoint-every 20 --data $D1 --data $D2 \
   --val-fraction 0.05 --epochs ${EPOCHS:-6} ${STOP_AFTER:+--stop-after-epoch $STOP_AFTER} $START --checkpoint $R/mix.ckpt.safetensors \
   --log $R/mix.log.jsonl --out $R/mix.safetensors
