# @package _global_
# The options of every command that runs a detector over frames: src/eval.py and
# src/predict.py (conf/eval.yaml and conf/predict.yaml pull this file in at their top level,
# so the keys are the same on both command lines: threshold=0.3, strategy=sliding_window ...).
# The detector is one of ckpt=, baseline= (and, for predict, onnx=; for eval, preds=).

ckpt: null              # a checkpoint file (training's, or src/convert.py's for published ones), a
                        # training run's directory (its best checkpoint) or latest (the newest run)
baseline: null          # blob: the training-free difference-of-Gaussians baseline
allow_nonfinite: false  # load a checkpoint with NaN / inf weights (a diverged run) anyway

# Inference strategy: the paper's Table 3 rows are strategy=full (Dot, Dot + PD) and
# strategy=sliding_window (Dot + SW: tiles=[2,2] for Full HD, [4,4] for 4K).
strategy: full          # full (the whole frame through the model's stem) | sliding_window | auto (full, or tiles when a frame would not fit the memory)
tiles: [4, 4]           # sliding_window grid [columns, rows] (or one int n: n x n)
overlap: 0              # sliding_window overlap: pixels (>= 1) or a fraction of a tile (< 1)

# Point extraction; null: the checkpoint's saved value, else the default named
threshold: null         # peak score in (0, 1); else 0.2
kernel: null            # peak max-pool window; else 3
offset: null            # 0 | center; else 0
refine: null            # none | quadratic | softargmax; else none
isolated_threshold: null  # neighbour support: a point below it is kept only near one at or above it; else off (none: off)
support_radius: null    # pixels of that neighbourhood; else 20

input_size: null        # [width, height] every model input is resized to (the authors' resize); null: as is
batch_size: 4           # images per batch, and model inputs (frames or tiles) run together
device: auto            # auto (cuda if available, else cpu) | cpu | cuda | cuda:<index>
half: null              # fp16 autocast; null: on for a model on CUDA
progress: true          # progress bar (stderr) over batches or video frames
