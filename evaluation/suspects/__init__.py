"""Suspect labels: rank QA pairs by how likely their current label is wrong, and find similar pairs.

Signals (each scores a pair in [0, 1] and says why): out-of-fold predictions of the CPU baseline
turned into label-issue scores by cleanlab (:mod:`evaluation.suspects.model`); the consistency and
physics rules of ``failatlas check`` (computed by the caller, which may import
:mod:`annotations`, and passed in as findings); near-duplicates that disagree
(:mod:`evaluation.suspects.duplicates`); the explanation against the episode's metadata
(:mod:`evaluation.suspects.textmeta`). :mod:`evaluation.suspects.run` combines them and stores
the run (:mod:`store.suspects`).
"""

from __future__ import annotations

from evaluation.suspects.signals import SIGNALS, SignalScores, SuspectsError, combine

__all__ = ["SIGNALS", "SignalScores", "SuspectsError", "combine"]
