# Test on another dataset than the training one (cross-dataset evaluation).
defaults:
  - /data/synthetic@_here_
