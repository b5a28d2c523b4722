# @package _global_
# No quarter turns (the authors' code has none; on a 16:9 frame a turn leaves 43.75 % of the
# canvas black). The paper configs already train without them.
variant: no_quarter_turns
data:
  augment:
    quarter_turn_p: 0.0
