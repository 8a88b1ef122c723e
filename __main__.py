"""``python -m nanoptera``: the command line (:mod:`nanoptera.reports.cli`)."""
from nanoptera.reports.cli import main

raise SystemExit(main())
