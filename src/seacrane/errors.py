"""Exceptions raised by seacrane.

`SeacraneInputError` is the one error a user should ever see for bad input: its message
names the offending field and the allowed range, and the command line prints it as a single
line and exits with status 2. `SeacraneWarning` is the category of the runs' warnings.
"""


class SeacraneInputError(ValueError):
    """Bad input: a parameter out of range, a malformed file, an unknown name."""


class SeacraneWarning(UserWarning):
    """A run that works but whose numbers need a word of caution (the out-of-plane sway
    left alone, a gantry taken massless). The API issues it through `warnings`; the command
    line prints each as one ``seacrane: warning: ...`` line on stderr."""


class SeacraneClusterError(RuntimeError):
    """A campaign's Dask cluster failed past its retries (a lost worker, a task that kept
    failing): the chunks already written are kept and the campaign can be resumed. The
    command line prints one line and exits with status 4."""
