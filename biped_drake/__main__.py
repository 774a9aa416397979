"""`python -m biped_drake` runs the CLI."""

from .cli import main

raise SystemExit(main())
