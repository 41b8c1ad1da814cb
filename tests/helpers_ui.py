"""A fresh PrototypeApp on a real ViserServer (no browser) for each UI test.

Building one takes about 0.15 s (the first in a process about 0.7 s), so every test gets its
own rather than sharing one per module that each test mutates and puts back by hand: a failed
assert then leaves nothing behind for the tests after it.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import viser

from app import Design
from app.ui.server import PrototypeApp


@contextmanager
def running_app(design: Design | None = None) -> Iterator[PrototypeApp]:
    """A PrototypeApp showing ``design`` (the paper's by default), closed on exit."""
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        proto = PrototypeApp(server, design or Design.paper())
    except BaseException:
        server.stop()
        raise
    try:
        yield proto
    finally:
        proto.close()
