name: affordance_t2
file: affordance_t2.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 1.0, input_scale 0.5) with gated outputs
  (issue 17''s seventeenth CPU step, set T2; options beyond the paper, docs/driving.md ''Gated outputs'',
  ''Column focus'' and ''Frames near the state steps''): set R (zoo:affordance_r) trained 6,000 iterations
  more with its recipe (to_LL, to_RR, to_L and to_R''s loss terms weighted 4x) under data-order seed 2,
  the training frames whose host centre is within 0.15 m of a state step drawn 3x as often, configs/affordance_width1_focus4_boundary3_seed2.yaml
  (drv200''s 140,008 training frames, each also mirrored; a fresh Adam at lr 1e-4, cosine to 0, the weights''
  moving average at decay 0.999). These are the averaged weights at 1,000 iterations, picked on val by
  Table 1''s mean ratio (0.751 on 2,000 of drv200''s val samples). drv50''s whole val: 0.664 read plain,
  0.609 read with mirror TTA. Not shipped as zoo:affordance: its development drives with mirror TTA missed
  the seventeenth step''s margin bars (docs/results.md). Read plain by default (its spec says so); test
  0.740 plain, 0.693 with --mirror-tta. Kept as the starting weights of configs/affordance_width1_focus4_boundary3_continue_t2.yaml
  and _short_seed7/8.yaml (the eighteenth step). Read with mirror TTA it was zoo:affordance for an hour of that
  step (development roads 10-14 passed its bar; 200 km of evaluation roads: 0 collisions, smallest gap 8.19 m),
  until V7.'
data:
  command: collect_driving --out drv200 --frames 200000 --seed 31 --workers 2 (configs/collect_driving.yaml);
    its first 50,000 rows equal drv50's, split by road
  seed: 31
  frames:
    train: 140008
    val: 20200
    test: 39792
  roads: 'train 705 roads, val 101, test 201 (1,007 episodes): collect report.json; scored on drv50''s
    9,844 test frames (its 50 test roads)'
training:
  command: OMP_NUM_THREADS=1 train configs/affordance_width1_focus4_boundary3_seed2.yaml --data drv200
    --work-dir aff_T2
  config: configs/affordance_width1_focus4_boundary3_seed2.yaml
  init_from: zoo:affordance_r (set R)
  machine: 2-core AMD EPYC VM (Linux, torch 2.16 CPU), 1 thread; T1 (seed 1) trained on the other core
    beside it; no GPU
  iterations: 6000
  best_iteration: 1000
  minutes: 29.0
  stopped: iterations done
  best_val: 0.7505385051432236
metrics:
  split: test
  values:
    mae_angle: 0.0129
    mae_toMarking_LL: 0.1929
    mae_toMarking_ML: 0.0786
    mae_toMarking_MR: 0.0878
    mae_toMarking_RR: 0.2034
    mae_dist_LL: 4.0929
    mae_dist_MM: 2.9451
    mae_dist_RR: 3.9209
    mae_toMarking_L: 0.3585
    mae_toMarking_M: 0.1927
    mae_toMarking_R: 0.2991
    mae_dist_L: 6.4904
    mae_dist_R: 6.4541
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads), read plain
  command: evaluate --affordance aff_T2/best.pt --data drv50 --split test --out eval_aff_T2_test
code: main c5d47c0 (the seventeenth step's sampling; configs as committed then)
size_bytes: 1702071
sha256: 24506e40f477e0c3f4b679c97e6e2b005fb04a3fa8b76c57be22125c92b094ac
