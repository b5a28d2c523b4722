"""Generate the synthetic drone-crowd dataset (UP-COUNT layout), a preview sheet or a tracks video.

The program is dotloc.entry_points.make_synthetic (installed as dotloc-make-synthetic); see its docstring.
"""

from dotloc.entry_points.make_synthetic import run

if __name__ == "__main__":
    run()
