# The MSE baseline: every head regressed to target x 500; points read from output / 500.
name: mse
head_weights: [1.0, 0.5, 0.25]
scale: 500.0
