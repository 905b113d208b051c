# Golden and broken-input tests of `dgeval` on a dataset converted from samples/kitti.
set(MAKE_DS "execute_process(COMMAND @BIN@/dgconvert kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o @WORK@/ds OUTPUT_QUIET)\n")
set(DGE "@BIN@/dgeval")
# A predictions file with the header and one good row, plus one row given by each test.
macro(pred_with name row)
  set(${name} "${MAKE_DS}file(WRITE @WORK@/p.csv \"sequence,index,t,x,y\\n2011_09_26_drive_0000_sync,0,0.1875,0.5,0\\n${row}\\n\")")
endmacro()

dgkit_cli_test(NAME eval.baseline_table
  SETUP "${MAKE_DS}"
  COMMAND ${DGE} --ade --dataset ds --baseline cv --by env
  STDOUT_MATCH "group +ADE +FDE +long +lat +scored +skipped\nall +1\\.[0-9]+ +3\\.[0-9]+ +[0-9.]+ +[0-9.]+ +123 +31\nenv=kitti +1\\.[0-9]+ .* 123 +31\nskipped: 31 future_incomplete")

dgkit_cli_test(NAME eval.predict_then_score_json
  SETUP "${MAKE_DS}"
  COMMAND sh -c "${DGE} predict --baseline cv --dataset ds -o p.csv && head -2 p.csv && ${DGE} --ade --dataset ds --pred p.csv --format json --by sequence"
  STDOUT_MATCH "wrote 154 predicted frames \\(2464 rows\\) to p.csv\nsequence,index,t,x,y\n2011_09_26_drive_0000_sync,0,0.1875,.*\"ade\": 1\\.[0-9]+,\n  \"fde\": 3\\.[0-9]+,\n  \"long_err\": [0-9.]+,\n  \"lat_err\": [0-9.]+,\n  \"scored\": 123,\n  \"skipped\": 31,.*\"by\": {\n    \"2011_09_26_drive_0000_sync\": {\n      \"ade\"")

dgkit_cli_test(NAME eval.csv_format
  SETUP "${MAKE_DS}"
  COMMAND ${DGE} --ade --dataset ds --baseline cv --format csv
  STDOUT_MATCH "^group,ade,fde,long_err,lat_err,scored,skipped,minade,minfde,miss_rate,brier_minfde,k\nall,1\\.[0-9]+,3\\.[0-9]+,[0-9.]+,[0-9.]+,123,31,1\\.[0-9]+,3\\.[0-9]+,0\\.[0-9]+,3\\.[0-9]+,1\n$")

pred_with(P_BAD_T "2011_09_26_drive_0000_sync,0,0.2,0.5,0")
dgkit_cli_test(NAME eval.broken.t_not_a_query_time SETUP "${P_BAD_T}"
  COMMAND ${DGE} --ade --dataset ds --pred p.csv
  EXIT 1 STDERR_MATCH "file 'p.csv' line 3: t 0.2 s matches no ground-truth query time \\(16 points over 3 s")

pred_with(P_BAD_FRAME "2011_09_26_drive_0000_sync,154,0.1875,0.5,0")
dgkit_cli_test(NAME eval.broken.frame_not_in_dataset SETUP "${P_BAD_FRAME}"
  COMMAND ${DGE} --ade --dataset ds --pred p.csv
  EXIT 1 STDERR_MATCH "file 'p.csv' line 3: frame 154 is not in sequence '2011_09_26_drive_0000_sync' \\(154 frames\\)")

pred_with(P_BAD_SEQ "drive_9,3,0.1875,0.5,0")
dgkit_cli_test(NAME eval.broken.unknown_sequence SETUP "${P_BAD_SEQ}"
  COMMAND ${DGE} --ade --dataset ds --pred p.csv
  EXIT 1 STDERR_MATCH "file 'p.csv' line 3: sequence 'drive_9' is not in the dataset")

pred_with(P_NAN "2011_09_26_drive_0000_sync,1,0.1875,nan,0")
dgkit_cli_test(NAME eval.broken.nan SETUP "${P_NAN}"
  COMMAND ${DGE} --ade --dataset ds --pred p.csv
  EXIT 1 STDERR_MATCH "file 'p.csv' line 3: column 'x': expected a finite number, got 'nan'")

