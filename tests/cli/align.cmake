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
  STDOUT_MATCH "alignment: origin on 1 pairs\n.*APE trans \\(m\\)${ZERO_ROW}.*alignment: se3 on 3 pairs\n.*APE trans \\(m\\)${ZERO_ROW}.*RPE over 2 m of estimate path, all pairs: [0-9]+ pairs\n$")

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
  EXIT 1 STDERR_MATCH "^dgalign: error: no estimate pose of '.*est_sim3.tum' lies within 0\\.01 s of a reference pose .*see t_offset_s and t_max_diff_s\\)\n$")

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
  EXIT 2 STDERR_MATCH "^dgalign: error: --est-times = '': '[^']*' is a KITTI pose file: give its timestamps file\n$")

dgkit_cli_test(NAME align.broken.missing_file
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est nope.tum
  EXIT 1 STDERR_MATCH "^dgalign: error: .*nope\\.tum")

dgkit_cli_test(NAME align.usage.bad_dof
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_yaw.tum --dof se2
  EXIT 2 STDERR_MATCH "^dgalign: error: --dof = 'se2': expected se3, sim3, yaw or origin\n$")

dgkit_cli_test(NAME align.usage.bad_delta
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_yaw.tum --delta 0
  EXIT 2 STDERR_MATCH "^dgalign: error: --delta = 0: expected a whole number of frames >= 1\n$")

# --- dgalign map: a synthetic drive along the Oxford map's roads (dgraster synth-drive; the
# bundled RobotCar sample is synthetic and does not follow the roads), moved off them by a known
# rigid transform (tests/cli/perturb_dataset.py: 2 deg about the centroid, then 3 m).
set(OXF "@SRC@/samples/osm/oxford.osm.bz2")
set(MAKE_OXDS "execute_process(COMMAND @BIN@/dgraster synth-drive --map ${OXF} --from 51.7616665,-1.2598773 --to 51.7578633,-1.2635662 --speed 10 --rate 5 -o @WORK@/ds OUTPUT_QUIET)\n")
set(PERTURB "execute_process(COMMAND /usr/bin/python3 @SRC@/tests/cli/perturb_dataset.py @WORK@/ds 2 2.4 -1.8)\n")
set(KEEP "file(COPY_FILE @WORK@/ds/dataset.json @WORK@/before.json)\n")
set(MAP_HEAD "sequence +poses +mean before +p95 before +mean after +p95 after +shift max +rot deg +iters +windows\n")

dgkit_cli_test(NAME align.map.oxford_writes_pose_set
  SETUP "${MAKE_OXDS}${PERTURB}"
  COMMAND sh -c "${DGA} map --dataset ds --map ${OXF} && @BIN@/dgconvert validate ds && head -1 ds/poses/icp/synthetic_0.csv && @BIN@/dgraster batch --dataset ds --map ${OXF} --poses icp --name icp --route none && grep -c poses ds/routemaps/icp/options.json"
  STDOUT_MATCH "^dgalign map: ds onto .*oxford\\.osm\\.bz2 \\(2d, lanes centre, max-corr 10 m, per sequence\\)\nmap: [0-9]+ points sampled every 0\\.5 m along [0-9]+ segments\n${MAP_HEAD}synthetic_0 +[0-9]+ +[2-9]\\.[0-9]+ +[0-9.]+ +0\\.[01][0-9]+ +[0-9.]+ +[0-9.]+ +[12]\\.[0-9]+ +[0-9]+ +-\nstatus: aligned -> pose set 'icp' \\(poses/icp/<sequence>\\.csv\\)\nds: valid dgkit dataset v1, 1 sequence\\(s\\), [0-9]+ frames, [0-9]+ files checksummed\nindex,t_ns,x,y,z,roll,pitch,yaw,vx,vy,vz,speed,lat,lon,alt\n.*crops: [0-9]+ of [0-9]+ frames, [0-9]+ written.*\n1\n$")

dgkit_cli_test(NAME align.map.json_dry_run_windows
  SETUP "${MAKE_OXDS}${PERTURB}${KEEP}"
  COMMAND sh -c "${DGA} map --dataset ds --map ${OXF} --window-m 150 --lanes left --dry-run --format json && cmp before.json ds/dataset.json && test ! -e ds/poses"
  STDOUT_MATCH "^{\n  \"map_points\": [0-9]+,.*\"message\": \"\",.*\"sequences\": \\[\n    {\n      \"after\": {.*\"windows\": \\[\n        {.*\"fallback\": .*\"status\": \"aligned\",\n  \"written\": false\n}\n$")

