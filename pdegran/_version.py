"""The version of pdegran."""

__version__ = "0.3.0.dev0"
