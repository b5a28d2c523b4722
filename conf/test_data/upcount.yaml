# Test on another dataset than the training one (cross-dataset evaluation).
defaults:
  - /data/upcount@_here_
