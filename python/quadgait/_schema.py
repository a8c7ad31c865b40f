"""The attributes of ``Params`` and its sections, made from the Rust schema.

Each field of each parameter section is declared once, in Rust (quadgait-core's
``params.rs``), with a doc comment giving its unit, range and default. ``_core._schema()``
hands that description over; this module turns every field into a read-only property whose
docstring is that comment, so ``help(qg.Body.mass)`` shows the Rust doc and a field added in
Rust appears here with no edit. ``scripts/gen_stubs.py`` writes the stubs from the same
description.
"""

from __future__ import annotations

from typing import Any, Callable

from . import _core


def _getter(name: str, doc: str) -> Callable[[Any], Any]:
    def get(self: Any) -> Any:
        return self._get(name)

    get.__name__ = name
    get.__doc__ = doc
    return get


def install() -> None:
    """Adds one property per schema field to ``Params``, ``Body``, ``Control``, ``Cpg``,
    ``Energy``, ``Switching`` and ``Gait`` (idempotent)."""
    for cls_schema in _core._schema():
        cls = getattr(_core, cls_schema["name"])
        if cls_schema["key"]:
            cls.__doc__ = (
                f"{cls_schema['doc']}\n\nRead-only: ``Params.replace(...)`` derives a "
                f"changed set. Fields: {', '.join(f['name'] for f in cls_schema['fields'])}."
            )
        for field in cls_schema["fields"]:
            setattr(cls, field["name"], property(_getter(field["name"], field["doc"]), doc=field["doc"]))
