from kitti_affordance.cli.make_synthetic_kitti import main
raise SystemExit(main())
