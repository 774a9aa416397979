"""Progress of long runs on stderr (tqdm bars, with the time left); stdout is left to the command's
result (its JSON under --json). A utility of every stage, as `io` is: it imports no other stage.
`between_bars(log)`: a log that prints its lines clear of the bars.

Simulations: a bar over simulated seconds, moved by the simulators that
`sim.diagram.make_simulator` builds while the bar is open.

    with simulated_time_bar([analysis.walk.walk_duration_s(gait, config, 10)] * 2, "compare"):
        run_walking(...)  # the first simulator moves the bar over the first walk's seconds
        run_walking(...)  # the second over the next

A simulator reports its clock through `Simulator.set_monitor` (called after every step), which
reads the time and compares it with the next mark: the bar itself is touched only every
UPDATE_EVERY_S simulated seconds. No bar open (or a disabled one): no monitor.
"""

from __future__ import annotations

import contextlib
import contextvars
import sys

UPDATE_EVERY_S = 0.02  # s of simulated time between two updates of the bar
BAR_FORMAT = "{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} s simulated [{elapsed}<{remaining}]"

_OPEN = contextvars.ContextVar("biped_drake_simulated_time_bar", default=None)


class SimulatedTimeBar:
    """A bar over the simulated seconds of simulations run one after another: the k-th simulator
    built while it is open moves it from sum(durations_s[:k]) to sum(durations_s[:k + 1]) s (a
    run that ends early, a fall, leaves the rest of its span to the next one); simulators beyond
    the list are not followed."""

    def __init__(self, durations_s, desc: str, disable: bool = False):
        from tqdm import tqdm

        self.durations_s = [float(d) for d in durations_s]
        self.bar = tqdm(total=sum(self.durations_s), desc=desc, bar_format=BAR_FORMAT, file=sys.stderr, disable=disable)
        self._started = 0

    def monitor(self):
        """The monitor of the next simulator (`Simulator.set_monitor`), or None past the list."""
        from pydrake.systems.framework import EventStatus

        k = self._started
        if k >= len(self.durations_s):
            return None
        self._started += 1
        base, span = sum(self.durations_s[:k]), self.durations_s[k]
        self._advance_to(base)
        mark = [0.0]
        ok = EventStatus.Succeeded()

        def on_step(context):
            t = context.get_time()
            if t >= mark[0]:
                mark[0] = t + UPDATE_EVERY_S
                self._advance_to(base + min(t, span))
            return ok

        return on_step

    def _advance_to(self, n: float) -> None:
        if n > self.bar.n:
            self.bar.update(n - self.bar.n)

    def close(self, done: bool) -> None:
        if done:
            self._advance_to(self.bar.total)
        self.bar.close()


@contextlib.contextmanager
def simulated_time_bar(durations_s, desc: str, *, disable: bool = False):
    """Open a `SimulatedTimeBar` for the simulators built inside the block (this thread's);
    full on a normal exit, left where it was on an error."""
    bar = SimulatedTimeBar(durations_s, desc, disable=disable)
    token = _OPEN.set(None if disable else bar)
    done = False
    try:
        yield bar
        done = True
    finally:
        _OPEN.reset(token)
        bar.close(done)


def open_bar() -> SimulatedTimeBar | None:
    """The bar open in this thread, if any (`sim.diagram.make_simulator` asks)."""
    return _OPEN.get()


def between_bars(log):
    """`log` (a callable taking one line) wrapped to print clear of the open tqdm bars on stderr:
    each bar cleared, the line printed, the bars drawn again."""
    from tqdm import tqdm

    def say(message):
        with tqdm.external_write_mode(file=sys.stderr):
            log(message)

    return say
