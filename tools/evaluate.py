from kitti_affordance.cli.evaluate import main
raise SystemExit(main())
