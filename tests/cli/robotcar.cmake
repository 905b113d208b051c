# Golden and broken-input tests of `dgconvert robotcar` on samples/robotcar (docs/source-robotcar.md).
set(RSAMPLE "@SRC@/samples/robotcar/2014-12-09-13-21-02")
set(RRUN "@WORK@/2014-12-09-13-21-02")
set(RCOPY "file(COPY ${RSAMPLE} DESTINATION @WORK@)\n")
set(DGC "@BIN@/dgconvert")

dgkit_cli_test(NAME robotcar.convert_sample
  COMMAND ${DGC} robotcar ${RSAMPLE} -o @WORK@/ds
  STDOUT_MATCH "^converted 1 sequence\\(s\\), 112 frames \\(112 images written, 0 reused\\) -> .*/ds\nQA findings: 0\n$")

dgkit_cli_test(NAME robotcar.validate_info_ade
  COMMAND sh -c "${DGC} robotcar ${RSAMPLE} -o ds --crop 0,200,1280,760 >/dev/null && ${DGC} validate ds && ${DGC} info ds && @BIN@/dgeval --ade --dataset ds --baseline cv"
  STDOUT_MATCH "ds: valid dgkit dataset v1, 1 sequence\\(s\\), 112 frames, 113 files checksummed\nsource robotcar, frame enu\n.*environments: 2014-12-09-13-21-02 \\(112 frames\\).*\nall +0\\.[0-9]+ +1\\.9[0-9]+ ")

dgkit_cli_test(NAME robotcar.env_poses_reference
  COMMAND sh -c "${DGC} robotcar ${RSAMPLE} -o ds --poses ins --env oxford --images reference >/dev/null && ${DGC} validate ds && ${DGC} info ds"
  STDOUT_MATCH "valid dgkit dataset.*environments: oxford \\(112 frames\\)")

dgkit_cli_test(NAME robotcar.zero_padded_stamps
  SETUP "${RCOPY}file(READ ${RRUN}/stereo.timestamps t)\nstring(REGEX REPLACE \"\\n([0-9])\" \"\\n000\\\\1\" t \"000\${t}\")\nfile(WRITE ${RRUN}/stereo.timestamps \"\${t}\")"
  COMMAND ${DGC} robotcar ${RRUN} -o ds
  STDOUT_MATCH "112 frames \\(112 images written")

dgkit_cli_test(NAME robotcar.ins_status_is_qa
  SETUP "${RCOPY}file(READ ${RRUN}/gps/ins.csv t)\nstring(REGEX REPLACE \"(1418131262100000|1418131262120000),INS_SOLUTION_GOOD\" \"\\\\1,INS_ALIGNMENT_COMPLETE\" t \"\${t}\")\nfile(WRITE ${RRUN}/gps/ins.csv \"\${t}\")"
  COMMAND ${DGC} robotcar ${RRUN} -o ds
  STDOUT_MATCH "112 frames.*QA findings: 1"
  STDERR_MATCH "^dgconvert: warning: 2014-12-09-13-21-02: ins_status: [^ ]*/gps/ins.csv lines 7-8 \\(2 rows\\): INS_ALIGNMENT_COMPLETE, not INS_SOLUTION_GOOD\n$")

dgkit_cli_test(NAME robotcar.missing_chunk_and_vo_gap
  SETUP "${RCOPY}file(GLOB imgs ${RRUN}/stereo/centre/*.png)\nlist(SUBLIST imgs 56 56 imgs)\nfile(REMOVE \${imgs})\nfile(STRINGS ${RRUN}/vo/vo.csv vo)\nlist(REMOVE_AT vo 20)\nlist(JOIN vo \"\\n\" vo)\nfile(WRITE ${RRUN}/vo/vo.csv \"\${vo}\\n\")"
  COMMAND ${DGC} robotcar ${RRUN} -o ds
  STDOUT_MATCH "56 frames"
  STDERR_MATCH "vo_gap: [^ ]*/vo/vo.csv line 21: destination .* VO chain restarted\n.*missing_chunk: chunk 2: none of its 56 stereo/centre images were downloaded")

dgkit_cli_test(NAME robotcar.broken.truncated_ins_row
  SETUP "${RCOPY}file(READ ${RRUN}/gps/ins.csv t)\nstring(REGEX REPLACE \"\\n(1418131262200000,[^,]*,[^,]*,[^,]*),[^\\n]*\" \"\\n\\\\1\" t \"\${t}\")\nfile(WRITE ${RRUN}/gps/ins.csv \"\${t}\")"
  COMMAND ${DGC} robotcar ${RRUN} -o ds
  EXIT 1 STDERR_MATCH "^dgconvert: error: file '[^']*/gps/ins.csv' line 12: expected 15 comma-separated columns, found 4 \\(truncated row\\?\\)\n$")

dgkit_cli_test(NAME robotcar.broken.vo_wrong_column_count
  SETUP "${RCOPY}file(READ ${RRUN}/vo/vo.csv t)\nstring(REGEX REPLACE \"\\n(1418131262125000,[^\\n]*)\" \"\\n\\\\1,0.5\" t \"\${t}\")\nfile(WRITE ${RRUN}/vo/vo.csv \"\${t}\")"
  COMMAND ${DGC} robotcar ${RRUN} -o ds
  EXIT 1 STDERR_MATCH "^dgconvert: error: file '[^']*/vo/vo.csv' line 3: expected 8 comma-separated columns, found 9\n$")

dgkit_cli_test(NAME robotcar.broken.nan_yaw
  SETUP "${RCOPY}file(READ ${RRUN}/gps/ins.csv t)\nstring(REGEX REPLACE \"\\n(1418131262040000,[^\\n]*),[^,\\n]*\" \"\\n\\\\1,nan\" t \"\${t}\")\nfile(WRITE ${RRUN}/gps/ins.csv \"\${t}\")"
  COMMAND ${DGC} robotcar ${RRUN} -o ds
  EXIT 1 STDERR_MATCH "^dgconvert: error: file '[^']*/gps/ins.csv' line 4: column 'yaw': expected a finite number, got 'nan'\n$")

dgkit_cli_test(NAME robotcar.broken.float_timestamp
  SETUP "${RCOPY}file(READ ${RRUN}/stereo.timestamps t)\nstring(REGEX REPLACE \"^([0-9]+)\" \"1.418131262e15\" t \"\${t}\")\nfile(WRITE ${RRUN}/stereo.timestamps \"\${t}\")"
  COMMAND ${DGC} robotcar ${RRUN} -o ds
  EXIT 1 STDERR_MATCH "stereo.timestamps' line 1: column 'timestamp': expected UNIX microseconds")

dgkit_cli_test(NAME robotcar.missing_run
  COMMAND ${DGC} robotcar @WORK@/no-such-run -o ds
  EXIT 1 STDERR_MATCH "^dgconvert: error: file '[^']*/no-such-run': RobotCar run folder not found\n$")

dgkit_cli_test(NAME robotcar.bad_poses_option
  COMMAND ${DGC} robotcar ${RSAMPLE} -o ds --poses gps
  EXIT 2 STDERR_MATCH "^dgconvert: error: --poses = 'gps': expected ins, vo or vo\\+ins\n$")

dgkit_cli_test(NAME robotcar.bad_crop_option
  COMMAND ${DGC} robotcar ${RSAMPLE} -o ds --crop 0,200,1280,900
  EXIT 2 STDERR_MATCH "^dgconvert: error: --crop = 0,200,1280,900: does not fit the 1280x960 stereo/centre image\n$")
