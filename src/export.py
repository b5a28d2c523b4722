"""Export a dotloc checkpoint to ONNX (dynamic batch), checked against PyTorch.

    python src/export.py ckpt=model.ckpt                      # writes model.onnx beside it
    python src/export.py ckpt=model.ckpt out=m.onnx height=2160 width=3840 all_heads=true

The graph's input is the normalised (B, 3, height, width) batch; its output the main head's
logits. The normalisation, factor and readout are stored in the file's metadata, so
``dotloc.inference.OnnxDotModel(path)`` runs it without the checkpoint. height and width default
to the training size stored in the checkpoint, else 384 x 640. Every option is in
conf/export.yaml; a user error (missing or unsafe checkpoint, wrong option) ends as
``error: ...`` with exit status 2, as in the other scripts.

The program is dotloc.entry_points.export, installed as dotloc-export.
"""

from dotloc.entry_points.export import main

if __name__ == "__main__":
    main()
