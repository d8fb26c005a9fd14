"""The statuses of the equation audit: how a printed equation compares with its derivation."""

from __future__ import annotations

from enum import StrEnum


class Status(StrEnum):
    CONFIRMED = "confirmed"  # printed - derived simplifies to zero
    DIFFERS = "differs"  # printed - derived is a nonzero expression
    INCOMPLETE = "incomplete"  # the printed terms are right but terms are missing
    NOT_CHECKABLE = "not checkable"  # no derivation to compare with
