#!/bin/sh
# Stage 4 of the five-stage recipe (docs/training.md, "Other scripts and diagnostics";
# docs/research-log.md, 2026-12-15, findings 15-16): a fine level of 8 channels added to
# trained weights, the whole model then trained at 320x256 with border weights on the mask
# term.
# Re-running resumes from the checkpoint.
# Usage: sh docs/train_fine.sh PILESEG_BINARY DATASET BASE_WEIGHTS RUN_DIR
# DATASET is the 320x240 training set; BASE_WEIGHTS stage 3's (RUN_DIR/ext.safetensors of
# docs/train_shipped.sh).
set -e
P=${1:?PILESEG_BINARY}
D=${2:?DATASET}
B=${3:?BASE_WEIGHTS}
R=${4:?RUN_DIR}
mkdir -p $R
# See docs/train_shipped.sh: keeping freed blocks makes training about 1.5x faster.
export MALLOC_MMAP_THRESHOLD_=33554432 MALLOC_TRIM_THRESHOLD_=4294967296 MALLOC_TOP_PAD_=268435456
# 4a: five epochs of a run planned for 15 (the learning rate follows that cosine) ...
if [ ! -f $R/fine_a.done ]; then
  if [ -f $R/fine.ckpt.safetensors ]; then START=--resume; else START="--init $B --fine 8"; fi
  $P --quiet train --phase dual --lambda-contour 1 --lambda-mask 4 --boundary-weight 5 --lr 1e-3 \
     --lr-schedule cosine --batch 4 --seed 1 --checkpoint-every 20 --data $D --val-fraction 0.05 \
     --epochs 15 --stop-after-epoch 5 $START --checkpoint $R/fine.ckpt.safetensors \
     --log $R/fine.log.jsonl --out $R/fine.safetensors
  touch $R/fine_a.done
fi
# 4b: ... then cut to 13 epochs in all, which compresses the rest of the decay.
$P --quiet train --resume --epochs 13 --data $D --val-fraction 0.05 \
   --checkpoint $R/fine.ckpt.safetensors --log $R/fine.log.jsonl --out $R/fine.safetensors
