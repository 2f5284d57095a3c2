from kitti_affordance.cli.evaluate import main

if __name__ == "__main__":  # guard: spawned worker processes re-import this file
    raise SystemExit(main())
