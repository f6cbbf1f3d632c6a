#!/bin/sh
# The mixed stage (docs/training.md, "The recipe"): trained weights trained further on the
# 320x240 and the 640x480 training sets together, so that the model learns the depth of
# both sizes (on 640x480 scenes alone, docs/train_fine640.sh, it forgot the 320x240 one).
# Re-running resumes from the checkpoint.
# Usage: [LR=5e-4] [INIT_OPTIONS=...] [EPOCHS=6] [STOP_AFTER=N] sh docs/train_mixed.sh
#          PILESEG_BINARY DATASET_320 DATASET_640 BASE_WEIGHTS RUN_DIR
# (docs/train_2h.sh runs it with LR=1e-3 INIT_OPTIONS="--fine 8" on stage 2's weights; the
# defaults are the five-stage recipe's stage 5, on stage 4's weights. EPOCHS and STOP_AFTER
# cut a run: --stop-after-epoch, then --resume with fewer epochs.)
# The datasets (docs/training.md, "Datasets"):
#   target/release/examples/model_dataset DATASET_320 255 1 multi
#   pileseg generate --out DATASET_640 --scenes 600 --seed 1 --kind multi
# (the five-stage recipe used --scenes 400; its run of 2026-12-15 passed one --data, a
# folder linking a_scene_* to the first set's scenes and b_scene_* to the second's: the same
# scenes in the same order as the two --data here.)
set -e
P=${1:?PILESEG_BINARY}
D1=${2:?DATASET_320}
D2=${3:?DATASET_640}
B=${4:?BASE_WEIGHTS}
R=${5:?RUN_DIR}
LR=${LR:-5e-4}
mkdir -p $R
# See docs/train_shipped.sh: keeping freed blocks makes training about 1.5x faster.
export MALLOC_MMAP_THRESHOLD_=33554432 MALLOC_TRIM_THRESHOLD_=4294967296 MALLOC_TOP_PAD_=268435456
if [ -f $R/mix.ckpt.safetensors ]; then START=--resume; else START="--init $B ${INIT_OPTIONS:-}"; fi
$P --quiet train --phase dual --lambda-contour 1 --lambda-mask 4 --boundary-weight 5 --lr $LR \
   --lr-schedule cosine --batch 4 --seed 1 --checkpoint-every 20 --data $D1 --data $D2 \
   --val-fraction 0.05 --epochs ${EPOCHS:-6} ${STOP_AFTER:+--stop-after-epoch $STOP_AFTER} $START --checkpoint $R/mix.ckpt.safetensors \
   --log $R/mix.log.jsonl --out $R/mix.safetensors
