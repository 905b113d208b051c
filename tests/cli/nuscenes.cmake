# Golden, resume and training tests of `dgconvert nuscenes` on samples/nuscenes
# (docs/source-nuscenes.md). Broken inputs: tests/broken/dgconvert/nuscenes_*.
set(NSR "@SRC@/samples/nuscenes")
set(DGC "@BIN@/dgconvert")

# The two Singapore scenes in one dataset (environments by log.location), CAM_FRONT key frames
# and sweeps (49 images in 4 s), the map origin of the first scene's location.
dgkit_cli_test(NAME nuscenes.convert_validate_info
  COMMAND sh -c "${DGC} nuscenes ${NSR} --version v1.0-mini --location singapore-onenorth --location singapore-queenstown -o ds && ${DGC} validate ds && ${DGC} info ds && /usr/bin/python3 -c 'print(__import__(\"json\").load(open(\"ds/dataset.json\"))[\"frame\"][\"origin\"])' && @BIN@/dgeval --ade --dataset ds --baseline cv --by env"
  STDOUT_MATCH "^converted 2 sequence\\(s\\), 98 frames \\(98 images written, 0 reused\\) -> ds\nQA findings: 0\nds: valid dgkit dataset v1, 2 sequence\\(s\\), 98 frames, 99 files checksummed\nsource nuscenes, frame enu\n2 sequence\\(s\\), 98 frames, 8\\.0 s, 56\\.5 m, .*environments: singapore-onenorth \\(49 frames\\) singapore-queenstown \\(49 frames\\)\n.*{'lat': 1\\.2882100868743724, 'lon': 103\\.78475189208984, 'alt': 0\\.0}\n.*singapore-onenorth .*singapore-queenstown ")

# One scene, key frames only (2 Hz), named by --scene; --env SCENE=LABEL.
dgkit_cli_test(NAME nuscenes.scene_key_frames_env
  COMMAND sh -c "${DGC} nuscenes ${NSR} --scene scene-0001 --key-frames --env scene-0001=boston -o ds && ${DGC} info ds"
  STDOUT_MATCH "^converted 1 sequence\\(s\\), 9 frames .*environments: boston \\(9 frames\\)\n")

# Boston and Singapore are 15 000 km apart: one dataset, one ENU frame; refused with the remedy.
dgkit_cli_test(NAME nuscenes.usage.two_cities
  COMMAND ${DGC} nuscenes ${NSR} -o ds
  EXIT 2 STDERR_MATCH "^dgconvert: error: --location = \\(any\\): scenes scene-0001 and scene-0002 lie on maps more than 50 km apart, and one dataset has one ENU frame: convert each city into its own dataset\n$")

dgkit_cli_test(NAME nuscenes.usage.unknown_scene
  COMMAND ${DGC} nuscenes ${NSR} --scene scene-0404 -o ds
  EXIT 2 STDERR_MATCH "^dgconvert: error: --scene scene-0404: no scene of that name in [^ ]*/v1.0-mini/scene.json \\(3 scenes\\)\n$")

dgkit_cli_test(NAME nuscenes.no_such_version
  COMMAND ${DGC} nuscenes ${NSR} --version v1.0-trainval -o ds
  EXIT 1 STDERR_MATCH "^dgconvert: error: file '[^']*/v1.0-trainval': no tables folder DATAROOT/VERSION \\(version = 'v1.0-trainval'\\)\n$")

dgkit_cli_test(NAME nuscenes.kill_rerun
  COMMAND @SRC@/tests/cli/kill_rerun.sh ds -- ${DGC} nuscenes ${NSR} --location singapore-onenorth --location singapore-queenstown -o ds --threads 1 --width 1280 --height 640
  STDOUT_MATCH "^kill_rerun: [0-9]+ of [0-9]+ kills landed at random points \\(seed [0-9]+, points( 0\\.[0-9]+)+\\), every rerun identical to the reference\n$")

# Cross-source training (dgtrain: release builds): the Singapore dataset trains beside a KITTI
# one, the environments stay distinct, and predict scores the Boston scene (another city).
dgkit_cli_test(NAME nuscenes.trains_beside_kitti
  SETUP "execute_process(COMMAND @BIN@/dgconvert kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o @WORK@/k OUTPUT_QUIET)\nexecute_process(COMMAND @BIN@/dgconvert nuscenes ${NSR} --location singapore-onenorth --location singapore-queenstown -o @WORK@/sg OUTPUT_QUIET)\nexecute_process(COMMAND @BIN@/dgconvert nuscenes ${NSR} --location boston-seaport -o @WORK@/bos OUTPUT_QUIET)\n"
  COMMAND sh -c "@BIN@/dgtrain e2e-nt --dataset k --dataset sg -o run --steps 3 --batch 4 --threads 2 2> /dev/null > /dev/null && /usr/bin/python3 @SRC@/tests/cli/show_train_config.py run/config.json && @BIN@/dgtrain predict --model run/model.pt --dataset bos -o p.csv && @BIN@/dgeval --ade --dataset bos --pred p.csv --by env"
  STDOUT_MATCH "^envs kitti singapore-onenorth singapore-queenstown . datasets k sg . single False\nwrote 49 predicted frames .*boston-seaport "
  STDERR_MATCH "dgtrain: warning: no route maps in [a-z]+/routemaps: training on the camera image alone")
