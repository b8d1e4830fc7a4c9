"""``python -m pdegran`` runs the command line."""

from .cli import console

console()
