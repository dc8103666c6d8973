"""The one exception type for user mistakes.

A :class:`CaseError` names the key path in the case file (``time.end``) and what is wrong with it.
The command line prints it on one line and exits with status 2; anything else is a bug and keeps its
traceback.
"""


class CaseError(Exception):
    """A mistake in a case file or on the command line, e.g. ``time.end: must be > 0, got -1``."""

    def __init__(self, key: str, reason: str):
        self.key = key
        self.reason = reason
        super().__init__(f"{key}: {reason}" if key else reason)


class InstabilityError(Exception):
    """A run that went unstable: the body, the point where it shows first and the criterion, e.g.
    ``shell 'plate', stress point 17 at (0.01, 0.02, 0) m: non-finite stress resultants``. The run
    writes its last state (checkpoint, frame, history, summary) before raising it; the command line
    prints it on one line and exits with status 3."""

    def __init__(self, body: str, where: str, criterion: str):
        self.body, self.where, self.criterion = body, where, criterion
        super().__init__(f"{body}, {where}: {criterion}")
