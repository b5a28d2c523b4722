"""Evaluate people localisation: a checkpoint, existing prediction files, or the blob baseline.

    python src/eval.py ckpt=PATH data=upcount data.root=/datasets/UP-COUNT   # a dotloc checkpoint
    python src/eval.py preds=DIR data=dronecrowd data.root=/datasets/DroneCrowd   # any method
    python src/eval.py baseline=blob data=upcount data.root=/datasets/UP-COUNT   # no training

Every run writes into its directory (``logs/eval/runs/<date>_<time>``, Hydra's run dir):
``predictions/<image stem>_loc.txt`` (the toolkit's format, original frame pixels; not for
``preds=``), ``metrics.json`` (L-mAP, AP per threshold, F1 / precision / recall at 5 px, MAE /
RMSE / nMAE, counts: the format training writes), ``per_sequence.csv``, ``lap_curve.png``
(L-AP against τ = 1..25 px) and, for the baseline, ``blob_tuning.csv``; the summary table is
printed. ``mode=strict`` fixes the toolkit's quirks (see dotloc.evaluation.lap);
``relative=true`` adds the toolkit's frame-relative thresholds. Prediction files only need the
label files: a labelled image without its file is an error unless ``missing=empty`` (no
detections) or ``missing=skip``.

The paper's rows from the published checkpoints. They pickle Python objects, so ``ckpt=``
refuses them; convert each once (this unpickles it: only for files you trust), then evaluate::

    python src/convert.py official=UP-COUNT_mit_b2_pd.ckpt out=upcount_pd.ckpt
    python src/eval.py ckpt=upcount_pd.ckpt data=upcount data.root=/datasets/UP-COUNT

    python src/convert.py official=DroneCrowd_mit_b2_pd.ckpt out=dronecrowd_pd.ckpt
    python src/eval.py ckpt=dronecrowd_pd.ckpt data=dronecrowd data.root=/datasets/DroneCrowd

(``official=`` is the file as downloaded.) Frames are padded to the network input
(3840x2160 -> 3840x2176, 1920x1080 -> 1920x1088), as the paper describes; the authors' code
stretches them instead: add ``data.pad_mode=resize`` for that. ``data.num_workers`` and
``batch_size`` set the loader; ``device=cuda half=true`` for a GPU.

The paper's Table 3 (Dot, Dot + SW, Dot + PD) in one Hydra sweep, one job per row::

    python src/eval.py -m ckpt=dot.ckpt,dot_pd.ckpt strategy=full data=upcount data.root=/datasets/UP-COUNT
    python src/eval.py -m ckpt=dot.ckpt strategy=sliding_window tiles=[4,4] data=upcount data.root=...
    # DroneCrowd: tiles=[2,2] (4 tiles of a Full HD frame)

or all three at once: ``python src/eval.py -m ckpt=dot.ckpt,dot_pd.ckpt
strategy=full,sliding_window ...`` (a grid; keep the rows you need). Each job writes its own
directory under ``logs/eval/multiruns/<date>_<time>/<job>``. ``overlap=`` sets the tiles'
overlap and ``input_size=[w,h]`` resizes every model input.

Options: conf/eval.yaml. Bad input (a missing checkpoint, dataset or prediction file, a
checkpoint that does not fit its architecture) ends with a message on stderr and exit status 2.

The program is dotloc.entry_points.eval, installed as dotloc-eval.
"""

from dotloc.entry_points.eval import main

if __name__ == "__main__":
    main()
