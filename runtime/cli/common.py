"""What every command shares: the parser that turns argparse errors into input errors, output, flag parsing."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from runtime import strict_json
from runtime.errors import InputError
from runtime.figure_format import DEFAULT_FORMAT, FORMATS, MAX_DPI, FigureFormat

#: The meaning of an option many commands share, given where a command's own says nothing.
SHARED_HELP = {
    "--out": "the folder the results are written into (created where missing)",
    "--json": "print the result as strict JSON instead of text (an undefined number is null)",
    "--vehicle": "a shipped vehicle's name (b1) or a vehicle file's path",
    "--format": f"the figures' file format: {', '.join(FORMATS[:-1])} or {FORMATS[-1]} (default {DEFAULT_FORMAT}); "
                "each figure's suffix is the format's, and the reports name the files as written",
    "--dpi": f"the figures' resolution in dots per inch, 1 to {MAX_DPI} (default: each figure's own, 80 to 110): "
             "a PNG's size in pixels (svg and pdf are drawn as vectors)",
}


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors raise :class:`InputError` (exit 2 with the usage line), and
    whose shared options (:data:`SHARED_HELP`) say what they mean where a command does not."""

    def add_argument(self, *args: Any, **kwargs: Any) -> argparse.Action:
        """``argparse``'s, with a shared option's meaning when none is given."""
        if not kwargs.get("help") and args and args[0] in SHARED_HELP:
            kwargs["help"] = SHARED_HELP[args[0]]
        return super().add_argument(*args, **kwargs)

    def error(self, message: str) -> Any:
        """Raise :class:`InputError` after printing the usage line (argparse would exit)."""
        self.print_usage(sys.stderr)
        raise InputError(message)


def _dpi(text: str) -> int:
    """``--dpi``'s value: a whole number 1 <= N <= :data:`runtime.figure_format.MAX_DPI`, in plain
    decimal digits (Python's ``int`` also takes ``1_00`` and ``٣٠٠``, which no user means)."""
    digits = text.strip()
    value = int(digits) if digits.isascii() and digits.isdigit() else 0
    if not 1 <= value <= MAX_DPI:
        raise argparse.ArgumentTypeError(f"must be a whole number of dots per inch, 1 <= --dpi <= {MAX_DPI}, "
                                         f"got {text!r}")
    return value


def add_figure_options(p: argparse.ArgumentParser) -> None:
    """``--format`` and ``--dpi``, for every command that writes a figure (:func:`figure_options`
    reads them; :func:`runtime.cli.main.main` writes the command's figures as they say)."""
    p.add_argument("--format", dest="figure_format", choices=FORMATS, default=DEFAULT_FORMAT)
    p.add_argument("--dpi", type=_dpi, default=None, metavar="N")


def figure_options(args: argparse.Namespace) -> FigureFormat:
    """The figures' format and resolution a command's ``--format`` and ``--dpi`` chose (the default
    for a command that writes no figure: it has neither)."""
    return FigureFormat(getattr(args, "figure_format", DEFAULT_FORMAT), getattr(args, "dpi", None))


def print_result(data: dict[str, Any], as_json: bool) -> None:
    """A flat result as JSON or as aligned ``key  value`` lines."""
    if as_json:
        print(strict_json.dumps(data))
    else:
        width = max(len(k) for k in data)
        for k, v in data.items():
            print(f"{k:<{width}}  {v:.10g}" if isinstance(v, float) else f"{k:<{width}}  {v}")


def key_values(items: list[str], what: str) -> dict[str, float]:
    """``NAME=VALUE[,NAME=VALUE...]`` flags (repeatable) as a mapping; ``what`` names the flag in errors."""
    out: dict[str, float] = {}
    for item in items:
        for part in item.split(","):
            if "=" not in part:
                raise InputError(f"{what} '{part}' must be NAME=VALUE")
            k, v = part.split("=", 1)
            try:
                out[k.strip()] = float(v)
            except ValueError:
                raise InputError(f"{what} {k.strip()} must be a number, got '{v}'") from None
    return out


def numbers(text: str, what: str, n: int) -> list[float]:
    """Exactly ``n`` comma-separated numbers; ``what`` names the flag in errors."""
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"{what} '{text}' must be {n} comma-separated numbers") from None
    if len(vals) != n:
        raise InputError(f"{what} '{text}' must be {n} comma-separated numbers, got {len(vals)}")
    return vals
