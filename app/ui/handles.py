"""Setting a control's value from Python, type-checked.

viser 1.1.1 defines the ``value`` setter of its input handles (``_GuiInputHandle``) after
another method, so mypy sees ``value`` as read-only and refuses ``handle.value = x``. The
panels set values through :func:`set_value`, which does exactly that assignment (the same
public setter: unchanged values are skipped, callbacks run) and checks that ``value`` has the
handle's type.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, TypeVar

if TYPE_CHECKING:  # the base of every input handle, exported by no public viser module
    from viser._gui_handles import _GuiInputHandle

T = TypeVar("T")


def set_value(handle: _GuiInputHandle[T], value: T) -> None:
    """``handle.value = value`` through viser's public setter."""
    handle.value = value  # type: ignore[misc]  # viser's setter, hidden from mypy (see above)
