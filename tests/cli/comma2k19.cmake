# Golden, pose and broken-input tests of `dgconvert comma2k19` on samples/comma2k19
# (docs/source-comma2k19.md). The sample's expected.csv is its generator's truth; comma2k19_check.py
# compares a converted dataset with it (positions, vehicle attitude, video frame numbers).
set(CS "@SRC@/samples/comma2k19")
set(CRAV "${CS}/Chunk_1/b0c9d2329ad1606b|2018-08-02--08-34-47/40")
set(CCIV "${CS}/Chunk_3/99c94dc769b5d96e_2018-05-01--08-13-53/12")
set(DGC "@BIN@/dgconvert")
set(CCHECK "/usr/bin/python3 @SRC@/tests/cli/comma2k19_check.py")
set(CCOPY "file(COPY ${CS}/camera_intrinsics.txt DESTINATION @WORK@/c)\nfile(COPY ${CS}/Chunk_3 DESTINATION @WORK@/c)\n")
set(CCOPYSEG "@WORK@/c/Chunk_3/99c94dc769b5d96e_2018-05-01--08-13-53/12")

dgkit_cli_test(NAME comma2k19.convert_validate_poses
  COMMAND sh -c "${DGC} comma2k19 '${CRAV}' ${CCIV} -o ds && ${DGC} validate ds && ${CCHECK} ds ${CS}"
  STDOUT_MATCH "^converted 2 sequence\\(s\\), 70 frames \\(70 images written, 0 reused\\) -> ds\nQA findings: 0\nds: valid dgkit dataset v1, 2 sequence\\(s\\), 70 frames, 71 files checksummed\n2 sequences, 70 frames: poses, headings and video frames match\n$")

# The check fails without the mount correction: the attitude is then the camera's (1.5 deg right,
# 2 deg down of the travel direction), the heading 1.5 deg = 26 mrad off.
dgkit_cli_test(NAME comma2k19.mount_none_keeps_the_camera_heading
  COMMAND sh -c "${DGC} comma2k19 ${CCIV} -o ds --mount none >/dev/null && ${CCHECK} ds ${CS} || echo check failed"
  STDOUT_MATCH "attitude off by 4\\.3[0-9]e-02 rad \\(heading -2\\.6[0-9]e-02 rad\\)\ncheck failed\n$")

dgkit_cli_test(NAME comma2k19.env_by_car_chunk_and_label
  COMMAND sh -c "${DGC} comma2k19 '${CRAV}' ${CCIV} -o a >/dev/null && ${DGC} comma2k19 '${CRAV}' ${CCIV} -o b --env-by chunk >/dev/null && ${DGC} comma2k19 '${CRAV}' ${CCIV} -o c --env 99c94dc769b5d96e_2018-05-01--08-13-53_12=bayshore >/dev/null && ${DGC} info a && ${DGC} info b && ${DGC} info c --json"
  STDOUT_MATCH "source comma2k19.*environments: civic \\(30 frames\\) rav4 \\(40 frames\\).*environments: chunk1 \\(40 frames\\) chunk3 \\(30 frames\\).*\"frames_by_env\": {\n *\"bayshore\": 30,\n *\"rav4\": 40\n")

dgkit_cli_test(NAME comma2k19.video_one_frame_short_is_a_finding
  SETUP "${CCOPY}execute_process(COMMAND /usr/bin/python3 -c \"import numpy as n,sys\nfor f in ('times','positions','orientations','velocities'):\n p=sys.argv[1]+'/global_pose/frame_'+f\n a=n.load(p)\n n.save(open(p,'wb'),n.concatenate([a,a[-1:]+(0.05 if f=='times' else 0)]))\" ${CCOPYSEG})"
  COMMAND ${DGC} comma2k19 ${CCOPYSEG} -o ds
  STDOUT_MATCH "30 frames \\(30 images written, 0 reused\\).*QA findings: 1"
  STDERR_MATCH "^dgconvert: warning: 99c94dc769b5d96e_2018-05-01--08-13-53_12: frame_count: [^\n]*/video.hevc has 30 frames, global_pose/frame_times 31: frames paired by index from the first. the 1 unpaired pose\\(s\\) at the end left out\n$")

dgkit_cli_test(NAME comma2k19.strict_refuses_the_count_mismatch
  SETUP "${CCOPY}execute_process(COMMAND /usr/bin/python3 -c \"import numpy as n,sys\nfor f in ('times','positions','orientations','velocities'):\n p=sys.argv[1]+'/global_pose/frame_'+f\n a=n.load(p)[:-1]
 n.save(open(p,'wb'),a)\" ${CCOPYSEG})"
  COMMAND sh -c "${DGC} comma2k19 ${CCOPYSEG} -o ds --strict || test ! -e ds && echo nothing written"
  STDOUT_MATCH "^nothing written\n$"
  STDERR_MATCH "^dgconvert: error: 1 QA finding\\(s\\) with strict = true. first: [^\n]*frame_count: [^\n]*has 30 frames, global_pose/frame_times 29[^\n]*\n$")

dgkit_cli_test(NAME comma2k19.reference_mode_refused
  COMMAND ${DGC} comma2k19 ${CCIV} -o ds --images reference
  EXIT 2 STDERR_MATCH "^dgconvert: error: --images = 'reference': sequence '99c94dc769b5d96e_2018-05-01--08-13-53_12' has its frames in a video \\([^\n]*/video.hevc\\), which only 'copy' can store\n$")

dgkit_cli_test(NAME comma2k19.env_by_chunk_needs_a_chunk
  SETUP "file(COPY ${CS}/Chunk_3/99c94dc769b5d96e_2018-05-01--08-13-53 DESTINATION @WORK@/flat)\n"
  COMMAND ${DGC} comma2k19 @WORK@/flat/99c94dc769b5d96e_2018-05-01--08-13-53/12 -o ds --env-by chunk
  EXIT 2 STDERR_MATCH "^dgconvert: error: --env-by = chunk: segment '[^']*/12' is in no Chunk_N folder \\(give its label as env instead\\)\n$")

dgkit_cli_test(NAME comma2k19.bad_env_by
  COMMAND ${DGC} comma2k19 ${CCIV} -o ds --env-by weather
  EXIT 2 STDERR_MATCH "^dgconvert: error: --env-by = 'weather': expected car or chunk\n$")

# Killed at random points and rerun: the result equals an uninterrupted run's (issue #9's rule).
dgkit_cli_test(NAME comma2k19.kill_rerun
  COMMAND @SRC@/tests/cli/kill_rerun.sh ds -- ${DGC} comma2k19 ${CCIV} -o ds --threads 1 --width 640 --height 320
  STDOUT_MATCH "^kill_rerun: [0-9]+ of [0-9]+ kills landed at random points \\(seed [0-9]+, points( 0\\.[0-9]+)+\\), every rerun identical to the reference\n$")
