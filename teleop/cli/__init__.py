"""The ``glove-teleop`` command line: one module per subcommand (see :mod:`teleop.cli.main`).

Nothing is re-exported here, so that ``python -m teleop.cli.main`` does not import its own module
twice; ``python -m teleop.cli`` is the same as the ``glove-teleop`` console script.
"""
