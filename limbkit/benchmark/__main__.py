"""``python -m limbkit.benchmark``: see :func:`limbkit.benchmark.command.main`."""

from limbkit.benchmark.command import main

raise SystemExit(main())
