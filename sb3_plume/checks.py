"""Value checks shared by the config readers: one-line errors naming the bad value and the accepted range."""

from __future__ import annotations

from typing import Any


def require_integer(label: str, value: Any, low: int, high: int) -> None:
    """Raise ``ValueError`` naming ``label`` unless ``value`` is a whole number in [low, high] (config checks)."""
    if int(value) != value or not (low <= value <= high):
        raise ValueError(f"{label}={value!r} must be an integer in [{low}, {high}]")