dgkit_cli_test(NAME align.map.already_aligned_writes_nothing
  SETUP "${MAKE_OXDS}${KEEP}"
  COMMAND sh -c "${DGA} map --dataset ds --map ${OXF} && cmp before.json ds/dataset.json && test ! -e ds/poses"
  STDOUT_MATCH "synthetic_0 +[0-9]+ +0\\.0[0-9]+ .*\nstatus: already aligned: the mean distance to the nearest road improves by less than min_gain_m = 0\\.01 m on every sequence: nothing to correct, no pose set written\n$")

# Refusals exit 1 and leave the dataset byte for byte; the chain then exits 7 only if so.
dgkit_cli_test(NAME align.map.refused_beyond_limits
  SETUP "${MAKE_OXDS}${PERTURB}${KEEP}"
  COMMAND sh -c "${DGA} map --dataset ds --map ${OXF} --max-shift 2 || cmp before.json ds/dataset.json && test ! -e ds/poses && exit 7"
  EXIT 7
  STDOUT_MATCH "  refused: beyond limits: the correction moves a pose by [0-9.]+ m \\(max_shift_m = 2\\.0+ m\\)\nstatus: refused: "
  STDERR_MATCH "^dgalign: error: refused, dataset unchanged: sequence 'synthetic_0': beyond limits: the correction moves a pose by [0-9.]+ m \\(max_shift_m = 2\\.0+ m\\)\n$")

dgkit_cli_test(NAME align.map.refused_not_converged
  SETUP "${MAKE_OXDS}execute_process(COMMAND /usr/bin/python3 @SRC@/tests/cli/perturb_dataset.py @WORK@/ds 0 0 25)\n${KEEP}"
  COMMAND sh -c "${DGA} map --dataset ds --map ${OXF} --max-corr 2 || cmp before.json ds/dataset.json && test ! -e ds/poses && exit 7"
  EXIT 7
  STDERR_MATCH "^dgalign: error: refused, dataset unchanged: sequence 'synthetic_0': not converged: ")

dgkit_cli_test(NAME align.map.existing_set_name
  SETUP "${MAKE_OXDS}${PERTURB}"
  COMMAND sh -c "${DGA} map --dataset ds --map ${OXF} >/dev/null && ${DGA} map --dataset ds --map ${OXF}"
  EXIT 2
  STDERR_MATCH "^dgalign: error: --name: the dataset already has a pose set 'icp' \\(pose sets are never overwritten: choose another name\\)\n$")

dgkit_cli_test(NAME align.broken.pose_set_changed
  SETUP "${MAKE_OXDS}${PERTURB}"
  COMMAND sh -c "${DGA} map --dataset ds --map ${OXF} >/dev/null && sed -i 3s/^1,/1,0/ ds/poses/icp/synthetic_0.csv && @BIN@/dgconvert validate ds"
  EXIT 1
  STDERR_MATCH "^dgconvert: error: file 'ds/dataset.json': listed file 'poses/icp/synthetic_0.csv' has [0-9]+ bytes, manifest says [0-9]+\n$")

dgkit_cli_test(NAME align.broken.unknown_pose_set
  SETUP "${MAKE_OXDS}"
  COMMAND @BIN@/dgraster batch --dataset ds --map ${OXF} --poses icp
  EXIT 1
  STDERR_MATCH "^dgraster: error: file 'ds/dataset.json': no pose set 'icp' \\(the dataset has none\\)\n$")

dgkit_cli_test(NAME align.broken.map_far_away
  SETUP "${MAKE_OXDS}execute_process(COMMAND /usr/bin/python3 @SRC@/tests/cli/perturb_dataset.py @WORK@/ds 0 50000 0)\n"
  COMMAND ${DGA} map --dataset ds --map ${OXF}
  EXIT 1
  STDERR_MATCH "^dgalign: error: no road of the map lies within the area of the poses .*is it the right map\\?\n$")

dgkit_cli_test(NAME align.usage.map_options
  COMMAND sh -c "${DGA} map --dataset ds --map m.osm --mode 4d"
  EXIT 2 STDERR_MATCH "^dgalign: error: --mode = '4d': expected 2d or 3d")

