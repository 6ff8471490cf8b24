"""``python -m hexa_sym.cli``: the ``hexa`` command."""
import sys

from hexa_sym.cli import main

sys.exit(main())
