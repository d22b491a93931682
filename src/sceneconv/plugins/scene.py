"""``*3DSMAX_ASCIIEXPORT``, ``*COMMENT``, ``*SCENE`` -> header, time unit, playback range."""

from __future__ import annotations

from sceneconv.plugin import hookimpl, HandlerRegistry, Block, ConvertContext, Scene, MaWriter

# Frame rates Maya 2018 has a named time unit for (currentUnit -t).
TIME_UNITS = {15: "game", 24: "film", 25: "pal", 30: "ntsc", 48: "show", 50: "palf",
              60: "ntscf"}
TIME_UNITS.update({n: f"{n}fps" for n in (2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 40, 75, 80, 100,
                                         120, 125, 150, 200, 240, 250, 300, 375, 400, 500,
                                         600, 750, 1200, 1500, 2000, 3000, 6000)})


@hookimpl
def sceneconv_register_handlers(register: HandlerRegistry) -> None:
    register("3DSMAX_ASCIIEXPORT", _header)
    register("COMMENT", _comment)
    register("SCENE", _scene, consumes=("SCENE_FILENAME", "SCENE_FIRSTFRAME", "SCENE_LASTFRAME",
                                        "SCENE_FRAMESPEED", "SCENE_TICKSPERFRAME"))


def _header(block: Block, ctx: ConvertContext) -> None:
    words = block.words()
    if words:
        try:
            version = float(words[0])
        except ValueError:
            ctx.problem(f"unreadable export version {words[0]!r}", block, code="scene.bad-version")
            return
        if version > 200:
            ctx.problem(f"export version {words[0]} is newer than 200; read as 200", block,
                        code="scene.newer-version")


def _comment(block: Block, ctx: ConvertContext) -> None:
    if not ctx.scene.info.comment:
        ctx.scene.info.comment = block.text()


def _scene(block: Block, ctx: ConvertContext) -> None:
    info = ctx.scene.info
    info.file_name = block.get_text("SCENE_FILENAME", "") or ""
    info.first_frame = block.get_int("SCENE_FIRSTFRAME", info.first_frame) or 0
    info.last_frame = block.get_int("SCENE_LASTFRAME", info.last_frame) or 0
    speed = block.get_int("SCENE_FRAMESPEED", info.frame_speed)
    ticks = block.get_int("SCENE_TICKSPERFRAME", info.ticks_per_frame)
    if speed is not None and speed > 0:
        info.frame_speed = speed
    else:
        ctx.problem(f"invalid SCENE_FRAMESPEED {speed}; using 30", block,
                    code="scene.bad-frame-speed")
    if ticks is not None and ticks > 0:
        info.ticks_per_frame = ticks
    else:
        ctx.problem(f"invalid SCENE_TICKSPERFRAME {ticks}; using 160", block,
                    code="scene.bad-ticks")
    if info.last_frame < info.first_frame:
        ctx.problem("SCENE_LASTFRAME is before SCENE_FIRSTFRAME; range swapped", block,
                    code="scene.range-swapped")
        info.first_frame, info.last_frame = info.last_frame, info.first_frame
    # Read for other plugins (a camera's background, an ambient light), not consumed: the
    # keywords stay in the unhandled report until a plugin writes them to Maya.
    for keyword, attr in (("SCENE_BACKGROUND_STATIC", "background"),
                          ("SCENE_AMBIENT_STATIC", "ambient")):
        rgb = block.get_numbers(keyword, 3)
        if rgb is not None:
            setattr(info, attr, (rgb[0], rgb[1], rgb[2]))


def time_unit(fps: int) -> str | None:
    return TIME_UNITS.get(fps)


@hookimpl
def sceneconv_emit(scene: Scene, writer: MaWriter, ctx: ConvertContext) -> None:
    info = scene.info
    unit = time_unit(info.frame_speed)
    if unit is None:
        ctx.problem(f"Maya has no time unit for {info.frame_speed} fps; using ntsc (30 fps),"
                    " key frame numbers are kept", code="scene.frame-rate")
        unit = "ntsc"
    writer.units(linear="centimeter", angle="degree", time=unit)
    if info.file_name:
        writer.file_info("sceneconv.sourceScene", info.file_name)
    if info.comment:
        writer.file_info("sceneconv.sourceComment", info.comment)
    first, last = info.first_frame, info.last_frame
    writer.script_node(
        "sceneConfigurationScriptNode",
        f"playbackOptions -min {first} -max {last} -ast {first} -aet {last} ", 6)
    writer.select_default(":time1").set(".o", first)
    if ctx.axes.up == "z":
        writer.script_node("sceneconvUpAxisScriptNode", 'upAxis -ax "z";', 2)
