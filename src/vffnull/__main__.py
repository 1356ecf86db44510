"""``python -m vffnull``: the ``vffnull`` command (see :mod:`vffnull.app.entry`)."""

import sys

from vffnull.app.entry import entry

if __name__ == "__main__":
    sys.exit(entry())
