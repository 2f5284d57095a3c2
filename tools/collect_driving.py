from kitti_affordance.cli.collect_driving import main

raise SystemExit(main())
