#!/bin/sh
# The corrective-click, metric stage of the shipped weights (docs/training.md, "The
# recipe"): the weights of docs/train_2h.sh turned into a corrective-click model that
# works at 2.4 mm per working pixel (new input channels start at zero weight), trained with
# simulated corrections on the default training sets and on scenes drawn from
# setups/wide.json at three image sizes. Re-running resumes from the checkpoint.
# The shipped weights: EPOCHS=1, the checkpoint of step 2820 of 3405 (docs/training.md).
# Usage: [EPOCHS=3] [LR=5e-4] [INIT_OPTIONS=...] sh docs/train_corrections.sh PILESEG_BINARY BASE_WEIGHTS DATA_ROOT RUN_DIR
# (INIT_OPTIONS are added to --init, e.g. "--fine 8" for a base without its fine level:
# docs/train_combined.sh.)
# DATA_ROOT holds the five training sets (docs/training.md, "Datasets"):
#   ds_train, ds_train_640 (the default setup at 320x240 and 640x480) and
#   V320, V640, V1280 (pileseg generate --setup setups/wide.json at each size).
set -e
P=${1:?PILESEG_BINARY}
B=${2:?BASE_WEIGHTS}
D=${3:?DATA_ROOT}
R=${4:?RUN_DIR}
mkdir -p "$R"
# See docs/train_shipped.sh: keeping freed blocks makes training about 1.5x faster.
export MALLOC_MMAP_THRESHOLD_=33554432 MALLOC_TRIM_THRESHOLD_=4294967296 MALLOC_TOP_PAD_=268435456
if [ -f "$R/corr.ckpt.safetensors" ]; then START="--resume"; else START="--init $B ${INIT_OPTIONS:-} --corrections --pixel-mm 2.4"; fi
"$P" --quiet train --phase dual --lambda-contour 1 --lambda-mask 4 --boundary-weight 5 --lr ${LR:-5e-4} \
   --lr-schedule cosine --batch 4 --seed 1 --checkpoint-every 20 --seeds-per-instance 1 \
   --data "$D/ds_train" --data "$D/ds_train_640" --data "$D/V320" --data "$D/V1280" --data "$D/V640" \
   --val-fraction 0.03 --epochs ${EPOCHS:-3} $START --checkpoint "$R/corr.ckpt.safetensors" \
   --log "$R/corr.log.jsonl" --out "$R/corr.safetensors"
