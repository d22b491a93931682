"""Placeholder: this plugin is being written (see the issue tracker)."""
