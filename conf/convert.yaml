# python src/convert.py official=PATH out=PATH [dataset=upcount|dronecrowd] [trust=true]
# Converts one of the authors' published checkpoints into a dotloc checkpoint.
defaults:
  - _self_
  - paths: default
  - hydra: default

task_name: convert
official: ???
out: ???
overwrite: false        # out= an existing file (maybe a training checkpoint): refused; true: replace it
# Normalisation to store with the model; null: upcount for 4K-trained files, dronecrowd for Full HD.
dataset: null
# The published files are read through an allow-list of the classes they hold (no code runs);
# true: unpickle a file that needs more without restriction. Only for files you trust.
trust: false
