from kitti_affordance.cli.prepare_kitti import main

if __name__ == "__main__":  # guard: spawned worker processes re-import this file
    raise SystemExit(main())
