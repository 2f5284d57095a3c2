from kitti_affordance.cli.perceive import main

if __name__ == "__main__":
    raise SystemExit(main())
