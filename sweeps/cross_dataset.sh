#!/usr/bin/env bash
# The paper's cross-dataset table: train on one dataset, test on the other (and on itself).
#   sweeps/cross_dataset.sh paths.data_dir=/datasets   (holding upcount/ and dronecrowd/)
set -euo pipefail
cd "$(dirname "$0")/.."
python src/train.py -m experiment=cross_dataset data=upcount,dronecrowd test_data=upcount,dronecrowd "$@"
