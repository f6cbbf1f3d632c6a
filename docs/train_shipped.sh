#!/bin/sh
# The shipped-weights run (docs/training.md). Re-running resumes from the checkpoints.
# Usage: sh docs/train_shipped.sh [PILESEG_BINARY] [DATASET] [RUN_DIR]
set -e
P=${1:-/work/runs/pileseg_train}
D=${2:-/work/runs/ds_train}
R=${3:-/work/runs/v3}
mkdir -p $R
# glibc returns large freed blocks to the OS and faults them back in on every step; keeping
# them makes training about 1.5x faster (see docs/training.md).
export MALLOC_MMAP_THRESHOLD_=33554432 MALLOC_TRIM_THRESHOLD_=4294967296 MALLOC_TOP_PAD_=268435456
COMMON="--data $D --val-fraction 0.05 --lr 3e-3 --lr-schedule cosine --batch 4 --seed 1 --checkpoint-every 20"
if [ ! -f $R/contours.safetensors ]; then
  if [ -f $R/contours.ckpt.safetensors ]; then RES=--resume; else RES=; fi
  $P --quiet train $COMMON --phase contours --click disk --epochs 2 \
     --checkpoint $R/contours.ckpt.safetensors --log $R/contours.log.jsonl --out $R/contours.safetensors $RES
fi
if [ -f $R/dual.ckpt.safetensors ]; then RES=--resume; else RES="--init $R/contours.safetensors"; fi
$P --quiet train $COMMON --phase dual --lambda-contour 1 --epochs 12 \
   --checkpoint $R/dual.ckpt.safetensors --log $R/dual.log.jsonl --out $R/dual.safetensors $RES
