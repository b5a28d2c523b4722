# Test on another dataset than the training one (cross-dataset evaluation).
defaults:
  - /data/dronecrowd@_here_
