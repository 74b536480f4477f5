"""``python -m seacrane``: the ``seacrane`` command."""

import sys

from seacrane.cli import main

if __name__ == "__main__":
    sys.exit(main())
