"""swaygen's exit statuses, shared by the command line and the modules that run its commands
(a module of its own, so that those need not import cli.py)."""

EXIT_OK = 0  # success
EXIT_INVALID = 1  # validation (or verify) failed, or a validator is missing
EXIT_BAD_INPUT = 2  # bad input or usage (click's own usage errors are 2 as well)
EXIT_INTERNAL = 3  # an internal error: a bug in swaygen
