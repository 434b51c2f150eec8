"""The paper's experiments, one module each, run by ``graspil experiment NAME``.

An experiment module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` (beyond the
common ``--json`` and ``--plot``) and ``run(args) -> int``.
"""
