# Golden and broken-input tests of `dgalign traj` on tests/fixtures/align (made by a known
# transform of ref.tum, see the files' first lines) and on a dataset converted from samples/kitti.
set(DGA "@BIN@/dgalign")
set(FX "@SRC@/tests/fixtures/align")
set(STATS_HEAD " +rmse +mean +median +std +min +max\n")
set(ZERO_ROW " +0\\.000000 +0\\.000000 +0\\.000000 +0\\.000000 +0\\.000000 +0\\.000000\n")

dgkit_cli_test(NAME align.traj.sim3_tum_text
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_sim3.tum --dof sim3 --t-offset -0.5
  STDOUT_MATCH "pairs: 35 \\(reference 40 poses, estimate 35; \\|dt\\| <= 0\\.01 s, offset -0\\.5 s, max \\|dt\\| 0 s\\)\nalignment: sim3 on 35 pairs\nscale: 2\\.000000\ntransform \\(estimate -> reference\\):\n +1\\.725460 +-1\\.000000 +0\\.150958 +5\\.000000\n +0\\.996195 +1\\.732051 +0\\.087156 +-3\\.000000\n +-0\\.174311 +0\\.000000 +1\\.992389 +1\\.000000\n +0\\.000000 +0\\.000000 +0\\.000000 +1\\.000000\n${STATS_HEAD}APE trans \\(m\\)${ZERO_ROW}APE rot \\(deg\\)${ZERO_ROW}RPE trans \\(m\\)${ZERO_ROW}RPE rot \\(deg\\)${ZERO_ROW}RPE over 1 frames: 34 pairs\n$")

dgkit_cli_test(NAME align.traj.sim3_kitti_json
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_sim3.kitti --est-times ${FX}/est_sim3.times
    --dof sim3 --t-offset -0.5 --format json
  STDOUT_MATCH "^{\n  \"dof\": \"sim3\",\n  \"transform\": \\[\n    \\[\n      1\\.72545983[0-9]*,.*\"rotation\": \\[\n    \\[\n      0\\.86272991[0-9]*,.*\"scale\": (2\\.0|1\\.9999999[0-9]*|2\\.0000000[0-9]*),\n  \"pairs\": 35,.*\"ape\": {\n    \"trans\": {\n      \"rmse\": [0-9.e-]+,.*\"rpe\": {\n    \"trans\": {.*\"rot_deg\": {.*\"n\": 34\n.*\"provenance\": {")

dgkit_cli_test(NAME align.traj.yaw
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_yaw.tum --dof yaw
  STDOUT_MATCH "alignment: yaw on 40 pairs\nscale: 1\\.000000\ntransform \\(estimate -> reference\\):\n +0\\.766044 +0\\.642788 +0\\.000000 +2\\.000000\n +-0\\.642788 +0\\.766044 +0\\.000000 +1\\.000000\n +0\\.000000 +0\\.000000 +1\\.000000 +-0\\.500000\n.*APE trans \\(m\\)${ZERO_ROW}")

dgkit_cli_test(NAME align.traj.origin_and_first_n
  COMMAND sh -c "${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_yaw.tum --dof origin && ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_yaw.tum --n-align 3 --delta 2 --delta-unit m --all-pairs"
  STDOUT_MATCH "alignment: origin on 1 pairs\n.*APE trans \\(m\\)${ZERO_ROW}.*alignment: se3 on 3 pairs\n.*APE trans \\(m\\)${ZERO_ROW}.*RPE over 2 m, all pairs: [0-9]+ pairs\n$")

dgkit_cli_test(NAME align.traj.se3_cannot_scale
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_sim3.tum --t-offset -0.5
  STDOUT_MATCH "scale: 1\\.000000\n.*APE trans \\(m\\) +0\\.947[0-9]+ ")

dgkit_cli_test(NAME align.traj.output_file
  COMMAND sh -c "${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_yaw.tum --dof yaw --format json -o r.json && grep -c scale r.json"
  STDOUT_MATCH "^1\n$")

set(MAKE_DS "execute_process(COMMAND @BIN@/dgconvert kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o @WORK@/ds OUTPUT_QUIET)\n")
dgkit_cli_test(NAME align.traj.dataset_onto_itself
  SETUP "${MAKE_DS}"
  COMMAND ${DGA} traj --ref ds --est ds:2011_09_26_drive_0000_sync
  STDOUT_MATCH "pairs: 154 \\(reference 154 poses, estimate 154;.*APE trans \\(m\\)${ZERO_ROW}APE rot \\(deg\\)${ZERO_ROW}")

dgkit_cli_test(NAME align.broken.no_pairs
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_sim3.tum --t-offset 100
  EXIT 1 STDERR_MATCH "^dgalign: error: no estimate pose of '.*est_sim3.tum' lies within 0\\.01 s of a reference pose .*see --t-offset and --t-max-diff\\)\n$")

dgkit_cli_test(NAME align.broken.dataset_sequence
  SETUP "${MAKE_DS}"
  COMMAND ${DGA} traj --ref ds:drive_9 --est ds
  EXIT 1 STDERR_MATCH "^dgalign: error: file 'ds': has no sequence 'drive_9'\n$")

dgkit_cli_test(NAME align.broken.bad_quaternion
  SETUP "file(WRITE @WORK@/bad.tum \"# header\\n1 0 0 0 0 0 0 1\\n2 0 0 0 0.5 0 0 0.5\\n\")"
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est bad.tum
  EXIT 1 STDERR_MATCH "^dgalign: error: file 'bad.tum' line 3: quaternion \\(qx qy qz qw\\) has norm 0\\.707[0-9]*, expected 1 \\(within 0\\.01\\)\n$")

dgkit_cli_test(NAME align.broken.truncated_kitti
  SETUP "file(WRITE @WORK@/p.txt \"1 0 0 0 0 1 0 0 0 0 1 0\\n1 0 0 0 0 1 0 0 0 0\\n\")\nfile(WRITE @WORK@/t.txt \"0\\n0.1\\n\")"
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est p.txt --est-times t.txt
  EXIT 1 STDERR_MATCH "^dgalign: error: file 'p.txt' line 2: expected 12 values \\(3x4 row-major \\[R \\| t\\], KITTI\\), got 10\n$")

dgkit_cli_test(NAME align.broken.kitti_without_times
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_sim3.kitti
  EXIT 2 STDERR_MATCH "is a KITTI pose file: give its timestamps file \\(--ref-times/--est-times\\)\n$")

dgkit_cli_test(NAME align.broken.missing_file
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est nope.tum
  EXIT 1 STDERR_MATCH "^dgalign: error: .*nope\\.tum")

dgkit_cli_test(NAME align.usage.bad_dof
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_yaw.tum --dof se2
  EXIT 2 STDERR_MATCH "--dof: expected se3, sim3, yaw or origin, got 'se2'")

dgkit_cli_test(NAME align.usage.bad_delta
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_yaw.tum --delta 0
  EXIT 2 STDERR_MATCH "^dgalign: error: --delta: expected a whole number of frames >= 1, got 0\n$")
