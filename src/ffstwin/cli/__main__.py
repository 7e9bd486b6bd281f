"""``python -m ffstwin.cli``: the ``ffstwin`` command."""

import sys

from ffstwin.cli import main

sys.exit(main())
