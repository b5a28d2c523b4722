"""Locate people in images or a drone video with a trained model (or the blob baseline).

    python src/predict.py ckpt=model.ckpt input=photo.jpg
    python src/predict.py ckpt=model.ckpt input=frames/ out=predictions/
    python src/predict.py ckpt=model.ckpt input='frames/*.jpg' strategy=sliding_window tiles=[4,4]
    python src/predict.py onnx=model.onnx input=frames/ input_size=[640,384]
    python src/predict.py baseline=blob blob.sigma=2.5 input=frames/
    python src/predict.py ckpt=model.ckpt input=flight.mp4 video.telemetry=flight.SRT
    python src/predict.py ckpt=model.ckpt input=flight.mp4 video.counter=paper video.every=2

Images give points.csv, points.json, counts.csv, loc/<stem>_loc.txt (the evaluation toolkit's
format) and overlays/<stem>.jpg; a video gives annotated.mp4, positions / crossings as CSV and
GeoJSON, density.png and the line-crossing counts per direction. Points are in original image
pixels. Everything goes into ``out`` (default: logs/predict/runs/<date>_<time>) with a
summary.json; see conf/predict.yaml for every option.

Images whose stems repeat (``a/1.jpg`` and ``b/1.jpg``, or ``a.jpg`` and ``a.png``) get outputs
named after their paths (``loc/a/1_loc.txt``, ``loc/a.jpg_loc.txt``), never shared. An ``out``
that holds an earlier run's outputs is refused unless ``overwrite=true``, and the overlays of
earlier runs inside the input folder are never read as input. Photos are turned upright by
their EXIF orientation; a file declaring more than ``max_pixels`` (default 100 million) is
refused before it is decoded. A full disk ends with ``error: Writing <file> (<size>) failed:
the disk is full ...`` and exit status 2.

The program is dotloc.entry_points.predict, installed as dotloc-predict.
"""

from dotloc.entry_points.predict import main

if __name__ == "__main__":
    main()
