#!/bin/sh
# Stages 1-3 of the coarse model (docs/training.md, "The recipe"). Re-running resumes from
# the checkpoints.
# Usage: [STAGES=2] sh docs/train_shipped.sh PILESEG_BINARY DATASET RUN_DIR [NEW_MODEL_OPTIONS]
# DATASET is the 320x240 training set (docs/training.md, "Datasets"):
#   target/release/examples/model_dataset DATASET 255 1 multi
# NEW_MODEL_OPTIONS (e.g. "--blocks 2") are added to stage 1's and so change the architecture.
set -e
P=${1:?PILESEG_BINARY}
D=${2:?DATASET}
R=${3:?RUN_DIR}
X=${4:-}
mkdir -p $R
# glibc returns large freed blocks to the OS and faults them back in on every step; keeping
# them makes training about 1.5x faster (docs/research-log.md, finding 5).
export MALLOC_MMAP_THRESHOLD_=33554432 MALLOC_TRIM_THRESHOLD_=4294967296 MALLOC_TOP_PAD_=268435456
# The default architecture: 160x128, widths 16,32,48,64,64, disk click encoding.
COMMON="--lr 3e-3 --lr-schedule cosine --batch 4 --seed 1 --checkpoint-every 20 --phase dual --lambda-contour 1"
# Stage 1, the warm-up: the first 60 scenes (54 train, 6 validate), 6 epochs from scratch.
# This is tools/ablation_real.sh's dual_l1_disk_w5 variant.
if [ ! -f $R/warmup.safetensors ]; then
  if [ -f $R/warmup.ckpt.safetensors ]; then RES=--resume; else RES=; fi
  $P --quiet train $COMMON --data $D --max-scenes 60 --val-fraction 0.1 --epochs 6 \
     --widths 16,32,48,64,64 --size 160x128 --click disk $X \
     --checkpoint $R/warmup.ckpt.safetensors --log $R/warmup.log.jsonl --out $R/warmup.safetensors $RES
fi
# Stage 2: every scene (242 train, 13 validate), 10 epochs, with mask pixels weighted 4 (the
# paper: 1). A head trained with weight 1 was under-confident: the four-level weights of
# 2026-12-14 scored IoU 0.83 cut at 0.5 but 0.80 at 0.8. Weight 4 moves the calibrated 0.5
# to 0.8 (docs/research-log.md, 2026-12-14).
if [ -f $R/dual.ckpt.safetensors ]; then RES=--resume; else RES="--init $R/warmup.safetensors"; fi
$P --quiet train $COMMON --lambda-mask 4 --data $D --val-fraction 0.05 --epochs 10 \
   --checkpoint $R/dual.ckpt.safetensors --log $R/dual.log.jsonl --out $R/dual.safetensors $RES
# STAGES=2 stops here (docs/train_2h.sh goes on from stage 2's weights).
if [ "${STAGES:-3}" -lt 3 ]; then exit 0; fi
# Stage 3, the extension: stage 2's run resumed with 24 epochs in all (the cosine decay is
# stretched over the rest), from a copy of its checkpoint so that stage 2's weights stay.
if [ ! -f $R/ext.ckpt.safetensors ]; then cp $R/dual.ckpt.safetensors $R/ext.ckpt.safetensors; fi
$P --quiet train --resume --epochs 24 --data $D --val-fraction 0.05 \
   --checkpoint $R/ext.ckpt.safetensors --log $R/ext.log.jsonl --out $R/ext.safetensors
