from graspsim.cli import main

raise SystemExit(main())
