"""Mistakes mypy must catch (tests/test_typing.py expects one error per marked line)."""

import quadgait as qg

qg.Params(mas=400)  # E: misspelt field
qg.Params(mass="heavy")  # E: a str for a float
qg.Params(speed_source="fast")  # E: not one of the choices
qg.Params().replace(enabled=1.5)  # E: a float for a bool
qg.Params.preset("dog", ratio=None)  # E: None for a required float
