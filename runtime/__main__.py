"""``python -m runtime`` and the ``hgv`` command: the command line (see ``hgv --help``)."""

import os
import sys


def console() -> None:
    """The command line's entry point (``hgv``, ``python -m runtime``): run one command and exit
    with its status."""
    try:
        from runtime.cli.main import main
    except KeyboardInterrupt:  # Ctrl-C while the command's modules load: nothing was written yet
        print("interrupted: nothing was written", file=sys.stderr, flush=True)
        # os._exit: an extension module's start-up code that Ctrl-C interrupted leaves CPython's flag
        # for an unhandled KeyboardInterrupt set, and sys.exit would then end the process by SIGINT
        os._exit(130)
    sys.exit(main())


if __name__ == "__main__":
    console()
