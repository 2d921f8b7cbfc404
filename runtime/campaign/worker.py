"""A local campaign worker's start: Ctrl-C left to the campaign process, and the worker's life tied to it.

A worker ends when the campaign process that asked for it ends, however that ends (``kill -9``
included): a thread waits on the pipe only the campaign process holds the other end of
(:func:`multiprocessing.parent_process`). The fork server exits once the campaign process and
every worker have (each holds the write end of its "alive" pipe), so the whole tree goes. On
Linux a forkserver worker also gets ``SIGKILL`` should the fork server, its parent, end first
(``prctl(PR_SET_PDEATHSIG)``). This module imports no more than the runner does, so that the fork
server preloads it at no cost to a worker's start.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading

from runtime.campaign.runner import worker_start

#: prctl's option that sends the calling process a signal when its parent exits (linux/prctl.h).
PR_SET_PDEATHSIG = 1


def start() -> None:
    """The pool's initializer: :func:`runtime.campaign.runner.worker_start`, then :func:`die_with_parent`."""
    worker_start()
    die_with_parent()


def die_with_parent() -> None:
    """End this process (``os._exit``, quietly) once the process that started it has ended."""
    parent = multiprocessing.parent_process()
    if parent is None:
        return
    if sys.platform.startswith("linux") and os.getppid() != parent.pid:
        # a forkserver worker: its parent is the fork server, a single-threaded process (a death
        # signal fires when the parent's thread that forked ends: never set it under a spawning
        # thread of the campaign process)
        server = os.getppid()
        try:
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass  # no prctl: the thread below still ends the worker
        if os.getppid() != server:  # the server ended before the signal was set
            os._exit(1)

    def watch() -> None:
        parent.join()  # returns once the parent's end of the pipe is closed: it has ended
        os._exit(1)

    threading.Thread(target=watch, name="campaign-parent-watch", daemon=True).start()
