"""The one exception type for user mistakes: the CLI prints its message, not a traceback."""


class UserError(Exception):
    """A mistake the user can fix (bad option, bad config value, unreadable file)."""
