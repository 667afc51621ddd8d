"""The shared vocabulary of DESIGN.md section 2: failure types and AHA failure modes.

A light module (no simulation imports) that every package may use.
"""

from __future__ import annotations

# The 11 failure types grouped in AHA's 7 failure modes.
FAILURE_MODES: dict[str, str] = {
    "grasp": "no_grasp",
    "slip": "slip",
    "translation_x": "translation",
    "translation_y": "translation",
    "translation_z": "translation",
    "rotation_x": "rotation",
    "rotation_y": "rotation",
    "rotation_z": "rotation",
    "no_rotation": "no_rotation",
    "wrong_sequence": "wrong_action",
    "wrong_object": "wrong_object",
}
FAILURE_TYPES: tuple[str, ...] = tuple(FAILURE_MODES)
MODES: tuple[str, ...] = tuple(dict.fromkeys(FAILURE_MODES.values()))
NOMINAL = "none"  # failure_type and failure_mode of a nominal episode
