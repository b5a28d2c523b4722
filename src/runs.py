"""Browse training runs and turn them into the paper's tables and plots (offline).

The program is dotloc.entry_points.runs (installed as dotloc-runs); see its docstring.
"""

from dotloc.entry_points.runs import run

if __name__ == "__main__":
    run()
