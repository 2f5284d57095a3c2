from kitti_affordance.cli.prepare_kitti import main

raise SystemExit(main())
