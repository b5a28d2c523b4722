# PDL (Point Distance-aware Localisation): 0.25 focal + objectness + 2 regression on the main
# head, focal only on the two coarser heads (weights 0.5, 0.25).
name: pdl
w_neg: 0.25
w_obj: 1.0
w_reg: 2.0
head_weights: [1.0, 0.5, 0.25]
aux_neg_weight: 1.0
alpha: 2.0
beta: 4.0
score_offset: 2.5       # s = sigmoid(2.5 - distance)
match_score: 0.5        # pairs with s >= 0.5 (distance <= 2.5 px) can match
warmup: [0.1, 25.0, 0.2]   # extraction threshold min(0.1 + epoch / 25, 0.2)
kernel: 3
# Where L_obj places a peak of cell (row, col): corner = (col f, row f), the authors' code;
# center = the cell's middle (col f + f/2), where the head's Gaussian target is drawn.
match_offset: corner
# Beyond the paper: L1 on a sub-cell offset head at GT cells (0 = off, the paper's recipe).
offset_weight: 0.0
