# python src/export.py ckpt=PATH [key=value ...]
# Exports a dotloc checkpoint to ONNX (dynamic batch), checked against PyTorch, or with
# format=weights to a small checkpoint of its weights alone (half=true: float16), which predict,
# eval and track load as ckpt=. Runs in the current directory: no logs/ run folder, messages on
# the terminal.
defaults:
  - _self_
  - override hydra/job_logging: stdout

ckpt: null            # a checkpoint file, a training run's directory (its best checkpoint) or latest
allow_nonfinite: false  # load a checkpoint with NaN / inf weights (a diverged run) anyway
format: onnx          # onnx | weights (network weights + hyper-parameters, no optimiser state)
half: false           # format=weights: store the weights as float16 (half the size)
threshold: null       # format=weights: the operating threshold stored with them (extraction.threshold), e.g. the one bench_tracking.py threshold chose on validation flights; null: the checkpoint's
isolated_threshold: null  # format=weights: neighbour support stored with them (a point below it is kept only
                        # within support_radius px of one at or above it); none: remove a stored one
support_radius: null  # format=weights: pixels of that neighbourhood (else 20)
out: null             # the file to write; null: the checkpoint's path with .onnx (.fp16.ckpt, .weights.ckpt)
overwrite: false      # out= an existing file other than an .onnx: refused; true: replace it
opset: 17             # ONNX opset
height: null          # example input height; null: the training size stored, else 384
width: null           # example input width; null: the training size stored, else 640
all_heads: false      # export every deep-supervision head, not only the main one
dynamic_hw: false     # also dynamic height / width (refused unless it checks out)
check: true           # compare onnxruntime with PyTorch on a batch of two

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
  job_logging:          # each line once: see conf/hydra/default.yaml
    filters:
      console_once:
        (): dotloc.log_filters.ConsoleOnce
    handlers:
      console:
        filters: [console_once]
