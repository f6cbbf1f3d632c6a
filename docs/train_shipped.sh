#!/bin/sh
# The shipped-weights run (docs/training.md). Re-running resumes from the checkpoints.
set -e
P=/work/runs/pileseg_train
D=/work/runs/ds_train
R=/work/runs/shipped
mkdir -p $R
if [ ! -f $R/contours.safetensors ]; then
  if [ -f $R/contours.ckpt.safetensors ]; then RES=--resume; else RES=; fi
  $P --quiet train --data $D --max-scenes 5 --val-fraction 0.2 --phase contours --epochs 1 --lr 3e-3 --batch 4 --seed 1 \
     --checkpoint $R/contours.ckpt.safetensors --checkpoint-every 10 --log $R/contours.log.jsonl --out $R/contours.safetensors $RES
fi
if [ -f $R/dual.ckpt.safetensors ]; then RES=--resume; else RES="--init $R/contours.safetensors"; fi
$P --quiet train --data $D --max-scenes 120 --val-fraction 0.05 --phase dual --lambda-contour 1 --epochs 20 --lr 3e-3 --batch 4 --seed 1 \
   --checkpoint $R/dual.ckpt.safetensors --checkpoint-every 10 --log $R/dual.log.jsonl --out $R/dual.safetensors $RES
