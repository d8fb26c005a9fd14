"""``python -m dualspin.cli``: the same entry point as the ``dualspin`` command."""

import sys

from dualspin.__main__ import run

if __name__ == "__main__":
    sys.exit(run())
