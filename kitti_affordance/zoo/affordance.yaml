name: affordance
file: affordance.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 1.0, input_scale 0.5) with gated outputs,
  read with mirror test-time averaging by default (issue 17''s eighteenth CPU step, set V7; options beyond
  the paper, docs/driving.md ''Gated outputs'', ''Column focus'', ''Frames near the state steps'' and
  ''Mirror augmentation''): each frame is also read flipped left-right, its raw outputs mirrored back
  and averaged with the frame''s own before decoding (twice one net''s time: 15.9x real time on one core,
  benchmarks/drive.py). Set T2 (zoo:affordance_t2) trained 2,000 iterations more with its recipe (to_LL,
  to_RR, to_L and to_R''s loss terms weighted 4x, the training frames whose host centre is within 0.15
  m of a state step drawn 3x as often) under data-order seed 7, configs/affordance_width1_focus4_boundary3_short_seed7.yaml
  (drv200''s 140,008 training frames, each also mirrored; a fresh Adam at lr 1e-4, cosine to 0 over the
  2,000, the weights'' moving average at decay 0.999), the averaged weights at 500 iterations, picked
  on val by Table 1''s mean ratio (0.736 on 2,000 of drv200''s val samples). By the rule written before
  its runs (docs/results.md ''Issue 17, eighteenth CPU step'', second question): the lower of the two
  short-schedule seeds on drv50''s whole val read with TTA (0.596; its sibling V8 0.641; T2 + TTA, zoo:affordance
  before it, 0.609), and on development roads 15-19 0 collisions, 0 s off road, smallest gap 5.12 m and
  time to contact 1.73 s, over 0.9x the lower of gt''s (13.19 m, 2.22 s) and T2 + TTA''s (5.32 m, 1.27
  s). It replaced T2 + TTA as zoo:affordance on 2026-12-22. Test, read with TTA: 10 of 13 columns at or
  under the paper''s ConvNet (mean ratio 0.678; over on to_LL 1.02x, to_RR 1.09x and to_L 1.01x; T2 +
  TTA 0.693 with 11 under); 200 km of evaluation roads 1000-1009 with TTA: 0 collisions, 0 s off road,
  p95 centre offset at most 0.123 m, smallest gap 8.69 m (road 1007; T2 + TTA 8.19 m, gt 4.95 m), smallest
  time to contact 1.39 s (road 1003; T2 + TTA 1.43 s, gt 1.16 s), hardest braking 5.0 m/s2, under the
  controller of bf885aa. On drv200''s whole test split (201 roads, drv50''s 50 among them; the reading
  of record from the nineteenth step): 12 of 13 at or under the paper, mean ratio 0.650, to_LL 0.189 m
  (1.008x; 90 % interval over resamples of whole roads 0.93-1.08x, at or under in 45 % of them). The
  default of drive --perception convnet and perceive (docs/results.md).'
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
  command: OMP_NUM_THREADS=1 train configs/affordance_width1_focus4_boundary3_short_seed7.yaml --data
    drv200 --work-dir aff_V7
  config: configs/affordance_width1_focus4_boundary3_short_seed7.yaml
  init_from: zoo:affordance_t2 (set T2; its tensors were zoo:affordance, read with TTA, when the run started)
  machine: 2-core AMD EPYC VM (Linux, torch 2.16 CPU), 1 thread; V8 (seed 8) trained on the other core
    beside it, and development drives for about 6 minutes; no GPU
  iterations: 2000
  best_iteration: 500
  minutes: 17.8
  stopped: iterations done
  best_val: 0.7361476828416399
metrics:
  split: test
  values:
    mae_angle: 0.0116
    mae_toMarking_LL: 0.1916
    mae_toMarking_ML: 0.0747
    mae_toMarking_MR: 0.0795
    mae_toMarking_RR: 0.1997
    mae_dist_LL: 3.7917
    mae_dist_MM: 2.614
    mae_dist_RR: 3.6922
    mae_toMarking_L: 0.3185
    mae_toMarking_M: 0.1649
    mae_toMarking_R: 0.2685
    mae_dist_L: 5.5712
    mae_dist_R: 5.6493
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.123
    drive_min_gap_m: 8.69
    drive_min_ttc_s: 1.39
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads), read with
    mirror TTA as shipped; drive on evaluation roads 1000-1009, 20 km each, without the blind-spot sensor,
    read with TTA
  command: evaluate --affordance aff_V7/best.pt --data drv50 --split test --mirror-tta --out eval_aff_V7_test_tta;
    OMP_NUM_THREADS=1 drive --perception convnet --checkpoint aff_V7/best.pt --config configs/drive_mirror_tta.yaml
    --km 20 --seeds 1000-1004 --out ev18_V7tta_a/drive.json (and 1005-1009 into ev18_V7tta_b, beside it)
code: main e9f61e4 (training, its config as committed there); drives on 48c3882
mirror_tta: true
size_bytes: 1702071
sha256: b16bb5b9a1251f5531479b0f2cb43dc5dc44d24f564c5da755735335b2785871
