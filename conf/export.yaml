# python src/export.py ckpt=PATH [key=value ...]
# Exports a dotloc checkpoint to ONNX (dynamic batch), checked against PyTorch. Runs in the
# current directory: no logs/ run folder, messages on the terminal.
defaults:
  - _self_
  - override hydra/job_logging: stdout

ckpt: null            # a checkpoint file, a training run's directory (its best checkpoint) or latest
allow_nonfinite: false  # load a checkpoint with NaN / inf weights (a diverged run) anyway
out: null             # the .onnx file to write; null: the checkpoint's path with .onnx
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
