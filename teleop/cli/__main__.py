"""``python -m teleop.cli``: the ``glove-teleop`` console script."""

import sys

from teleop.cli.main import main

sys.exit(main())
