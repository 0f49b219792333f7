"""``python -m skinlab``: the command line, :func:`skinlab.cli.main`."""

from skinlab.cli import main

raise SystemExit(main())
