#!/bin/sh
# The ablation of docs/research-log.md (2026-12-14) on real generated scenes: same data,
# budget and seed for every variant (from scratch, no contour phase), each scored on the
# held-out multi-object set at mask threshold THR (default 0.5: after a short budget the
# mask head ranks pixels well but is under-confident, so at the paper's 0.8 every variant
# scores 0). Re-running skips finished variants (and resumes a killed one from its
# checkpoint).
# Usage: [THR=0.5] sh tools/ablation_real.sh PILESEG TRAIN_DATA TEST_DATA OUT_DIR
#          [SCENES] [EPOCHS] [THREADS]
# TRAIN_DATA and TEST_DATA: the 320x240 training set and held-out multi-object set
# (docs/training.md, "Datasets"); SCENES defaults to 60, EPOCHS to 6, THREADS to 1.
set -e
P=${1:?PILESEG}; D=${2:?TRAIN_DATA}; T=${3:?TEST_DATA}; O=${4:?OUT_DIR}; N=${5:-60}; E=${6:-6}; TH=${7:-1}
mkdir -p $O
export MALLOC_MMAP_THRESHOLD_=33554432 MALLOC_TRIM_THRESHOLD_=4294967296 MALLOC_TOP_PAD_=268435456
run() {
  name=$1; shift
  if [ ! -f $O/$name.json ]; then
    if [ -f $O/$name.ckpt.safetensors ]; then RES=--resume; else RES=; fi
    $P --quiet train --threads $TH --data $D --max-scenes $N --val-fraction 0.1 --epochs $E --lr 3e-3 \
       --lr-schedule cosine --batch 4 --seed 1 --checkpoint-every 20 --checkpoint $O/$name.ckpt.safetensors \
       --log $O/$name.log.jsonl --out $O/$name.safetensors $RES "$@"
    $P --quiet eval model --threads $TH --threshold ${THR:-0.5} --model $O/$name.safetensors --data $T --json $O/$name.json.tmp
    mv $O/$name.json.tmp $O/$name.json
  fi
}
run dual_l1_translated --phase dual --lambda-contour 1 --click translated
run mask_translated --phase mask --click translated
run dual_l1_disk --phase dual --lambda-contour 1 --click disk
run mask_disk --phase mask --click disk
run dual_l10_translated --phase dual --lambda-contour 10 --click translated
run mask_translated_b2 --phase mask --click translated --blocks 2
# round 2 (2026-12-14): the disk encoding's open questions, the receptive field and λe
run dual_l1_disk_w5 --phase dual --lambda-contour 1 --click disk --widths 16,32,48,64,64 --size 160x128
run dual_l10_disk --phase dual --lambda-contour 10 --click disk
# the full input resolution (320x256: six levels need a multiple of 32; a perfect mask at
# 160x120, upsampled and cut at 0.8, averages IoU 0.884 on the held-out set: examples/oracle_iou)
run dual_l1_disk_full --phase dual --lambda-contour 1 --click disk --widths 8,16,32,48,64,64 --size 320x256
# capacity (the five-level model underfits its training scenes)
run dual_l1_disk_w5_wide --phase dual --lambda-contour 1 --click disk --widths 24,48,64,96,96 --size 160x128
run dual_l1_disk_w5_b2 --phase dual --lambda-contour 1 --click disk --widths 16,32,48,64,64 --size 160x128 --blocks 2
python3 - "$O" <<'PY'
import json, os, sys
o = sys.argv[1]
print("| variant | matched / GT | avg best IoU (matched) | boundary precision | contour ODS F |")
print("| --- | --- | --- | --- | --- |")
for name in ["dual_l1_translated", "mask_translated", "mask_translated_b2", "dual_l1_disk", "mask_disk",
             "dual_l10_translated", "dual_l1_disk_w5", "dual_l10_disk", "dual_l1_disk_full", "dual_l1_disk_w5_wide", "dual_l1_disk_w5_b2"]:
    p = os.path.join(o, name + ".json")
    if not os.path.exists(p):
        continue
    r = json.load(open(p))
    i, c = r["instances"], r["contours"]["ods"]
    print(f"| {name} | {i['matched']} / {i['gt_instances']} | {i['avg_best_iou']:.3f} | {i['boundary_precision']:.3f} | {c['f']:.3f} |")
PY
