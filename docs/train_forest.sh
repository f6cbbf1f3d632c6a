#!/bin/sh
# The shipped structured edge forest (assets/edge_forest.safetensors; docs/baselines.md):
# the paper's training, 4 trees on 10^6 patches each from the first 100 depth maps of the
# 640x480 default training set (10^4 a map, half centred within 8 px of a contour), then
# its contours scored on the default multi-object test set.
# 8.2 min on 2 cores beside a network's training; about 13 GB of memory at its peak
# (two trees at once, 6.1 GB of features each: pass --threads 1 to halve it).
# Usage: sh docs/train_forest.sh PILESEG_BINARY DATASET_640 TEST_SET OUT_DIR
# The datasets (docs/training.md, "Datasets"):
#   pileseg generate --out DATASET_640 --scenes 600 --seed 1 --kind multi
#   pileseg generate --out TEST_SET --scenes 20 --seed 2 --kind multi
set -e
P=${1:?PILESEG_BINARY}
D=${2:?DATASET_640}
T=${3:?TEST_SET}
O=${4:?OUT_DIR}
mkdir -p "$O"
"$P" --quiet forest --data "$D" --maps 100 --patches 1000000 --trees 4 --seed 1 \
   --out "$O/edge_forest.safetensors" --json "$O/forest_train.json"
"$P" --quiet eval model --model "$O/edge_forest.safetensors" --data "$T" --json "$O/eval_forest_multi.json"
