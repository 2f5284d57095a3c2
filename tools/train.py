from kitti_affordance.cli.train import main
raise SystemExit(main())
