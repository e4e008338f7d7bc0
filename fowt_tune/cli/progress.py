"""Progress on long work, on stderr: the one helper every command uses.

A command makes one :class:`Progress` with :func:`progress_for` (``-q`` and stderr not being
a terminal switch it off: then it prints nothing at all) and shows

* a bar for work of known size (``with p.bar(total, label) as advance: ... advance(n)``),
  drawn by click's progress bar;
* a line per finished piece of long work (``p.line(text)``: one line per OpenFAST flight with
  its simulated time), printed above the bar;
* a line when a stage without a size starts (``p.stage(text)``: reading an OpenFAST model).

The library's long loops take a ``progress`` callable (called with a number of units done,
or with each finished task of :func:`fowt_tune.parallel.map_tasks`); the command passes
``advance`` or a function of its own that calls :meth:`Progress.line`.
"""

from __future__ import annotations

import contextlib
import sys

import click


class Progress:
    """Bars and lines on a stream, or nothing when disabled.

    Parameters
    ----------
    enabled : bool
        False: every method does nothing.
    stream : file, optional
        Default: ``sys.stderr`` at the time of each call.
    """

    def __init__(self, enabled: bool, stream=None):
        self.enabled = bool(enabled)
        self._stream = stream
        self._bar = None

    @property
    def stream(self):
        """The stream written to."""
        return self._stream if self._stream is not None else sys.stderr

    def line(self, text: str) -> None:
        """Print one line (above the bar, which is drawn again after it).

        Parameters
        ----------
        text : str
        """
        if not self.enabled:
            return
        if self._bar is not None:
            self.stream.write("\r\033[K")
        click.echo(text, file=self.stream)
        if self._bar is not None:
            self._bar.render_progress()

    def stage(self, text: str) -> None:
        """Say that a stage without a known size starts (``text ...``).

        Parameters
        ----------
        text : str
        """
        self.line(f"{text} ...")

    @contextlib.contextmanager
    def bar(self, total: int, label: str):
        """A progress bar of ``total`` units; yields ``advance(n=1)``.

        Parameters
        ----------
        total : int
            Units of work (files, flights, variants). [-]
        label : str
            Shown before the bar, e.g. ``"240 .lin files"``.

        Yields
        ------
        callable
            ``advance(n=1, status=None)``: n more units done; ``status`` (a short text, e.g.
            the best objective so far) is shown after the bar.
        """
        if not self.enabled or total <= 0:
            yield _nothing
            return
        with click.progressbar(length=int(total), label=label, file=self.stream,
                               show_pos=True, show_percent=True,
                               item_show_func=lambda status: status) as bar:
            self._bar = bar
            try:
                yield lambda n=1, status=None: bar.update(n, status)
            finally:
                self._bar = None

    def items(self, iterable, length: int, label: str):
        """Iterate over ``iterable`` while a bar counts the items.

        Parameters
        ----------
        iterable : iterable
        length : int
            Its number of items. [-]
        label : str

        Yields
        ------
        object
            The items of ``iterable``, in order.
        """
        with self.bar(length, label) as advance:
            for item in iterable:
                yield item
                advance(1)


def _nothing(n=1, status=None):
    """The ``advance`` of a disabled bar."""


def stderr_is_terminal() -> bool:
    """True when stderr is an interactive terminal."""
    stream = sys.stderr
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def progress_for(quiet: bool) -> Progress:
    """The command's progress: shown on stderr when it is a terminal and not ``-q``.

    Parameters
    ----------
    quiet : bool
        The command's ``-q/--quiet``.

    Returns
    -------
    Progress
    """
    return Progress(not quiet and stderr_is_terminal())


def flight_line(result, what: str = "", simulated=None) -> str:
    """One line for a finished flight: its name, the time it simulated, the wall time.

    Parameters
    ----------
    result : fowt_tune.parallel.TaskResult
        A finished flight; its value carries the time it simulated, ``simulated`` [s], or a
        ``data`` frame with a ``time`` column, or the end of its statistics window
        ``window_end`` (:func:`fowt_tune.simulate.stats.run_summary`) [s]; and
        ``wall_time`` [s].
    what : str
        Prefix, e.g. ``"OpenFAST"``.
    simulated : float, optional
        The time the flight simulated, when its value does not say (a campaign's setup
        duration). [s]

    Returns
    -------
    str
    """
    name = f"{what} {result.key}".strip()
    if getattr(result, "resumed", False):
        return f"{name}: done before (resumed)"
    if not result.ok:
        first = str(result.error or "").strip().splitlines()[:1]
        return f"{name}: failed: {first[0] if first else 'no message'}"
    value = result.value if isinstance(result.value, dict) else {}
    simulated = value.get("simulated", value.get("window_end", simulated))
    data = value.get("data")
    if simulated is None and data is not None and "time" in getattr(data, "columns", ()):
        simulated = float(data["time"].iloc[-1] - data["time"].iloc[0]) if len(data) else 0.0
    wall = value.get("wall_time", result.wall_time)
    text = f"{name}: done"
    if simulated is not None:
        text += f", {simulated:.0f} s simulated"
    if wall:
        text += f" in {wall:.0f} s"
        if simulated:
            text += f" ({simulated / wall:.2f}x real time)"
    return text
