# Kill tests (issue #9): each command is killed with SIGKILL at five random points of its run
# (fractions of an uninterrupted run's wall time, drawn from a printed seed; DGKIT_KILL_SEED
# replays a draw), then run again; the result must equal the
# uninterrupted run's and no temporary file may be left (tests/cli/kill_rerun.sh).
set(KILL "@SRC@/tests/cli/kill_rerun.sh")

dgkit_cli_test(NAME hardening.kill.dgconvert_robotcar
  COMMAND ${KILL} ds -- @BIN@/dgconvert robotcar @SRC@/samples/robotcar/2014-12-09-13-21-02 -o ds --env robotcar --threads 1
  STDOUT_MATCH "^kill_rerun: [0-9]+ of [0-9]+ kills landed at random points \\(seed [0-9]+, points( 0\\.[0-9]+)+\\), every rerun identical to the reference\n$")

dgkit_cli_test(NAME hardening.kill.dgconvert_carla
  COMMAND ${KILL} ds -- @BIN@/dgconvert carla @SRC@/samples/carla/Town01_route0 -o ds --env carla --threads 1
  STDOUT_MATCH "^kill_rerun: [0-9]+ of [0-9]+ kills landed at random points \\(seed [0-9]+, points( 0\\.[0-9]+)+\\), every rerun identical to the reference\n$")

# dgraster batch writes into its input dataset: each run starts from a copy of the same one.
set(OXF "@SRC@/samples/osm/oxford.osm.bz2")
dgkit_cli_test(NAME hardening.kill.dgraster_batch
  SETUP "execute_process(COMMAND @BIN@/dgraster synth-drive --map ${OXF} --from 51.7616665,-1.2598773 --to 51.7578633,-1.2635662 --speed 10 --rate 2 -o @WORK@/template OUTPUT_QUIET)\n"
  COMMAND ${KILL} -t template ds -- @BIN@/dgraster batch --dataset ds --map ${OXF} --route graph --threads 1
  STDOUT_MATCH "^kill_rerun: [0-9]+ of [0-9]+ kills landed at random points \\(seed [0-9]+, points( 0\\.[0-9]+)+\\), every rerun identical to the reference\n$")

# dgtrain: the three-stage method (gan, latents, pretrain, finetune) with a checkpoint every
# 2 steps, re-run with --resume once last.pt exists; compared by tests/cli/compare_runs.py.
dgkit_cli_test(NAME hardening.kill.dgtrain_resume
  SETUP "execute_process(COMMAND @BIN@/dgconvert kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o @WORK@/kds OUTPUT_QUIET)\nfile(WRITE @WORK@/ck.json \"{\\\"checkpoint_every\\\": 2}\")\n"
  COMMAND ${KILL} -r --resume -w last.pt -c "/usr/bin/python3 @SRC@/tests/cli/compare_runs.py \$1 \$2" run --
    @BIN@/dgtrain ours --dataset kds -o run --config ck.json --steps 4 --gan-steps 4 --pretrain-steps 4
    --latent-steps 3 --batch 4 --threads 1
  STDOUT_MATCH "^kill_rerun: [0-9]+ of [0-9]+ kills landed at random points \\(seed [0-9]+, points( 0\\.[0-9]+)+\\), every rerun identical to the reference\n$")

