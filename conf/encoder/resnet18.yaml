# resnet18 encoder (segmentation-models-pytorch). weights: imagenet, null or a local file.
name: resnet18
weights: imagenet
