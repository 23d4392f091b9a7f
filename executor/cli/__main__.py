"""``python -m executor.cli``: the ``fcgrasp`` command without the console script."""

from executor.cli import console

console()
