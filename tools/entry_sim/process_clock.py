"""How long this process has existed (Linux), for the start-up figure of a run.

`process_age_s` is the time since the kernel started this process (``/proc/self/stat`` field
22, in clock ticks since boot, against ``CLOCK_BOOTTIME``): it includes the interpreter's own
start and every import, which a timer started in ``main`` cannot see. Resolution: one clock
tick (10 ms at the usual 100 Hz). Elsewhere it falls back to the time since this module was
first imported.
"""

from __future__ import annotations

import os
import time

_IMPORTED = time.perf_counter()


def process_age_s() -> float:
    """Seconds since this process started (s)."""
    try:
        with open("/proc/self/stat", encoding="ascii") as handle:
            fields = handle.read().rsplit(")", 1)[1].split()
        start_ticks = int(fields[19])  # field 22 of stat(5); fields[0] is field 3
        ticks = os.sysconf("SC_CLK_TCK")
        return time.clock_gettime(time.CLOCK_BOOTTIME) - start_ticks / ticks
    except (OSError, ValueError, IndexError, AttributeError):
        return time.perf_counter() - _IMPORTED
