"""Subcommands of the ``graspil`` CLI, one module each (see ``graspil_ros.cli``)."""
