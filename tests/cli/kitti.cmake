# Golden and broken-input tests of `dgconvert kitti`, `validate` and `info` on samples/kitti.
set(KDRIVE "@WORK@/2011_09_26/2011_09_26_drive_0000_sync")
set(KCOPY "file(COPY @SRC@/samples/kitti/2011_09_26 DESTINATION @WORK@)\n")
set(DGC "@BIN@/dgconvert")

dgkit_cli_test(NAME kitti.convert_sample
  COMMAND ${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o @WORK@/ds
  STDOUT_MATCH "^converted 1 sequence\\(s\\), 154 frames \\(154 images written, 0 reused\\) -> .*/ds\nQA findings: 0\n$")

dgkit_cli_test(NAME kitti.convert_validate_info_json
  COMMAND sh -c "${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o ds --json >/dev/null && ${DGC} validate ds && ${DGC} info ds --json"
  STDOUT_MATCH "ds: valid dgkit dataset v1, 1 sequence\\(s\\), 154 frames, 155 files checksummed\n.*\"frames\": 154,.*\"frames_by_env\": {[ \n]*\"kitti\": 154")

# The state a kill leaves: images renamed into place, the journal, no manifest.
dgkit_cli_test(NAME kitti.rerun_resumes_identically
  COMMAND sh -c "${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o ds >/dev/null && cp ds/dataset.json a.json && grep '\"recipe\"' a.json | sed -e 's/^ */{/' -e 's/,*$/}/' > ds/.dgkit-journal.json && rm ds/dataset.json ds/images/*/00000000[1-4]*.png && touch ds/images/x.png.1-2.dgkit-tmp && ${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o ds && cmp a.json ds/dataset.json && ls -A ds"
  STDOUT_MATCH "\\(40 images written, 114 reused\\).*\ndataset.json\nframes.csv\nimages\n$")

# A real kill -9 at some point of the run, then the same command: identical result, no leftovers.
dgkit_cli_test(NAME kitti.kill_and_rerun
  COMMAND sh -c "${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o ds --threads 1 >/dev/null && mv ds full && (${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o ds --threads 1 >/dev/null & pid=$! && sleep 0.25 && kill -9 $pid && wait $pid || true) 2>/dev/null && ${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o ds --threads 1 >/dev/null && diff -r full ds && find ds -name '*.dgkit-tmp' -o -name '.dgkit-journal.json' | wc -l"
  STDOUT_MATCH "^0\n$")

dgkit_cli_test(NAME kitti.env_and_mercator
  COMMAND sh -c "${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o ds --env 2011_09_26_drive_0000_sync=karlsruhe --frame kitti-mercator --images reference >/dev/null && ${DGC} info ds"
  STDOUT_MATCH "source kitti, frame kitti-mercator\n.*environments: karlsruhe \\(154 frames\\)")

dgkit_cli_test(NAME kitti.missing_image_is_qa
  SETUP "${KCOPY}file(REMOVE ${KDRIVE}/image_02/data/0000000007.png)"
  COMMAND ${DGC} kitti ${KDRIVE} -o ds
  STDOUT_MATCH "153 frames.*QA findings: 2"
  STDERR_MATCH "warning: 2011_09_26_drive_0000_sync: missing_image: .*0000000007.png\n.*warning: .*: gap: images: 0.[12][0-9]* s before record 8")

dgkit_cli_test(NAME kitti.strict_turns_qa_into_error
  SETUP "${KCOPY}file(REMOVE ${KDRIVE}/image_02/data/0000000007.png)"
  COMMAND ${DGC} kitti ${KDRIVE} -o ds --strict
  EXIT 1 STDERR_MATCH "^dgconvert: error: 2 QA finding\\(s\\) with strict = true; first: 2011_09_26_drive_0000_sync: missing_image")

dgkit_cli_test(NAME kitti.count_mismatch
  SETUP "${KCOPY}file(STRINGS ${KDRIVE}/oxts/timestamps.txt ts)\nlist(SUBLIST ts 0 150 ts)\nlist(JOIN ts \"\\n\" ts)\nfile(WRITE ${KDRIVE}/oxts/timestamps.txt \"\${ts}\\n\")"
  COMMAND ${DGC} kitti ${KDRIVE} -o ds
  STDOUT_MATCH "150 frames"
  STDERR_MATCH "count_mismatch: 150 OXTS stamps vs 154 image_02 stamps.*no_pose: image time .* outside the pose range")

dgkit_cli_test(NAME kitti.broken.truncated_oxts
  SETUP "${KCOPY}file(WRITE ${KDRIVE}/oxts/data/0000000005.txt \"49.0112 8.42 112.8 0.02 0.00 -1.2 -3.3\")"
  COMMAND ${DGC} kitti ${KDRIVE} -o ds
  EXIT 1 STDERR_MATCH "^dgconvert: error: file '[^']*/oxts/data/0000000005.txt' line 1: OXTS packet: expected 30 values, found 7 \\(truncated\\?\\)\n$")

dgkit_cli_test(NAME kitti.broken.non_numeric_oxts
  SETUP "${KCOPY}file(READ ${KDRIVE}/oxts/data/0000000009.txt p)\nstring(REGEX REPLACE \"^([^ ]+ [^ ]+ [^ ]+) [^ ]+\" \"\\\\1 abc\" p \"\${p}\")\nfile(WRITE ${KDRIVE}/oxts/data/0000000009.txt \"\${p}\")"
  COMMAND ${DGC} kitti ${KDRIVE} -o ds
  EXIT 1 STDERR_MATCH "0000000009.txt' line 1: OXTS field 4 'roll': expected a finite number, got 'abc'")

dgkit_cli_test(NAME kitti.broken.nan_oxts
  SETUP "${KCOPY}file(READ ${KDRIVE}/oxts/data/0000000002.txt p)\nstring(REGEX REPLACE \"^[^ ]+\" \"nan\" p \"\${p}\")\nfile(WRITE ${KDRIVE}/oxts/data/0000000002.txt \"\${p}\")"
  COMMAND ${DGC} kitti ${KDRIVE} -o ds
  EXIT 1 STDERR_MATCH "0000000002.txt' line 1: OXTS field 1 'lat': expected a finite number, got 'nan'")

dgkit_cli_test(NAME kitti.broken.bad_timestamp
  SETUP "${KCOPY}file(STRINGS ${KDRIVE}/image_02/timestamps.txt ts)\nlist(TRANSFORM ts REPLACE \"^2011-09-26 11:02:26.16\" \"2011-09-26 11:02:2x.16\")\nlist(JOIN ts \"\\n\" ts)\nfile(WRITE ${KDRIVE}/image_02/timestamps.txt \"\${ts}\\n\")"
  COMMAND ${DGC} kitti ${KDRIVE} -o ds
  EXIT 1 STDERR_MATCH "image_02/timestamps.txt' line 3: expected a timestamp 'YYYY-MM-DD HH:MM:SS.fffffffff', got '2011-09-26 11:02:2x.16")

dgkit_cli_test(NAME kitti.broken.missing_folder
  SETUP "${KCOPY}file(REMOVE_RECURSE ${KDRIVE}/oxts/data)"
  COMMAND ${DGC} kitti ${KDRIVE} -o ds
  EXIT 1 STDERR_MATCH "file '[^']*/oxts/data': missing folder \\(expected a KITTI raw drive layout\\)")

dgkit_cli_test(NAME kitti.broken.missing_drive
  COMMAND ${DGC} kitti @WORK@/nope -o ds
  EXIT 1 STDERR_MATCH "file '[^']*/nope': KITTI drive folder not found")

dgkit_cli_test(NAME kitti.broken.no_half_written_output
  SETUP "${KCOPY}file(WRITE ${KDRIVE}/oxts/data/0000000150.txt \"1 2 3\")"
  COMMAND sh -c "${DGC} kitti ${KDRIVE} -o ds || echo rc=$? && ls -A ds 2>&1 | head -1"
  STDOUT_MATCH "^rc=1\nls: cannot access 'ds'"
  STDERR_MATCH "0000000150.txt' line 1: OXTS packet: expected 30 values, found 3")

dgkit_cli_test(NAME kitti.usage.unknown_option
  COMMAND ${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o ds --speed 3
  EXIT 2 STDERR_MATCH "^dgconvert: error: The following argument")

dgkit_cli_test(NAME kitti.usage.bad_camera
  COMMAND ${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o ds --camera image_07
  EXIT 2 STDERR_MATCH "--camera: image_07 not in")

dgkit_cli_test(NAME kitti.usage.output_holds_other_dataset
  COMMAND sh -c "${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o ds > /dev/null && ${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o ds --width 200 --height 100"
  EXIT 2 STDERR_MATCH "holds a dataset made with different inputs or options; set the overwrite option to replace it")

dgkit_cli_test(NAME kitti.usage.output_not_empty
  SETUP "file(WRITE @WORK@/ds/notes.txt \"mine\")"
  COMMAND ${DGC} kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o ds --overwrite
  EXIT 2 STDERR_MATCH "is not empty and holds no dgkit dataset")

# validate: tampered datasets
set(MAKE_DS "execute_process(COMMAND @BIN@/dgconvert kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o @WORK@/ds OUTPUT_QUIET)\n")
dgkit_cli_test(NAME validate.broken.checksum
  SETUP "${MAKE_DS}file(WRITE @WORK@/ds/images/2011_09_26_drive_0000_sync/0000000003.png \"garbage, not the png\")"
  COMMAND ${DGC} validate ds
  EXIT 1 STDERR_MATCH "dataset.json': listed file 'images/2011_09_26_drive_0000_sync/0000000003.png' has 20 bytes, manifest says [0-9]+")

dgkit_cli_test(NAME validate.broken.frames_csv_edited
  SETUP "${MAKE_DS}file(READ @WORK@/ds/frames.csv c)\nstring(REPLACE \",kitti\\n\" \",kittx\\n\" c \"\${c}\")\nfile(WRITE @WORK@/ds/frames.csv \"\${c}\")"
  COMMAND ${DGC} validate ds --json
  EXIT 1 STDOUT_MATCH "\"valid\": false" STDERR_MATCH "checksum mismatch for 'frames.csv'")

dgkit_cli_test(NAME validate.broken.missing_manifest
  COMMAND ${DGC} validate @SRC@/samples
  EXIT 1 STDERR_MATCH "samples/dataset.json': missing: not a dgkit dataset")
