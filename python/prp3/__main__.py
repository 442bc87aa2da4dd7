"""``python -m prp3``: the same as the ``prp3`` console command."""

from .cli import entry

entry()
