"""User-facing errors: the CLI prints their message as one sentence, without a traceback."""


class FinderError(Exception):
    """Base class of errors caused by bad input or an impossible request, not by a bug."""


class ConfigError(FinderError, ValueError):
    """A configuration value is invalid (the message names the field)."""
