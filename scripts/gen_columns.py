"""Writes what is generated from the trace's column table (quadgait_scenario::COLUMNS, as
the installed extension exports it, ``quadgait._core._trace_column_table()``):

- RunResult's column attributes in python/quadgait/_run.py (between ``# BEGIN GENERATED
  COLUMNS`` and ``# END GENERATED COLUMNS``), one property per entry with its unit, shape
  and dtype in the docstring, so mypy and help() see them;
- the column list of docs/COLUMNS.md (between ``<!-- BEGIN GENERATED COLUMNS -->`` and
  ``<!-- END GENERATED COLUMNS -->``).

After changing the table, rebuild and install the wheel, then run from the repository:

    python scripts/gen_columns.py           # rewrites the two blocks
    python scripts/gen_columns.py --check   # exits 1, naming the stale files, if a
                                            # committed block differs (tests/test_columns.py)
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any, Dict, List, Tuple

ROOT = Path(__file__).resolve().parents[1]
RUN_PY = ROOT / "python" / "quadgait" / "_run.py"
COLUMNS_MD = ROOT / "docs" / "COLUMNS.md"

PY_BEGIN = "    # BEGIN GENERATED COLUMNS"
PY_END = "    # END GENERATED COLUMNS"
MD_BEGIN = "<!-- BEGIN GENERATED COLUMNS"
MD_END = "<!-- END GENERATED COLUMNS -->"

_LEGS = ("LF", "RF", "LH", "RH")
_NUMPY = {"float": "np.float64", "bool": "np.bool_", "int": "np.int64"}
_DTYPE = {"float": "float64", "bool": "bool", "int": "int64"}


def table() -> List[Dict[str, Any]]:
    """The column table of the installed extension."""
    from quadgait import _core

    return list(_core._trace_column_table())


def _unit(c: Dict[str, Any]) -> str:
    """The unit as a docstring says it."""
    if c["unit"] == "1":
        return "1 (dimensionless)"
    return c["unit"] or "none"


def _first_row(c: Dict[str, Any]) -> str:
    if not c["of_step"]:
        return "The state at ``time``."
    none = {"bool": "False", "int": "0"}.get(c["kind"], "NaN")
    return f"Of the step that ends at ``time``: {none} in the first row."


def _wrap(text: str, indent: str, width: int = 92) -> List[str]:
    lines: List[str] = []
    line = ""
    for word in text.split():
        if line and len(indent) + len(line) + 1 + len(word) > width:
            lines.append(indent + line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    if line:
        lines.append(indent + line)
    return lines


def python_block(cols: List[Dict[str, Any]]) -> str:
    """RunResult's properties, one per table entry (the block's inside)."""
    out: List[str] = []
    for c in cols:
        name, kind = c["name"], c["kind"]
        if c["per_leg"]:
            shape = (f"Shape (n, 4), legs LF, RF, LH, RH (trace columns ``{name}_LF`` ... "
                     f"``{name}_RH``), {_DTYPE[kind]}.")
        else:
            shape = f"Shape (n,), {_DTYPE[kind]}."
        doc = f"{c['description']}. Unit: {_unit(c)}. {shape} {_first_row(c)}"
        body = _wrap('"""' + doc, " " * 8)
        if len(body) == 1 and len(body[0]) + 3 <= 92:
            body[0] += '"""'
        else:
            body.append(" " * 8 + '"""')
        out += [
            "",
            "    @property",
            f"    def {name}(self) -> npt.NDArray[{_NUMPY[kind]}]:",
            *body,
            f'        return self._column("{name}")',
        ]
    return "\n".join(out) + "\n"


def markdown_block(cols: List[Dict[str, Any]]) -> str:
    """The table of docs/COLUMNS.md (the block's inside)."""
    rows = [
        "| column | unit | kind | of | meaning |",
        "|---|---|---|---|---|",
    ]
    for c in cols:
        name = f"`{c['name']}_LF` ... `{c['name']}_RH`" if c["per_leg"] else f"`{c['name']}`"
        unit = f"`{c['unit']}`" if c["unit"] else ""
        when = "step" if c["of_step"] else "state"
        meaning = c["description"].replace("|", "\\|")  # a pipe would end the cell
        rows.append(f"| {name} | {unit} | {c['kind']} | {when} | {meaning} |")
    return "\n".join(rows) + "\n"


def _splice(text: str, begin: str, end: str, inside: str, path: Path) -> str:
    """``text`` with the lines between the line holding ``begin`` and the one holding
    ``end`` replaced by ``inside``."""
    i = text.find(begin)
    j = text.find(end, i)
    if i < 0 or j < 0:
        raise SystemExit(f"{path}: no {begin.strip()!r} ... {end.strip()!r} block")
    head_end = text.index("\n", i) + 1
    return text[:head_end] + inside + text[text.rindex("\n", 0, j) + 1 :]


def generated() -> Dict[Path, Tuple[str, str]]:
    """Each generated file: (as committed, as the table makes it)."""
    cols = table()
    out = {}
    for path, begin, end, inside in (
        (RUN_PY, PY_BEGIN, PY_END, python_block(cols)),
        (COLUMNS_MD, MD_BEGIN, MD_END, markdown_block(cols)),
    ):
        text = path.read_text(encoding="utf-8")
        out[path] = (text, _splice(text, begin, end, inside, path))
    return out


def main(argv: List[str]) -> int:
    check = "--check" in argv
    stale = []
    for path, (now, want) in generated().items():
        if now != want:
            stale.append(path)
            if not check:
                path.write_text(want, encoding="utf-8")
    if check and stale:
        names = ", ".join(str(p.relative_to(ROOT)) for p in stale)
        print(f"stale generated column blocks in {names}: run python scripts/gen_columns.py",
              file=sys.stderr)
        return 1
    if not check:
        for p in stale:
            print(f"wrote {p.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
