# Golden, resume and training tests of `dgconvert bench2drive` on samples/bench2drive
# (docs/source-bench2drive.md). Broken inputs: tests/broken/dgconvert/bench2drive_*.
set(B2D "@SRC@/samples/bench2drive")
set(B2DA "${B2D}/AccidentTwoWays_Town01_Route101_Weather3")
set(B2DP "${B2D}/ParkingExit_Town01_Route102_Weather9")
set(DGC "@BIN@/dgconvert")

# Both clips, environments by weather (the default), the town's georeference from --xodr-dir;
# the constant-velocity baseline scores on the converted poses.
dgkit_cli_test(NAME bench2drive.convert_validate_info
  COMMAND sh -c "${DGC} bench2drive ${B2DA} ${B2DP} --xodr-dir @SRC@/tests/fixtures/carla -o ds && ${DGC} validate ds && ${DGC} info ds && /usr/bin/python3 -c 'print(__import__(\"json\").load(open(\"ds/dataset.json\"))[\"frame\"][\"origin\"])' && @BIN@/dgeval --ade --dataset ds --baseline cv"
  STDOUT_MATCH "^converted 2 sequence\\(s\\), 100 frames \\(100 images written, 0 reused\\) -> ds\nQA findings: 0\nds: valid dgkit dataset v1, 2 sequence\\(s\\), 100 frames, 101 files checksummed\nsource bench2drive, frame enu\n2 sequence\\(s\\), 100 frames, 9\\.8 s, 58\\.8 m, speed 5\\.00\\.\\.7\\.00 m/s\nenvironments: Weather3 \\(50 frames\\) Weather9 \\(50 frames\\)\n.*{'lat': 49\\.0, 'lon': 8\\.0, 'alt': 0\\.0}\n.*all +")

dgkit_cli_test(NAME bench2drive.env_by_town_and_scenario
  COMMAND sh -c "${DGC} bench2drive ${B2DA} ${B2DP} --env-by town -o t > /dev/null && ${DGC} info t && ${DGC} bench2drive ${B2DA} ${B2DP} --env-by scenario --env ParkingExit_Town01_Route102_Weather9=parking -o s > /dev/null && ${DGC} info s"
  STDOUT_MATCH "environments: Town01 \\(100 frames\\)\n.*environments: AccidentTwoWays \\(50 frames\\) parking \\(50 frames\\)\n")

# Same drive as samples/carla's Town01_route0 (20 Hz there, 10 Hz here): the two converters give
# the same poses at the same times (one rule for CARLA's left-handed world).
dgkit_cli_test(NAME bench2drive.same_poses_as_carla
  COMMAND sh -c "${DGC} bench2drive ${B2DA} --xodr-dir @SRC@/tests/fixtures/carla -o b > /dev/null && ${DGC} carla @SRC@/samples/carla/Town01_route0 --xodr @SRC@/tests/fixtures/carla/Town01.xodr -o c > /dev/null && /usr/bin/python3 @SRC@/tests/cli/same_poses.py b/frames.csv c/frames.csv"
  STDOUT_MATCH "^50 common times, position max [0-9.]+e(-1[0-9]|-0[6-9]|\\+00) m, yaw max [0-9.]+e(-1[0-9]|-0[6-9]|\\+00) rad\n$")

dgkit_cli_test(NAME bench2drive.pose_box_and_tolerances
  COMMAND sh -c "${DGC} bench2drive ${B2DA} --pose box -o ds --json && ${DGC} bench2drive ${B2DA} -o bad --heading-tolerance 0"
  EXIT 2 STDOUT_MATCH "\"frames\": 50,"
  STDERR_MATCH "^dgconvert: error: --heading-tolerance = 0: expected a positive angle\n$")

dgkit_cli_test(NAME bench2drive.usage.bad_env_by
  COMMAND ${DGC} bench2drive ${B2DA} -o ds --env-by colour
  EXIT 2 STDERR_MATCH "^dgconvert: error: --env-by = 'colour': expected weather, town or scenario\n$")

dgkit_cli_test(NAME bench2drive.no_map_of_the_town
  COMMAND ${DGC} bench2drive ${B2DA} --xodr-dir @SRC@/samples -o ds
  EXIT 1 STDERR_MATCH "^dgconvert: error: file '[^']*/samples/Town01\\.xodr': no OpenDRIVE map of Town01 \\(TownNN\\.xodr in the folder of town maps\\)\n$")

dgkit_cli_test(NAME bench2drive.kill_rerun
  COMMAND @SRC@/tests/cli/kill_rerun.sh ds -- ${DGC} bench2drive ${B2DA} ${B2DP} -o ds --threads 1 --width 1280 --height 640
  STDOUT_MATCH "^kill_rerun: [0-9]+ of [0-9]+ kills landed at random points \\(seed [0-9]+, points( 0\\.[0-9]+)+\\), every rerun identical to the reference\n$")

# Route maps from the town's OpenDRIVE file (dgraster: not in builds without rasterize): the
# clip follows Town01's lanes, so every crop has road and the graph route at the ego.
dgkit_cli_test(NAME bench2drive.town01_route_maps
  COMMAND sh -c "${DGC} bench2drive ${B2DA} -o ds --xodr-dir @SRC@/tests/fixtures/carla >/dev/null && @BIN@/dgraster batch --dataset ds --map @SRC@/tests/fixtures/carla/Town01.xodr --route graph --no-progress >/dev/null && /usr/bin/python3 @SRC@/tests/cli/crops_on_road.py ds"
  STDOUT_MATCH "^50 crops, ego on road 50, on route 50\n$")

# Cross-source training (dgtrain: release builds): a Bench2Drive dataset trains beside a KITTI one,
# the environments stay distinct, and predict scores on the Bench2Drive one.
dgkit_cli_test(NAME bench2drive.trains_beside_kitti
  SETUP "execute_process(COMMAND @BIN@/dgconvert kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o @WORK@/k OUTPUT_QUIET)\nexecute_process(COMMAND @BIN@/dgconvert bench2drive ${B2DA} ${B2DP} -o @WORK@/b OUTPUT_QUIET)\n"
  COMMAND sh -c "@BIN@/dgtrain e2e-nt --dataset k --dataset b -o run --steps 3 --batch 4 --threads 2 2> /dev/null > /dev/null && /usr/bin/python3 @SRC@/tests/cli/show_train_config.py run/config.json && @BIN@/dgtrain predict --model run/model.pt --dataset b -o p.csv && @BIN@/dgeval --ade --dataset b --pred p.csv --by env"
  STDOUT_MATCH "^envs Weather3 Weather9 kitti . datasets k b . single False\nwrote 100 predicted frames .*Weather3 .*Weather9 "
  STDERR_MATCH "dgtrain: warning: no route maps in [a-z]+/routemaps: training on the camera image alone")