dgkit_cli_test(NAME align.usage.map_window
  SETUP "${MAKE_OXDS}"
  COMMAND ${DGA} map --dataset ds --map ${OXF} --window-m 5
  EXIT 2 STDERR_MATCH "^dgalign: error: --window-m = 5: must be 0 \\(per sequence\\) or in \\[10, 1e6\\] m\n$")

# --plot: one PNG, the top-down view (900x640) above the APE along the path (900x320).
dgkit_cli_test(NAME align.traj.plot_png
  COMMAND sh -c "${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_sim3.tum --dof sim3 --t-offset -0.5 -o rep.txt --plot t.png && od -An -tx1 -N8 t.png && od -An -tu4 --endian=big -j16 -N8 t.png && grep -c 'APE trans' rep.txt"
  STDOUT_MATCH "^ 89 50 4e 47 0d 0a 1a 0a\n +900 +960\n1\n$")
dgkit_cli_test(NAME align.traj.usage.plot_not_png
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_sim3.tum --plot t.jpg
  EXIT 2 STDERR_MATCH "--plot: must end in .png")

# The map options and warnings are every map reader's (tools/common/map_cli.cpp): dgraster's
# warning on a cut extract word for word, --strict-map and its alias --strict, --map-cache. On
# the KITTI sample, which dgconvert makes: these run in the nodeps build too (no dgraster there).
set(KITTI_DS "execute_process(COMMAND @BIN@/dgconvert kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o @WORK@/ds OUTPUT_QUIET)\n")
set(CUT_MAP "@SRC@/tests/fixtures/osm/missing_node.osm")
dgkit_cli_test(NAME align.map.cut_extract_warns_as_dgraster
  SETUP "${KITTI_DS}"
  COMMAND sh -c "${DGA} map --dataset ds --map ${CUT_MAP} --dry-run --map-cache g.bin > /dev/null || echo exit=$? && test -s g.bin && echo cache written"
  STDOUT_MATCH "^exit=1\ncache written\n$"
  STDERR_MATCH "^dgalign: warning: map '[^']*missing_node.osm': 1 drivable way\\(s\\) reference 1 node\\(s\\) not in the file \\(first: way 20 -> node 99\\)\\; kept their known parts \\(0 way\\(s\\) dropped\\)\n")
foreach(flag --strict-map --strict)
  dgkit_cli_test(NAME align.map.strict_${flag}
    SETUP "${KITTI_DS}"
    COMMAND ${DGA} map --dataset ds --map ${CUT_MAP} ${flag} --dry-run
    EXIT 1 STDERR_MATCH "^dgalign: error: file '[^']*missing_node.osm': way 20 references node 99, which is not in the file")
endforeach()

# Built without dgkit::align_map (DGKIT_WITH_PCL OFF): `dgalign map` is a
# usage error that says why, and --help notes it.
if(NOT DGKIT_BUILD_ALIGN_MAP)
  add_test(NAME cli.align.map_left_out
    COMMAND sh -c "'$<TARGET_FILE:dgalign>' map --dataset ds 2>&1; echo exit=$?; '$<TARGET_FILE:dgalign>' --help | tail -1")
  set_tests_properties(cli.align.map_left_out PROPERTIES PASS_REGULAR_EXPRESSION
    "^dgalign: error: this dgalign is built without 'dgalign map' \\(ICP onto the roads needs PCL: configure dgkit with DGKIT_WITH_PCL ON\\)\nexit=2\nNote: this dgalign is built without 'dgalign map'")
endif()

# One --format vocabulary: --json is --format json; other values name the choices.
dgkit_cli_test(NAME align.usage.json_is_format_json
  COMMAND sh -c "${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_yaw.tum --json > a.json && ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_yaw.tum --format json > b.json && grep -v -e '\"--json\"' -e '\"--format\",' -e '^ *\"json\"$' a.json > a2 && grep -v -e '\"--json\"' -e '\"--format\",' -e '^ *\"json\"$' b.json > b2 && cmp a2 b2 && grep -c '\"ape\"' a.json")
dgkit_cli_test(NAME align.usage.bad_format
  COMMAND ${DGA} traj --ref ${FX}/ref.tum --est ${FX}/est_yaw.tum --format xml
  EXIT 2 STDERR_MATCH "^dgalign: error: --format = 'xml': expected text or json\n$")
