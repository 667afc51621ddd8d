"""The FailAtlas explorer: a viser web app to browse, replay, compare and correct QA pairs.

Start it with :class:`ExplorerApp` over an open :class:`store.Store` (or ``failatlas serve``).
"""

from __future__ import annotations

from explorer.ui.app import ExplorerApp, ExplorerContext, KnownValues, read_known_values
from explorer.ui.session import ClientSession

__all__ = ["ClientSession", "ExplorerApp", "ExplorerContext", "KnownValues", "read_known_values"]
