"""``python -m afford``: the same as the ``afford`` command."""

from afford.cli import main

raise SystemExit(main())
