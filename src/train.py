"""Train a Dot localisation model.

    python src/train.py experiment=quickstart              # synthetic data, CPU, minutes
    python src/train.py encoder=mit_b2 loss=pdl pd=true    # the paper's model
    python src/train.py encoder=resnet50 loss=mse pd=false data=upcount data.root=/datasets/UP-COUNT
    python src/train.py resume=logs/train/runs/<date>_<time>   # continue a killed run

Every ``trainer.*`` key is a Lightning Trainer argument (``trainer.max_epochs=3``,
``trainer.fast_dev_run=true``); see conf/train.yaml for the rest.

The program is dotloc.entry_points.train, installed as dotloc-train.
"""

from dotloc.entry_points.train import main

if __name__ == "__main__":
    main()