pred_with(P_SHORT "2011_09_26_drive_0000_sync,1,0.1875")
dgkit_cli_test(NAME eval.broken.short_row SETUP "${P_SHORT}"
  COMMAND ${DGE} --ade --dataset ds --pred p.csv
  EXIT 1 STDERR_MATCH "file 'p.csv' line 3: expected 5 fields, found 3")

pred_with(P_DUP "2011_09_26_drive_0000_sync,0,0.1875,0.7,0")
dgkit_cli_test(NAME eval.broken.duplicate_point SETUP "${P_DUP}"
  COMMAND ${DGE} --ade --dataset ds --pred p.csv
  EXIT 1 STDERR_MATCH "file 'p.csv' line 3: duplicate point: t 0.1875 already given on line 2")

dgkit_cli_test(NAME eval.broken.missing_column
  SETUP "${MAKE_DS}file(WRITE @WORK@/p.csv \"sequence,index,x,y\\n\")"
  COMMAND ${DGE} --ade --dataset ds --pred p.csv
  EXIT 1 STDERR_MATCH "file 'p.csv' line 1: missing column 't'")

dgkit_cli_test(NAME eval.usage.no_action
  COMMAND ${DGE} --dataset ds
  EXIT 2 STDERR_MATCH "nothing to do: give --ade")

dgkit_cli_test(NAME eval.usage.pred_and_baseline
  SETUP "${MAKE_DS}"
  COMMAND ${DGE} --ade --dataset ds --baseline cv --pred x.csv
  EXIT 2 STDERR_MATCH "exactly one of --pred FILE or --baseline cv")

dgkit_cli_test(NAME eval.usage.bad_by
  SETUP "${MAKE_DS}"
  COMMAND ${DGE} --ade --dataset ds --baseline cv --by weather
  EXIT 2 STDERR_MATCH "^dgeval: error: --by = 'weather': expected none, env, sequence, turn or tag\n$")

# An invalid option value is named by its flag (the library names the options field).
dgkit_cli_test(NAME eval.usage.bad_turn_deg
  SETUP "${MAKE_DS}"
  COMMAND ${DGE} ade --dataset ds --baseline cv --turn-deg -5
  EXIT 2 STDERR_MATCH "^dgeval: error: --turn-deg = -5: expected a positive angle\n$")

dgkit_cli_test(NAME eval.usage.bad_accel_window
  SETUP "${MAKE_DS}"
  COMMAND ${DGE} predict --baseline ca --accel-window 11 --dataset ds -o p.csv
  EXIT 2 STDERR_MATCH "^dgeval: error: --accel-window = 11: must be in \\(0, 10\\] s\n$")

dgkit_cli_test(NAME eval.usage.bad_bootstrap
  SETUP "${MAKE_DS}"
  COMMAND ${DGE} compare CV,ds,p.csv --bootstrap -1
  EXIT 2 STDERR_MATCH "^dgeval: error: --bootstrap = -1: expected 0..100000 resamples\n$")

# `dgeval ade` and its alias `dgeval --ade` (tests/cli/ade_alias.sh): the same exit code, stdout
# and stderr byte for byte.
set(ALIAS sh @SRC@/tests/cli/ade_alias.sh @BIN@/dgeval)
set(P_MODES "${MAKE_DS}file(WRITE @WORK@/m.csv \"sequence,index,t,x,y,mode,prob\\n2011_09_26_drive_0000_sync,0,3,9,0,0,0.6\\n2011_09_26_drive_0000_sync,0,3,8,1,1,0.4\\n2011_09_26_drive_0000_sync,1,3,2,0,0,1\\n\")")
dgkit_cli_test(NAME eval.ade_alias.table SETUP "${MAKE_DS}"
  COMMAND ${ALIAS} --dataset ds --baseline cv --by env
  STDOUT_MATCH "^same: exit 0, [0-9]+ bytes of stdout, 0 of stderr\n$")
dgkit_cli_test(NAME eval.ade_alias.json_bootstrap SETUP "${MAKE_DS}"
  COMMAND ${ALIAS} --dataset ds --baseline ca --by turn --format json --bootstrap 20
  STDOUT_MATCH "^same: exit 0, [0-9]+ bytes of stdout, 0 of stderr\n$")
