"""``python -m runtime``: the parser and the dispatch to the command modules.

Commands: ``atmosphere``, ``trim``, ``plant`` (:mod:`runtime.cli.plant_commands`); ``run``,
``compare``, ``realisation`` (:mod:`runtime.cli.closed_loop_commands`); ``design-neso``, ``verify``
(:mod:`runtime.cli.theorem1_commands`); ``campaign``, ``rate-sweep``
(:mod:`runtime.cli.campaign_commands`); ``worst-case`` (:mod:`runtime.cli.clearance_commands`);
``jsbsim-agreement``, ``jsbsim-fly``, ``jsbsim-campaign`` (:mod:`runtime.cli.jsbsim_commands`).

A command that writes figures has ``--format`` and ``--dpi`` (:func:`runtime.cli.common.add_figure_options`):
its figures are written in that format and resolution (:mod:`runtime.figure_format`).

Exit status: 0 success; 1 a run that stopped early or a check that failed (its files are still
written) or a result file that could not be written (a full disk: one line names the file); 2 bad
input (the message names the parameter and the violated condition); 130 after
Ctrl-C (one line says what was kept).
"""

from __future__ import annotations

import argparse
import errno
import re
import sys
import warnings
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from model.vehicle import VehicleError
from runtime import figure_format, result_folders, validation
from runtime.cli import (
    campaign_commands,
    clearance_commands,
    closed_loop_commands,
    jsbsim_commands,
    plant_commands,
    theorem1_commands,
)
from runtime.cli.common import Parser, figure_options
from runtime.errors import HGVError, InputError

#: What Ctrl-C keeps, by command (the line it prints); any other command keeps the files it has written.
INTERRUPTED = {
    "campaign": "a campaign keeps every finished batch; the same command resumes it",
    "rate-sweep": "each duration's campaign keeps every finished batch; the same command resumes it",
    "variants": "each variant's campaign keeps every finished batch; the same command resumes it",
    "clearance-region": "every k flown is kept in region.json (written whole after each); the same command resumes "
                        "the search",
    "rare-event": "no estimate is written (rare_event.json and failures/ in --out are left as they were)",
    "jsbsim-campaign": "its files are written once every run has flown on both plants: none of this campaign's "
                       "runs is kept (what --out held is left as it was)",
}


#: The operating system's errors of a result file that cannot be written (a full disk, a quota, a
#: read-only or unwritable folder): one line naming the file, exit status 1.
WRITE_ERRORS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EACCES, errno.EPERM})


def build_parser() -> argparse.ArgumentParser:
    """The whole command line."""
    ap = Parser(prog="python -m runtime",
                description="HGV attitude-control toolkit: plant, trim, atmosphere, closed-loop runs, the paper "
                            "comparison, NESO design and Theorem 1 verification.")
    import runtime

    ap.add_argument("--version", action="version", version=f"hgv-neso-control {runtime.__version__}",
                    help="print the installed version and exit")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=Parser)
    plant_commands.add_parsers(sub)
    theorem1_commands.add_parsers(sub)
    closed_loop_commands.add_parsers(sub)
    campaign_commands.add_parsers(sub)
    clearance_commands.add_parsers(sub)
    jsbsim_commands.add_parsers(sub)
    return ap


#: A value that starts with a minus sign: a negative number, a list of numbers or "T:DX,DY,DZ".
_NEGATIVE_VALUE = re.compile(r"^-[0-9.][0-9.,:eE+-]*$")


def join_negative_values(argv: list[str]) -> list[str]:
    """``--opt -50,10,100`` as ``--opt=-50,10,100``: argparse takes a value that starts with "-" and is
    not a plain number for an option of its own and refuses the command line. No option of this
    command line starts with a digit, so such a token after an option is always that option's value."""
    out: list[str] = []
    for tok in argv:
        if out and out[-1].startswith("--") and "=" not in out[-1] and _NEGATIVE_VALUE.match(tok):
            out[-1] = f"{out[-1]}={tok}"
        else:
            out.append(tok)
    return out


#: The options that name a command's output folder.
OUTPUT_OPTIONS = ("out", "report")


def _missing_folders(args: argparse.Namespace) -> list[Path]:
    """The folders of the output options that do not exist yet, deepest first (the command may create them)."""
    return [p for name in OUTPUT_OPTIONS for p in validation.missing_folders(getattr(args, name, None))]


def _show_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                  file: Any = None, line: str | None = None) -> None:
    print(f"warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Run one command; the exit status as documented above (130 after Ctrl-C). A refused command
    leaves no folder it created behind."""
    created: list[Path] = []
    command = None
    try:
        args = build_parser().parse_args(join_negative_values(sys.argv[1:] if argv is None else list(argv)))
        command = args.command
        folders = {f"--{name}": getattr(args, name) for name in OUTPUT_OPTIONS if getattr(args, name, None)}
        for flag, folder in folders.items():  # one command's results per folder (runtime.result_folders)
            result_folders.check(flag, folder, command)
        created = _missing_folders(args)
        claims = [result_folders.claim(flag, validation.output_dir(flag, folder), command)
                  for flag, folder in folders.items()]
        try:
            with warnings.catch_warnings(), figure_format.writing_as(figure_options(args)), ExitStack() as held:
                for c in claims:  # no second writer of a folder while this command writes it
                    held.enter_context(result_folders.folder_lock(c.folder, command))
                warnings.showwarning = _show_warning  # one line per warning, restored after
                status = int(args.func(args))
        except BaseException:  # what it wrote up to a refusal (one mid-run too), Ctrl-C, a full disk or a
            # failure is this command's: its claim stays where it wrote, and goes where it wrote nothing
            for c in claims:
                result_folders.release(c)
            raise
        for c in claims:
            result_folders.release(c)
        return status
    except (InputError, VehicleError) as exc:
        validation.remove_if_empty(created)
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except HGVError as exc:  # a failure (JSBSim missing, a library that does not build): a folder it made empty goes
        validation.remove_if_empty(created)
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        if exc.errno not in WRITE_ERRORS:
            raise
        what = exc.filename if exc.filename is not None else "a file (the operating system named none)"
        print(f"error: cannot write {what}: {exc.strerror}; every file written before it is kept whole "
              "(each is written whole or not at all); make room (or make the folder writable) and run the same "
              "command again", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        validation.remove_if_empty(created)
        kept = INTERRUPTED.get(command or "", "the files already written are kept")
        print(f"interrupted: {kept}", file=sys.stderr)
        return 130
