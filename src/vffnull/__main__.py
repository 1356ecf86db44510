"""``python -m vffnull``: the ``vffnull`` command (see :mod:`vffnull.app.cli`)."""

import sys

from vffnull.app.cli import entry

if __name__ == "__main__":
    sys.exit(entry())
