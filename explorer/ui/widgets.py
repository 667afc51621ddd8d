"""Small GUI building blocks over viser handles: a dropdown whose options carry counts."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import Any

from explorer.ui.state import ALL


class CountedDropdown:
    """A dropdown whose options read ``value (count)``; it reports the value, not the label.

    Setting options or the value from Python does not call ``on_change`` (viser would run the
    update callback in the calling thread).
    """

    def __init__(self, gui: Any, label: str, *, on_change: Callable[[str], None], all_label: str = "all",
                 hint: str | None = None) -> None:
        self._all_label = all_label
        self._labels: dict[str, str] = {ALL: all_label}  # value -> label
        self._values: dict[str, str] = {all_label: ALL}  # label -> value
        self._quiet = False
        self._on_change = on_change
        self.handle = gui.add_dropdown(label, (all_label,), initial_value=all_label, hint=hint)
        self.handle.on_update(self._changed)

    def _changed(self, _event: Any) -> None:
        if self._quiet:
            return
        self._on_change(self.value)

    @property
    def value(self) -> str:
        """The chosen value (``ALL`` when nothing is chosen)."""
        return self._values.get(self.handle.value, ALL)

    def set_value(self, value: str) -> None:
        """Select ``value`` without calling ``on_change`` (ALL when unknown)."""
        label = self._labels.get(value, self._all_label)
        self._quiet = True
        try:
            self.handle.value = label
        finally:
            self._quiet = False

    def set_options(self, values: Iterable[str], counts: Mapping[str, int], *, total: int | None = None,
                    names: Mapping[str, str] | None = None) -> None:
        """Replace the options: ``values`` in order, each labelled with its count.

        Args:
            values: the option values (besides "all").
            counts: value -> count (missing values show 0).
            total: the count shown beside "all".
            names: value -> display name (default: the value itself).
        """
        current = self.value
        all_label = self._all_label if total is None else f"{self._all_label} ({total})"
        labels = {ALL: all_label}
        for v in values:
            name = (names or {}).get(v, v)
            labels[v] = f"{name} ({counts.get(v, 0)})"
        self._labels = labels
        self._values = {lab: v for v, lab in labels.items()}
        self._quiet = True
        try:
            self.handle.options = tuple(labels.values())
            self.handle.value = labels.get(current, all_label)
        finally:
            self._quiet = False
