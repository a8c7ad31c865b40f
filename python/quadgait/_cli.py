"""The ``quadgait`` command that ``pip install quadgait`` puts on the path: the Rust
command line itself (``quadgait run``, ``batch``, ``sweep``, ``merge``, ``check``,
``figures``, ``presets``), run inside the extension, so it gives the bytes the
``quadgait`` binary built with cargo gives."""

from __future__ import annotations

import sys


def main() -> None:
    from ._core import _cli_main

    try:
        code = _cli_main(["quadgait", *sys.argv[1:]])
    except KeyboardInterrupt:
        # The command has stopped cleanly on the signal; Python raises it on return.
        code = 130
    sys.exit(code)


if __name__ == "__main__":
    main()
