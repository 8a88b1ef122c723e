"""``python -m nanoptera``: the command line (:mod:`nanoptera.reports.entry`)."""
from nanoptera.reports.entry import main

raise SystemExit(main())
