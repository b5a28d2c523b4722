# The Dot network without a stem at factor 1: the encoder sees the frame (or a tile of it) at
# native resolution; the model of the sliding-window row (ablation=sliding_window).
defaults:
  - dot

stem: none
factor: 1
