"""The CLI's exceptions: a user mistake (its message is printed, never a traceback) and an
interrupted run."""


class UserError(Exception):
    """A mistake the user can fix (bad option, bad config value, unreadable file)."""


class Interrupted(Exception):
    """A run was asked to stop by a signal (SIGINT or SIGTERM); its partial results are kept."""

    def __init__(self, signum: int) -> None:
        super().__init__(f"interrupted by signal {signum}")
        self.signum = signum

    @property
    def exit_code(self) -> int:
        """The shell's status for a process ended by the signal (130 for SIGINT, 143 for SIGTERM)."""
        return 128 + self.signum
