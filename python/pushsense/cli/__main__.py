"""`python -m pushsense.cli`."""

import sys

from . import main

sys.exit(main())
