# Test on another dataset than the training one (cross-dataset evaluation).
defaults:
  - /data/points_csv@_here_
