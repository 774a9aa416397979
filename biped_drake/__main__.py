"""`python -m biped_drake` runs the CLI."""

from biped_drake.cli import main

raise SystemExit(main())
