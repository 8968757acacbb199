"""The ``gmds`` command line: one module per subcommand, the solver's flags shared by all
(:mod:`~gmds_core.cli.solving`), and :func:`~gmds_core.cli.main.main` as the entry point.
"""
