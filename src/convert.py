"""Convert one of the authors' published checkpoints into a dotloc checkpoint.

    python src/convert.py official=PATH out=PATH [dataset=upcount|dronecrowd] [trust=true]

The published files are PyTorch Lightning checkpoints that pickle a few Python containers
(Lightning's AttributeDict, omegaconf containers) beside their tensors. They are read with
``weights_only=True`` and an allow-list of exactly those classes, so no code in the file runs; a
file that needs anything else is refused, naming what it needs, unless ``trust=true``, which
unpickles it without restriction (only for files you trust). The written file holds the same
weights in dotloc's layout and loads with ``weights_only=True``; ``src/eval.py`` and
``src/predict.py`` accept it as ``ckpt=``.

The program is dotloc.entry_points.convert, installed as dotloc-convert.
"""

from dotloc.entry_points.convert import main

if __name__ == "__main__":
    main()
