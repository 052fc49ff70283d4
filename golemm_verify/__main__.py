"""``python -m golemm_verify`` is the ``golemm-verify`` command."""

import sys

from .cli import main

sys.exit(main())