# Broken inputs (tests/broken/<command>/<case>/, see tests/broken/README.md): one test per case,
# run by tests/broken/run_case.sh (exit status, message naming the file and record, no crash or
# sanitizer report, nothing written outside -o, no temporary file left).
file(GLOB DGKIT_BROKEN_CASES LIST_DIRECTORIES true CONFIGURE_DEPENDS
  RELATIVE ${PROJECT_SOURCE_DIR}/tests/broken ${PROJECT_SOURCE_DIR}/tests/broken/*/*)
foreach(c IN LISTS DGKIT_BROKEN_CASES)
  if(IS_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/broken/${c})
    string(REPLACE "/" "." n "${c}")
    # what the case runs (cmd, and setup when it has one), so a case of a left-out tool is skipped
    file(GLOB case_files ${PROJECT_SOURCE_DIR}/tests/broken/${c}/cmd ${PROJECT_SOURCE_DIR}/tests/broken/${c}/setup)
    set(case_cmd "")
    foreach(f IN LISTS case_files)
      file(READ ${f} text)
      string(APPEND case_cmd " ${text}")
    endforeach()
    string(REPLACE "$BIN/" "@BIN@/" case_cmd "${case_cmd}")
    string(REGEX REPLACE "[\";]" " " case_cmd "${case_cmd}")
    dgkit_cli_test(NAME broken.${n}
      COMMAND sh @SRC@/tests/broken/run_case.sh @SRC@/tests/broken/${c} @BIN@ @SRC@
      USES "${case_cmd}"
      STDOUT_MATCH "^${c}: exit [0-9]+: ")
  endif()
endforeach()

# Disk full, simulated with RLIMIT_FSIZE (ulimit -f, 512-byte blocks; SIGXFSZ ignored, so a
# write past the limit fails with EFBIG as on a full disk). A previous, valid dataset is
# replaced with --overwrite: the error names the file being written (exit 1) and the previous
# dataset is left byte-identical and valid, without temporaries or the staging folder. With
# 16 blocks the first image fails, with 48 the images fit and the manifest does not.
set(KSAMPLE "@SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync")
set(RSAMPLE "@SRC@/samples/robotcar/2014-12-09-13-21-02")
foreach(blocks 16 48)
  dgkit_cli_test(NAME hardening.disk_full.dgconvert_overwrite_${blocks}
    SETUP "execute_process(COMMAND @BIN@/dgconvert kitti ${KSAMPLE} -o @WORK@/ds OUTPUT_QUIET)\nexecute_process(COMMAND cp -a @WORK@/ds @WORK@/good)\n"
    COMMAND sh -c "(ulimit -f ${blocks} && trap '' XFSZ && exec @BIN@/dgconvert robotcar ${RSAMPLE} -o ds --env robotcar --overwrite --threads 1 >/dev/null) 2>err.txt || echo exit $? && cat err.txt && diff -r good ds && @BIN@/dgconvert validate ds && find ds -name '*.dgkit-tmp' -o -name .dgkit-staging -o -name .dgkit-journal.json | wc -l"
    STDOUT_MATCH "^exit 1\ndgconvert: error: file '[^']*ds/\\.dgkit-staging/[^']*(\\.png|frames\\.csv|dataset\\.json)': write failed: File too large\nds: valid dgkit dataset v1, 1 sequence\\(s\\), 154 frames.*\n0\n$")
endforeach()

# Without a limit the same replacement goes through (the staging folder swapped into place):
# the images and frames of a fresh conversion (dataset.json differs in its command line only).
dgkit_cli_test(NAME hardening.overwrite_replaces_via_staging
  SETUP "execute_process(COMMAND @BIN@/dgconvert kitti ${KSAMPLE} -o @WORK@/ds OUTPUT_QUIET)\n"
  COMMAND sh -c "@BIN@/dgconvert robotcar ${RSAMPLE} -o ds --env robotcar --overwrite --threads 1 >/dev/null && @BIN@/dgconvert robotcar ${RSAMPLE} -o fresh --env robotcar --threads 1 >/dev/null && diff -r fresh/images ds/images && cmp fresh/frames.csv ds/frames.csv && @BIN@/dgconvert validate ds && ls -A ds"
  STDOUT_MATCH "^ds: valid dgkit dataset v1, 1 sequence\\(s\\).*\ndataset.json\nframes.csv\nimages\n$")

# dgraster batch into a dataset on a full disk: the error names the crop, the dataset still
# validates, no temporaries; the same command afterwards (space freed) completes the set.
set(OXF2 "@SRC@/samples/osm/oxford.osm.bz2")
dgkit_cli_test(NAME hardening.disk_full.dgraster_batch
  SETUP "execute_process(COMMAND @BIN@/dgraster synth-drive --map ${OXF2} --from 51.7616665,-1.2598773 --to 51.7578633,-1.2635662 --speed 10 --rate 2 -o @WORK@/ds OUTPUT_QUIET)\n"
  COMMAND sh -c "(ulimit -f 2 && trap '' XFSZ && exec @BIN@/dgraster batch --dataset ds --map ${OXF2} --route graph --threads 1 >/dev/null) 2>err.txt || echo exit $? && cat err.txt && @BIN@/dgconvert validate ds && find ds -name '*.dgkit-tmp' | wc -l && @BIN@/dgraster batch --dataset ds --map ${OXF2} --route graph --threads 1"
  STDOUT_MATCH "^exit 1\ndgraster: error: file '[^']*ds/routemaps/default/[^']*': write failed: File too large\nds: valid dgkit dataset v1.*\n0\n.*crops: 168 of 168 frames, [0-9]+ written, [0-9]+ kept")
