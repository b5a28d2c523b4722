"""Training-free baselines, so every results table shows what a user gets without training."""

from dotloc.baselines.blob import BlobDetector, tune_blob_detector

__all__ = ["BlobDetector", "tune_blob_detector"]
