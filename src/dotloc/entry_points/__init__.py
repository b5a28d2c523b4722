"""The command-line programs, one module each, with a ``main()`` made by
:func:`dotloc.cli.hydra_entry` (argparse for ``runs`` and ``make_synthetic``).

``src/<name>.py`` runs ``main()`` of :mod:`dotloc.entry_points.<name>`; pyproject's
``[project.scripts]`` installs the same as ``dotloc-<name>`` (``dotloc-eval-tracks`` for
``eval_tracks``). Each ``main`` only calls its task (``<package>/<name>_task.py``, or the
evaluation task) through :func:`dotloc.cli.run_task` and prints a brief summary; the task is
imported inside it, after the command line's options are checked, so that a bad override or
``--help`` answers before torch loads.
"""
