"""swaygen's exit statuses, shared by the command line and the modules that run its commands
(a module of its own, so that those need not import swaygen.cli)."""

EXIT_OK = 0  # success
EXIT_INVALID = 1  # validation (or verify) failed, or a validator is missing
EXIT_BAD_INPUT = 2  # bad input or usage (click's own usage errors are 2 as well)
EXIT_INTERNAL = 3  # an internal error: a bug in swaygen
# 128 + the signal's number, as a shell reports a command the signal ended:
EXIT_INTERRUPTED = 130  # Ctrl-C (SIGINT): the command stopped and cleaned up
EXIT_TERMINATED = 143  # SIGTERM: the same
EXIT_CLOSED_OUTPUT = 141  # stdout (or stderr) closed by its reader (`| head`), as SIGPIPE reports