dgkit_cli_test(NAME eval.ade_alias.csv_modes SETUP "${P_MODES}"
  COMMAND ${ALIAS} --dataset ds --pred m.csv --format csv --by sequence --minade nuscenes --miss max --mask l5kit
  STDOUT_MATCH "^same: exit 0, [0-9]+ bytes of stdout, 0 of stderr\n$")
dgkit_cli_test(NAME eval.ade_alias.table_modes_to_file SETUP "${P_MODES}"
  COMMAND sh -c "sh @SRC@/tests/cli/ade_alias.sh @BIN@/dgeval --dataset ds --pred m.csv --bootstrap 10 -o out.txt && test -s out.txt"
  STDOUT_MATCH "^same: exit 0, 0 bytes of stdout, 0 of stderr\n$")
dgkit_cli_test(NAME eval.ade_alias.bad_data SETUP "${P_BAD_T}"
  COMMAND ${ALIAS} --dataset ds --pred p.csv
  STDOUT_MATCH "^same: exit 1, 0 bytes of stdout, [0-9]+ of stderr\n$")
dgkit_cli_test(NAME eval.ade_alias.bad_value SETUP "${MAKE_DS}"
  COMMAND ${ALIAS} --dataset ds --baseline cv --t-tolerance 0
  STDOUT_MATCH "^same: exit 2, 0 bytes of stdout, [0-9]+ of stderr\n$")
dgkit_cli_test(NAME eval.ade_subcommand.pred_and_baseline
  SETUP "${MAKE_DS}"
  COMMAND ${DGE} ade --dataset ds --baseline cv --pred x.csv
  EXIT 2 STDERR_MATCH "^dgeval: error: ade needs exactly one of --pred FILE or --baseline cv\\|ca\n$")
dgkit_cli_test(NAME eval.ade_subcommand.needs_dataset
  COMMAND ${DGE} ade --baseline cv
  EXIT 2 STDERR_MATCH "--dataset is required")

