name: affordance_t4
file: affordance_t4.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 1.0, input_scale 0.5) with gated outputs
  (issue 17''s seventeenth CPU step, set T4; options beyond the paper, docs/driving.md ''Gated outputs'',
  ''Column focus'' and ''Frames near the state steps''): set R (zoo:affordance_r) trained 6,000 iterations
  more with its recipe (to_LL, to_RR, to_L and to_R''s loss terms weighted 4x) under data-order seed 4,
  the training frames whose host centre is within 0.15 m of a state step drawn 3x as often, configs/affordance_width1_focus4_boundary3_seed4.yaml
  (drv200''s 140,008 training frames, each also mirrored; a fresh Adam at lr 1e-4, cosine to 0, the weights''
  moving average at decay 0.999). These are the averaged weights at 6,000 iterations, picked on val by
  Table 1''s mean ratio (0.769 on 2,000 of drv200''s val samples). drv50''s whole val: 0.654 read plain,
  0.615 read with mirror TTA. Not shipped as zoo:affordance: its development drives with mirror TTA missed
  the seventeenth step''s margin bars (docs/results.md). Read plain by default (its spec says so); test
  0.745 plain, 0.692 with --mirror-tta. Kept as the starting weights of configs/affordance_width1_focus4_boundary3_continue_t4.yaml
  (the eighteenth step).'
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
  command: OMP_NUM_THREADS=1 train configs/affordance_width1_focus4_boundary3_seed4.yaml --data drv200
    --work-dir aff_T4
  config: configs/affordance_width1_focus4_boundary3_seed4.yaml
  init_from: zoo:affordance_r (set R)
  machine: 2-core AMD EPYC VM (Linux, torch 2.16 CPU), 1 thread; T3 (seed 3) trained on the other core
    beside it; no GPU
  iterations: 6000
  best_iteration: 6000
  minutes: 33.5
  stopped: iterations done
  best_val: 0.7687686559650136
metrics:
  split: test
  values:
    mae_angle: 0.013
    mae_toMarking_LL: 0.1968
    mae_toMarking_ML: 0.0797
    mae_toMarking_MR: 0.0846
    mae_toMarking_RR: 0.2046
    mae_dist_LL: 4.1177
    mae_dist_MM: 2.955
    mae_dist_RR: 3.8511
    mae_toMarking_L: 0.3624
    mae_toMarking_M: 0.1965
    mae_toMarking_R: 0.3066
    mae_dist_L: 6.5093
    mae_dist_R: 6.3838
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads), read plain
  command: evaluate --affordance aff_T4/best.pt --data drv50 --split test --out eval_aff_T4_test
code: main c5d47c0 (the seventeenth step's sampling; configs as committed then, seeds 3 and 4 bundled
  in the eighteenth step)
size_bytes: 1702071
sha256: d4ba7320f9a1f8f8fa248909261cc3ed488c90d20f81d9c3d3b52ec57651b74b
