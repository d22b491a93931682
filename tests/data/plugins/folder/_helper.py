"""Starts with ``_``: never loaded as a plugin from ``--plugins-dir``."""

raise RuntimeError("_helper.py must not be loaded")
