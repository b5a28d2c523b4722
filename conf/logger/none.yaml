# No logger: the run directory still gets run.json, epochs.jsonl, metrics.json and checkpoints.
