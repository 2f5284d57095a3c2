from kitti_affordance.cli.viz_response import main

if __name__ == "__main__":
    raise SystemExit(main())
