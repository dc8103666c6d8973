"""``python -m sphfsi``: the command line, for environments where the ``sphfsi`` script is not on PATH."""

from .cli import main

raise SystemExit(main())
