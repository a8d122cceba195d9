"""Errors every layer may raise for the command line to print: a leaf module."""

from __future__ import annotations

__all__ = ["UserError"]


class UserError(Exception):
    """Bad input from the command line; printed without a traceback, exit 2."""
