"""Short ``repr`` for the result dataclasses: arrays by shape, nested results by their own short repr.

Printing a comparison result in a notebook used to dump every array (656 789 characters); now it is one
line per field at most, e.g. ``InverseDynamicsResult(time=array(151), tau=array(151×10), ...)``.
"""

from __future__ import annotations

import dataclasses

__all__ = ["short_repr"]

#: Longest text of one non-array field in a short repr.
FIELD_CHARS = 60


def _value(value: object) -> str:
    """The short text of one field's value."""
    shape = getattr(value, "shape", None)
    if shape is not None and hasattr(value, "dtype"):
        return f"array({'×'.join(str(n) for n in shape) or 'scalar'})"
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return type(value).__name__ + "(…)"
    if isinstance(value, dict):
        return "{" + ", ".join(str(k) for k in list(value)[:6]) + (", …" if len(value) > 6 else "") + "}"
    text = repr(value)
    return text if len(text) <= FIELD_CHARS else text[:FIELD_CHARS - 1] + "…"


def short_repr(self) -> str:
    """``ClassName(field=short value, ...)`` of a dataclass instance (module docstring)."""
    fields = ", ".join(f"{f.name}={_value(getattr(self, f.name))}" for f in dataclasses.fields(self) if f.repr)
    return f"{type(self).__name__}({fields})"
