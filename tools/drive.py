from kitti_affordance.cli.drive import main

raise SystemExit(main())
