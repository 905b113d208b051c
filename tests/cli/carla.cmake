# Golden and broken-input tests of `dgconvert carla` on samples/carla (docs/source-carla.md).
set(CROUTE "@SRC@/samples/carla/Town01_route0")
set(CREC "@SRC@/samples/carla/recorder")
set(CCOPY "file(COPY ${CROUTE} DESTINATION @WORK@)\n")
set(DGC "@BIN@/dgconvert")

dgkit_cli_test(NAME carla.measurements_validate_ade
  COMMAND sh -c "${DGC} carla ${CROUTE} -o ds --xodr @SRC@/tests/fixtures/carla/Town01.xodr && ${DGC} validate ds && @BIN@/dgeval --ade --dataset ds --baseline cv"
  STDOUT_MATCH "^converted 1 sequence\\(s\\), 100 frames \\(100 images written, 0 reused\\) -> ds\nQA findings: 0\nds: valid dgkit dataset v1, 1 sequence\\(s\\), 100 frames, 101 files checksummed\n.*all +0\\.[0-9]+ +1\\.8[0-9]+ ")

dgkit_cli_test(NAME carla.recorder_env_from_map
  COMMAND sh -c "${DGC} carla ${CREC}/Town01_run.log --image-dir ${CREC}/images -o ds >/dev/null && ${DGC} validate ds && ${DGC} info ds"
  STDOUT_MATCH "100 frames.*source carla.*environments: Town01 \\(100 frames\\)")

dgkit_cli_test(NAME carla.recorder_unknown_packet_skipped
  SETUP "file(READ ${CREC}/Town01_run.log h HEX LIMIT 51)\nfile(READ ${CREC}/Town01_run.log rest HEX OFFSET 51)\nstring(APPEND h \"c8030000000a0b0c\" \"\${rest}\")\nstring(REGEX REPLACE \"([0-9a-f][0-9a-f])\" \"\\\\\\\\x\\\\1\" h \"\${h}\")\nfile(WRITE @WORK@/hex.txt \"\${h}\")\nexecute_process(COMMAND printf \"%b\" \"\${h}\" OUTPUT_FILE @WORK@/run.log)"
  COMMAND ${DGC} carla @WORK@/run.log --image-dir ${CREC}/images -o ds
  STDOUT_MATCH "100 frames.*QA findings: 1"
  STDERR_MATCH "^dgconvert: warning: run: unknown_packet: 1 packet\\(s\\) with unknown id 200 skipped by size\n$")

dgkit_cli_test(NAME carla.broken.packet_past_eof
  SETUP "file(READ ${CREC}/Town01_run.log h HEX LIMIT 51)\nstring(APPEND h \"06ff000000\")\nstring(REGEX REPLACE \"([0-9a-f][0-9a-f])\" \"\\\\\\\\x\\\\1\" h \"\${h}\")\nexecute_process(COMMAND printf \"%b\" \"\${h}\" OUTPUT_FILE @WORK@/run.log)"
  COMMAND ${DGC} carla @WORK@/run.log --image-dir ${CREC}/images -o ds
  EXIT 1 STDERR_MATCH "^dgconvert: error: file '[^']*/run.log': packet id 6 at byte offset 51: size 255 runs past the end of the file \\(56 bytes\\)\n$")

dgkit_cli_test(NAME carla.broken.nan_compass
  SETUP "${CCOPY}file(WRITE @WORK@/Town01_route0/measurements/0004.json \"{\\\"x\\\": 150.0, \\\"y\\\": 55.0, \\\"theta\\\": NaN, \\\"speed\\\": 7.0}\")"
  COMMAND ${DGC} carla @WORK@/Town01_route0 -o ds
  EXIT 1 STDERR_MATCH "^dgconvert: error: file '[^']*/measurements/0004.json': key 'theta': expected a finite number, got NaN/null\n$")

dgkit_cli_test(NAME carla.recorder_needs_image_dir
  COMMAND ${DGC} carla ${CREC}/Town01_run.log -o ds
  EXIT 2 STDERR_MATCH "^dgconvert: error: --image-dir: the recorder holds no images: give the folder of its frame-numbered images")

dgkit_cli_test(NAME carla.bad_fps
  COMMAND ${DGC} carla ${CROUTE} -o ds --fps 0
  EXIT 2 STDERR_MATCH "^dgconvert: error: --fps = 0: expected a positive frame rate\n$")

# Issue #3 spells the recorder's image folder `--images DIR`; it is the same as --image-dir.
dgkit_cli_test(NAME carla.recorder_images_flag
  COMMAND sh -c "${DGC} carla ${CREC}/Town01_run.log --images ${CREC}/images -o a && ${DGC} carla ${CREC}/Town01_run.log --image-dir ${CREC}/images -o b && cmp a/frames.csv b/frames.csv && echo same"
  STDOUT_MATCH "converted 1 sequence\\(s\\), [0-9]+ frames.*converted 1 sequence\\(s\\).*\nsame\n$")

# Issue 16's "done when": route maps for a converted CARLA drive from its town's OpenDRIVE map.
# Town01_route0 follows Town01's lanes: every crop has road and the graph route at the ego.
dgkit_cli_test(NAME carla.batch_town01_route_maps
  COMMAND sh -c "${DGC} carla ${CROUTE} -o ds --xodr @SRC@/tests/fixtures/carla/Town01.xodr >/dev/null && @BIN@/dgraster batch --dataset ds --map @SRC@/tests/fixtures/carla/Town01.xodr --route graph --no-progress >/dev/null && ${DGC} validate ds >/dev/null && /usr/bin/python3 @SRC@/tests/cli/crops_on_road.py ds"
  STDOUT_MATCH "^100 crops, ego on road 100, on route 100\n$")
