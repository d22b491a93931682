from sceneconv.cli import main

raise SystemExit(main())