# compare: two methods on two domains (the sample converted twice with different labels).
set(TWO_DOMAINS "execute_process(COMMAND @BIN@/dgconvert kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o @WORK@/sun --env sunny OUTPUT_QUIET)
execute_process(COMMAND @BIN@/dgconvert kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o @WORK@/fog --env fog --frame kitti-mercator OUTPUT_QUIET)
execute_process(COMMAND @BIN@/dgeval predict --baseline cv --dataset @WORK@/sun -o @WORK@/cv_sun.csv OUTPUT_QUIET)
execute_process(COMMAND @BIN@/dgeval predict --baseline cv --dataset @WORK@/fog -o @WORK@/cv_fog.csv OUTPUT_QUIET)
file(WRITE @WORK@/zero.csv \"sequence,index,t,x,y\\n2011_09_26_drive_0000_sync,3,3,0,0\\n\")
")
dgkit_cli_test(NAME eval.compare_text SETUP "${TWO_DOMAINS}"
  COMMAND ${DGE} compare CV,sun,cv_sun.csv CV,fog,cv_fog.csv Still,sun,zero.csv --train-env sunny
  STDOUT_MATCH "^ADE \\[m\\] — lower is better; \\* best per column; \\+ training domain\n\nmethod +fog +sunny\\+ *\nCV +1\\.[0-9]+\\* +1\\.[0-9]+\\* *\nStill +- +[0-9.]+ *\n$")

dgkit_cli_test(NAME eval.compare_json_latex SETUP "${TWO_DOMAINS}"
  COMMAND sh -c "${DGE} compare CV,sun,cv_sun.csv Still,sun,zero.csv --metric fde --format json && ${DGE} compare CV,sun,cv_sun.csv --format latex"
  STDOUT_MATCH "\"metric\": \"fde\",.*\"Still\": {\n      \"sunny\": {\n        \"value\": [0-9.]+,\n        \"scored\": 1,\n        \"best\": false.*\\\\toprule\nMethod & sunny .*\\\\bottomrule")

dgkit_cli_test(NAME eval.compare.duplicate_run SETUP "${TWO_DOMAINS}"
  COMMAND ${DGE} compare CV,sun,cv_sun.csv CV,sun,zero.csv
  EXIT 2 STDERR_MATCH "method 'CV' has two runs on domain 'sunny'")

# Seeds and paired differences: CV and CA stand in for two seeds of one method "Mix".
set(SEEDS "${TWO_DOMAINS}execute_process(COMMAND @BIN@/dgeval predict --baseline ca --dataset @WORK@/sun -o @WORK@/ca_sun.csv OUTPUT_QUIET)
")
dgkit_cli_test(NAME eval.compare.vs_seeds_csv SETUP "${SEEDS}"
  COMMAND ${DGE} compare CV,sun,cv_sun.csv Mix,sun,cv_sun.csv+ca_sun.csv --vs CV --format csv
  STDOUT_MATCH "\nCV,sunny,ade,[0-9.]+,[0-9.]+,[0-9.]+,123,0,1,1,,,,,,,\nMix,sunny,ade,[0-9.]+,[0-9.]+,[0-9.]+,123,0,0,2,[0-9.]+,CV,-?[0-9.e-]+,-?[0-9.e-]+,-?[0-9.e-]+,123,[01]\n$")

dgkit_cli_test(NAME eval.compare.vs_text SETUP "${SEEDS}"
  COMMAND ${DGE} compare CV,sun,cv_sun.csv Mix,sun,cv_sun.csv+ca_sun.csv --vs CV
  STDOUT_MATCH "Mix +[0-9.]+ \\[[0-9.]+, [0-9.]+\\] \\(2 seeds, sd [0-9.]+\\).*\n95% intervals: blocks of at least the horizon \\(3 s\\) within sequences, sequences as clusters, seeds resampled first; 1000 resamples\n\ndifference to CV \\(paired.*\nMix - CV +[-+][0-9.]+ \\[[-+][0-9.]+, [-+][0-9.]+\\]")

dgkit_cli_test(NAME eval.compare.vs_unknown SETUP "${SEEDS}"
  COMMAND ${DGE} compare CV,sun,cv_sun.csv Mix,sun,ca_sun.csv --vs Ours
  EXIT 2 STDERR_MATCH "--vs = Ours: expected one of the runs' methods \\(CV, Mix\\)")

dgkit_cli_test(NAME eval.compare.seed_missing SETUP "${SEEDS}"
  COMMAND ${DGE} compare Mix,sun,cv_sun.csv+nope.csv
  EXIT 1 STDERR_MATCH "file 'nope.csv': cannot open file for reading")

dgkit_cli_test(NAME eval.ade.grid_paper SETUP "${SEEDS}"
  COMMAND ${DGE} ade --dataset sun --pred cv_sun.csv --grid paper --bootstrap 50
  STDOUT_MATCH "future: 16 points from 0 to 2.8125 s \\(paper grid\\);.*\nnot scored: 123 points at t = 3 s \\(off the paper grid\\)\n95% intervals: blocks of [0-9.]+ s within sequences")

dgkit_cli_test(NAME eval.ade.block_needs_blocks SETUP "${SEEDS}"
  COMMAND ${DGE} ade --dataset sun --pred cv_sun.csv --bootstrap 50 --interval iid --block-s 1
  EXIT 2 STDERR_MATCH "--block-s = 1: needs interval = block")

dgkit_cli_test(NAME eval.plot_domains.vs SETUP "${SEEDS}"
  COMMAND sh -c "${DGE} plot domains CV,sun,cv_sun.csv CA,sun,ca_sun.csv --vs CV --bootstrap 100 -o v.png && cat v.csv"
  STDOUT_MATCH "^wrote v.png \\([0-9]+ bytes\\) and v.csv\nmethod,domain,metric,vs,diff,ci_lo,ci_hi,frames,excludes_zero\nCA,sunny,ade,CV,-?[0-9.e-]+,-?[0-9.e-]+,-?[0-9.e-]+,123,[01]\n$")

dgkit_cli_test(NAME eval.compare.bad_spec
  COMMAND ${DGE} compare CV,sun
  EXIT 2 STDERR_MATCH "run 'CV,sun': expected METHOD,DATASET,PREDICTIONS.csv")
