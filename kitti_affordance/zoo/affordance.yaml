name: affordance
file: affordance.pt
kind: affordance
description: 'The light affordance ConvNet (small net, width 1.0, input_scale 0.5) with gated outputs,
  read with mirror test-time averaging by default (issue 17''s eighteenth CPU step, set T2; options beyond
  the paper, docs/driving.md ''Gated outputs'', ''Column focus'', ''Frames near the state steps'' and
  ''Mirror augmentation''): each frame is also read flipped left-right, its raw outputs mirrored back
  and averaged with the frame''s own before decoding (twice one net''s time: 15.9x real time on one core,
  benchmarks/drive.py). The weights are zoo:affordance_t2''s: set R (zoo:affordance_r) trained 6,000 iterations
  more with its recipe (to_LL, to_RR, to_L and to_R''s loss terms weighted 4x) under data-order seed 2,
  the training frames whose host centre is within 0.15 m of a state step drawn 3x as often, configs/affordance_width1_focus4_boundary3_seed2.yaml
  (drv200''s 140,008 training frames, each also mirrored; a fresh Adam at lr 1e-4, cosine to 0, the weights''
  moving average at decay 0.999), the averaged weights at 1,000 iterations, picked on val by Table 1''s
  mean ratio (0.751 on 2,000 of drv200''s val samples). By the rule written before the drives that decided
  it (docs/results.md ''Issue 17, eighteenth CPU step''): the lowest ratio on drv50''s whole val read
  with TTA of the single nets (0.609; the shipped P2 + S2 0.659 read plain; the eighteenth step''s longer-trained
  U2 / U4 0.619 / 0.616), and on development roads 10-14 0 collisions, 0 s off road, smallest gap 3.57
  m and time to contact 0.88 s (road 11), over 0.9x the lower of gt''s (9.13 m, 2.17 s) and P2 + S2''s
  (1.77 m, 0.63 s). It replaced P2 + S2 (now zoo:affordance_p2s2) as zoo:affordance on 2026-12-21. Test,
  read with TTA: 11 of 13 columns at or under the paper''s ConvNet (mean ratio 0.693; over on to_RR 1.06x
  and to_L 1.07x; 0.740 read plain); 200 km of evaluation roads 1000-1009 with TTA: 0 collisions, 0 s
  off road, p95 centre offset 0.063-0.130 m, smallest gap 8.19 m (road 1003; P2 + S2 5.84 m, gt 4.95 m),
  smallest time to contact 1.43 s (road 1003; P2 + S2 1.08 s, gt 1.16 s), all under the controller of
  bf885aa. The default of drive --perception convnet and perceive (docs/results.md).'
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
    mae_angle: 0.0117
    mae_toMarking_LL: 0.1874
    mae_toMarking_ML: 0.0726
    mae_toMarking_MR: 0.0783
    mae_toMarking_RR: 0.1942
    mae_dist_LL: 3.7518
    mae_dist_MM: 2.6192
    mae_dist_RR: 3.5488
    mae_toMarking_L: 0.3389
    mae_toMarking_M: 0.1831
    mae_toMarking_R: 0.2933
    mae_dist_L: 6.0042
    mae_dist_R: 5.947
    drive_km: 200.01
    drive_collisions: 0
    drive_collisions_per_100km: 0.0
    drive_offroad_s: 0.0
    drive_p95_center_offset_max_m: 0.13
    drive_min_gap_m: 8.19
    drive_min_ttc_s: 1.43
  note: Table 1 layout (angle rad, the rest m) on drv50's 9,844 test frames (50 test roads), read with
    mirror TTA as shipped; drive on evaluation roads 1000-1009, 20 km each, without the blind-spot sensor,
    read with TTA
  command: evaluate --affordance aff_T2/best.pt --data drv50 --split test --mirror-tta --out eval_aff_T2_test_tta;
    OMP_NUM_THREADS=1 drive --perception convnet --checkpoint aff_T2/best.pt --config configs/drive_mirror_tta.yaml
    --km 20 --seeds 1000-1004 --out ev18_T2tta_a/drive.json (and 1005-1009 into ev18_T2tta_b, beside it)
code: main c5d47c0 (training); 0d04c43 (the eighteenth step's drives)
mirror_tta: true
size_bytes: 1702071
sha256: a4971d362196fc19488c4614126922b3c82ee413376de985eeb34a3a40d9f229
