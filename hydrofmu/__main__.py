"""``python -m hydrofmu``: the same as the ``hydrofmu`` command."""
import sys

from .cli import main

sys.exit(main())
