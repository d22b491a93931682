"""The spine of sceneconv: reader, event loop, plugin host and writer.

Nothing in here knows about meshes, lights or cameras; features live in
:mod:`sceneconv.plugins` and in third-party plugins.
"""
