"""Subcommands of the ``finder`` command line; each module has ``register(subparsers)``."""
