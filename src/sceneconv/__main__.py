from sceneconv.cli import run

run()
