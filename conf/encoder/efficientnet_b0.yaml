# EfficientNet-B0 encoder (segmentation-models-pytorch). weights: imagenet, null or a local file.
name: efficientnet-b0
weights: imagenet
