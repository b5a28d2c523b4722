# @package _global_
# The recipe unchanged: the reference row of a switch sweep (sweeps/beyond_paper.sh,
# sweeps/recipe.sh).
variant: none            # names the row in runs.py report (--against variant=none)
