from kitti_affordance.cli.viz_activations import main

if __name__ == "__main__":
    raise SystemExit(main())
