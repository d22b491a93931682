"""The plugin hooks: every hook a plugin may implement, with what it receives.

A plugin is a module (or any object) with functions named like these hooks and marked
with :data:`sceneconv.plugin.hookimpl`. Built-in plugins use exactly this API (they
import only :mod:`sceneconv.plugin`), and are loaded exactly like third-party ones: from
the ``sceneconv`` entry-point group.

Life of one conversion (hooks in call order):

1. ``sceneconv_add_options`` when the command line is built: a plugin's options.
2. ``sceneconv_register_handlers`` once per plugin manager: claim keyword paths, declare
   bulk lists and object keywords.
3. the event loop: every top-level block, as soon as the reader has it, goes to the
   handlers of its path, then its children to theirs (see :mod:`sceneconv.core.dispatch`).
4. ``sceneconv_scene_built`` once the file is read: cross-block fix-ups.
5. ``sceneconv_emit``: write the Maya fragments.

Options a plugin adds arrive in ``ctx.options.plugin`` under the argparse ``dest`` name
(``ctx.options.get(dest, default)``). A hook or handler that raises anything but a
:class:`~sceneconv.core.errors.SceneconvError` stops the file's conversion with an error
that names the plugin (and, for a handler, the keyword path and ``path:line:col``).
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

import pluggy

if TYPE_CHECKING:
    from sceneconv.core.context import ConvertContext
    from sceneconv.core.dispatch import HandlerRegistry
    from sceneconv.core.model import Scene
    from sceneconv.core.writer import MaWriter

hookspec = pluggy.HookspecMarker("sceneconv")
#: Marks a plugin's hook implementations: ``@hookimpl`` (``tryfirst=True`` etc. as in pluggy).
hookimpl = pluggy.HookimplMarker("sceneconv")


@hookspec
def sceneconv_add_options(group: argparse._ArgumentGroup) -> None:
    """Add command-line options to ``sceneconv convert``.

    :param group: an argparse argument group named after the plugin. Prefix long option
        names with the plugin's name or feature (``--bake-animation``,
        ``--texture-root``) and give every option a default: the library API passes
        options as a dict and a missing key must mean that default.
    """


@hookspec
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    """Claim ASE keyword paths and declare the keywords the reader must know.

    :param register: a :class:`~sceneconv.core.dispatch.HandlerRegistry`.

    * ``register(path, func, consumes=(), *, after=(), before=(), done=False)``: ``path`` is a keyword path without
      stars (``"GEOMOBJECT/MESH"``), or ``"*/SUFFIX"`` for a block under any parent
      (``"*/TM_ANIMATION"``). ``func(block, ctx)`` is called with the
      :class:`~sceneconv.core.blocks.Block` and the
      :class:`~sceneconv.core.context.ConvertContext` (``ctx.keyword_path`` is the
      block's path, ``ctx.node`` the object it belongs to). ``consumes`` lists child
      keywords ``func`` reads itself (they are then not dispatched further and not
      reported as unhandled; ``ctx.unhandled(child)`` reports one after all). Handlers
      of one path run in registration order, but after those of the plugins named in
      ``after`` (``after="hierarchy"``: the object's node exists) and before those named
      in ``before``. ``done=True``: called once the block and all it holds have been
      dispatched (the object is complete).
    * ``register.bulk_list(keyword)``: the keyword's body is rows of numbers, kept as
      one string (``block.raw``) for one parse: ``ctx.parse(block, parse_rows,
      ROW_KEYWORD, width)``.
    * ``register.object(keyword, container=False)``: a block that stands at top level
      (or in a container such as ``*GROUP``, whose children get top-level paths).

    A handler that creates the thing its sub-blocks belong to sets it on the context
    (the hierarchy plugin sets ``ctx.node`` for every object block, ``ctx.group`` for
    ``*GROUP``), so handlers of sub-paths find it without importing each other.
    """


@hookspec
def sceneconv_scene_built(scene: Scene, ctx: ConvertContext) -> None:
    """Every block has been dispatched. Resolve what needs the whole file.

    The hierarchy plugin runs first (``tryfirst``): it links parents (a cycle is an error;
    every node got its unique Maya name, ``node.maya_name``, when its block was read, and
    each mesh its ``shape_name`` when its object was complete). Plugins that name Maya
    nodes of their own do it here too, through ``ctx.names.claim``. A plugin that will
    connect a node's channels adds their short names to ``node.driven`` here (a Maya plug
    takes one input: the light/camera aim constraints check it).

    :param scene: the :class:`~sceneconv.core.model.Scene` handlers filled.
    :param ctx: the conversion context.
    """


@hookspec
def sceneconv_emit(scene: Scene, writer: MaWriter, ctx: ConvertContext) -> None:
    """Write the Maya ASCII fragments for the part of ``scene`` this plugin owns.

    Use :class:`~sceneconv.core.writer.MaWriter` calls only (``create_node``, ``set``,
    ``connect``...): the writer quotes strings, checks names and orders sections, so
    the output is deterministic and safe whatever the input contained. The hierarchy
    plugin runs first (``tryfirst``): every node's transform exists when others run.

    :param scene: the resolved scene.
    :param writer: the ordered writer for this file.
    :param ctx: the conversion context.
    """
