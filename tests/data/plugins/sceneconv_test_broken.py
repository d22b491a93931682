"""Test plugin that cannot be imported: ``-p sceneconv_test_broken`` is a plugin error."""

raise RuntimeError("sceneconv_test_broken refuses to load")
