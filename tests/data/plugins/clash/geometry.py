"""Named like the built-in 'geometry' plugin: the clash is found before this is imported."""

raise RuntimeError("clash/geometry.py must not be imported")
