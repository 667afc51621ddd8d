"""``python -m explorer`` runs the failatlas CLI."""

from explorer.cli import main

raise SystemExit(main())
