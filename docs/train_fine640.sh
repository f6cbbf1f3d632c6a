#!/bin/sh
# An experiment (docs/research-log.md, 2026-12-15, finding 19): stage 4's weights trained
# further on 640x480 scenes alone, the size of the default held-out sets. It gained there
# but lost the 320x240 set; docs/train_mixed.sh, on both sizes, replaced it.
# Re-running resumes from the checkpoint.
# Usage: sh docs/train_fine640.sh PILESEG_BINARY DATASET BASE_WEIGHTS RUN_DIR
# The dataset: pileseg generate --out DATASET --scenes 400 --seed 1 --kind multi
set -e
P=${1:?PILESEG_BINARY}
D=${2:?DATASET}
B=${3:?BASE_WEIGHTS}
R=${4:?RUN_DIR}
mkdir -p $R
# See docs/train_shipped.sh: keeping freed blocks makes training about 1.5x faster.
export MALLOC_MMAP_THRESHOLD_=33554432 MALLOC_TRIM_THRESHOLD_=4294967296 MALLOC_TOP_PAD_=268435456
if [ -f $R/fine640.ckpt.safetensors ]; then START=--resume; else START="--init $B"; fi
$P --quiet train --phase dual --lambda-contour 1 --lambda-mask 4 --boundary-weight 5 --lr 5e-4 \
   --lr-schedule cosine --batch 4 --seed 1 --checkpoint-every 20 --data $D --val-fraction 0.05 \
   --epochs 10 $START --checkpoint $R/fine640.ckpt.safetensors --log $R/fine640.log.jsonl \
   --out $R/fine640.safetensors
