"""``python -m reut``: the ``reut`` command (:func:`reut._entry.main`)."""

import sys

from ._entry import main

if __name__ == "__main__":
    sys.exit(main())
