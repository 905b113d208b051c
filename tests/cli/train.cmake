# Golden tests of `dgtrain` on a dataset converted from samples/kitti: train, predict, score.
set(MAKE_TDS "execute_process(COMMAND @BIN@/dgconvert kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o @WORK@/ds OUTPUT_QUIET)\n")
set(DGT "@BIN@/dgtrain")
set(TINY "--steps 3 --gan-steps 2 --pretrain-steps 2 --latent-steps 3 --threads 2 --batch 4")  # a string: used inside sh -c

dgkit_cli_test(NAME train.help_lists_methods
  COMMAND ${DGT} --help
  STDOUT_MATCH "ours.*e2e-nt.*e2e-nt-nirm.*random-nt-nirm.*traj-irm.*latent-irmv1.*mixstyle.*dal.*diva.*rip.*predict")

dgkit_cli_test(NAME train.ours_predict_eval
  SETUP "${MAKE_TDS}"
  COMMAND sh -c "${DGT} ours --dataset ds -o run ${TINY} && ${DGT} predict --model run/model.pt --dataset ds -o p.csv && @BIN@/dgeval --ade --dataset ds --pred p.csv --format json"
  STDERR_MATCH "^dgtrain: warning: no route maps in .*training on the camera image alone"
  STDOUT_MATCH "gan: steps 0\\.\\.2\n.*latents: inferred 123 .*pretrain: steps 0\\.\\.2\n.*finetune: steps 0\\.\\.3\ndgtrain ours: 8 steps, last loss [0-9.e-]+, model run/model.pt\neval mode on the training frames: risk [0-9.e+-]+, ADE [0-9.e+-]+ m\nwrote 154 predicted frames \\(2464 rows\\) to p.csv\n.*\"ade\": [0-9.]+,.*\"scored\": 123,")

dgkit_cli_test(NAME train.config_file_and_info
  SETUP "${MAKE_TDS}file(WRITE @WORK@/c.json \"{\\\"steps\\\": 2, \\\"lambda\\\": 0.5, \\\"seed\\\": 9}\")\n"
  COMMAND sh -c "${DGT} e2e-nt-nirm --dataset ds -o run --config c.json --threads 2 --no-progress && ${DGT} info run/model.pt"
  STDERR_MATCH "no route maps"
  STDOUT_MATCH "dgtrain e2e-nt-nirm: 2 steps.*\"dataset_manifest_sha256\": \"[0-9a-f]+\".*\"lambda\": 0.5,.*\"seed\": 9,.*\"stage\": \"done\"")

# Data parallel: two processes (c10d Gloo over a FileStore) with 2 samples per environment
# each give the loss curve of one process with 4 (norm none: no batch statistics).
dgkit_cli_test(NAME train.two_processes_match_one
  SETUP "${MAKE_TDS}"
  COMMAND sh -c "export DGKIT_FILE_STORE=@WORK@/store WORLD_SIZE=2 && RANK=1 ${DGT} e2e-nt --dataset ds -o r1 --steps 4 --batch 4 --norm none --threads 1 > /dev/null 2>&1 & RANK=0 WORLD_SIZE=2 DGKIT_FILE_STORE=@WORK@/store ${DGT} e2e-nt --dataset ds -o r0 --steps 4 --batch 4 --norm none --threads 1 2> /dev/null && wait && env -u WORLD_SIZE -u DGKIT_FILE_STORE ${DGT} e2e-nt --dataset ds -o single --steps 4 --batch 4 --norm none --threads 1 2> /dev/null && /usr/bin/python3 @SRC@/tests/cli/train_compare_losses.py r0/metrics.jsonl single/metrics.jsonl"
  STDOUT_MATCH "losses match: 4 steps")

# Several datasets in one run: KITTI's drive converted twice, once labelled "kitti" (the
# default) and once "rain". Each keeps its label; the run lists both datasets; predict takes
# either. A second "kitti" would be qualified by its folder: ds/kitti and ds2/kitti.
set(MAKE_TDS2 "${MAKE_TDS}execute_process(COMMAND @BIN@/dgconvert kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync --env rain -o @WORK@/ds2 OUTPUT_QUIET)\nexecute_process(COMMAND @BIN@/dgconvert kitti @SRC@/samples/kitti/2011_09_26/2011_09_26_drive_0000_sync -o @WORK@/ds3 OUTPUT_QUIET)\n")
set(SHOW_CFG "/usr/bin/python3 @SRC@/tests/cli/show_train_config.py")
dgkit_cli_test(NAME train.several_datasets
  SETUP "${MAKE_TDS2}"
  COMMAND sh -c "${DGT} dal --dataset ds --dataset ds2 -o run ${TINY} 2> /dev/null > /dev/null && ${SHOW_CFG} run/config.json && ${DGT} predict --model run/model.pt --dataset ds2 -o p.csv && ${DGT} e2e-nt --dataset ds --dataset ds3 -o run3 --steps 1 --threads 2 2> /dev/null > /dev/null && ${SHOW_CFG} run3/config.json"
  STDERR_MATCH "^dgtrain: warning: no route maps in ds2/routemaps"
  STDOUT_MATCH "^envs kitti rain ; datasets ds ds2 ; single False\nwrote 154 predicted frames \\(2464 rows\\) to p.csv\nenvs ds/kitti ds3/kitti ; datasets ds ds3 ; single False\n$")

dgkit_cli_test(NAME train.usage.maps_per_dataset
  SETUP "${MAKE_TDS2}"
  COMMAND ${DGT} e2e-nt --dataset ds --dataset ds2 --routemaps live --map @SRC@/samples/osm/oxford.osm.bz2 --map a.osm --map b.osm -o run --steps 1
  EXIT 2 STDERR_MATCH "maps: 3 maps for 2 datasets: give one map for all or one per dataset")

# Input ablations: a kinematics-only model trains and predicts with the camera images deleted;
# a model that would see nothing is refused, naming both fields.
dgkit_cli_test(NAME train.inputs_none_without_images
  SETUP "${MAKE_TDS}file(REMOVE_RECURSE @WORK@/ds/images)\n"
  COMMAND sh -c "${DGT} e2e-nt --dataset ds -o run --inputs none --kinematics history --steps 3 --batch 4 --threads 2 && ${DGT} predict --model run/model.pt --dataset ds -o p.csv --threads 2"
  STDOUT_MATCH "dgtrain e2e-nt: 3 steps.*wrote 154 predicted frames \\(2464 rows\\) to p.csv")

dgkit_cli_test(NAME train.usage.inputs_none_and_kinematics_none
  COMMAND ${DGT} e2e-nt --dataset ds -o run --inputs none --kinematics none
  EXIT 2 STDERR_MATCH "inputs = none and kinematics = none: the encoder would see nothing")

dgkit_cli_test(NAME train.usage.unknown_inputs
  COMMAND ${DGT} e2e-nt --dataset ds -o run --inputs lidar
  EXIT 2 STDERR_MATCH "--inputs = 'lidar': expected camera\\+route, route, camera or none")

# dgtrain samples takes dgtrain METHOD's data flags, bound once (tools/dgtrain/overrides.cpp):
# the same names, values and messages.
dgkit_cli_test(NAME train.usage.samples_takes_the_train_data_flags
  COMMAND ${DGT} samples --dataset ds --index 0 -o x.json --kinematics history --route shortest
  EXIT 2 STDERR_MATCH "--route = 'shortest': expected none, gt-future, graph or snapped")

# Several seeds in one command: RUN/seed-1 and RUN/seed-2, killed (--stop-after) inside seed 1
# and resumed, predict the same as an uninterrupted --seeds run; predict on the folder writes one
# file per seed (PRED.seed-<N>.csv), and the seeds differ.
dgkit_cli_test(NAME train.seeds_resume_and_predict_each
  SETUP "${MAKE_TDS}"
  COMMAND sh -c "${DGT} e2e-nt --dataset ds -o run --seeds 1,2 --steps 3 --batch 4 --threads 2 --stop-after 2 2> /dev/null && ${DGT} e2e-nt --dataset ds -o run --seeds 1,2 --steps 3 --batch 4 --threads 2 --resume 2> /dev/null && ${DGT} e2e-nt --dataset ds -o full --seeds 1,2 --steps 3 --batch 4 --threads 2 > /dev/null 2>&1 && ${DGT} predict --model run --dataset ds -o p.csv --threads 2 2> /dev/null && ${DGT} predict --model full --dataset ds -o q.csv --threads 2 > /dev/null 2>&1 && cmp p.seed-1.csv q.seed-1.csv && cmp p.seed-2.csv q.seed-2.csv && ! cmp -s p.seed-1.csv p.seed-2.csv && ls run"
  STDOUT_MATCH "^seed 1: run/seed-1\ntrain: steps 0\\.\\.3\ndgtrain e2e-nt: stopped after 2 steps; continue with --resume\nseed 1: run/seed-1\nresuming at stage train, step 2\n.*seed 2: run/seed-2\ntrain: steps 0\\.\\.3\n.*wrote 154 predicted frames \\(2464 rows\\) to p.seed-1.csv\nwrote 154 predicted frames \\(2464 rows\\) to p.seed-2.csv\nseed-1\nseed-2\n$")

dgkit_cli_test(NAME train.usage.seed_and_seeds
  COMMAND ${DGT} e2e-nt --dataset ds -o run --seed 1 --seeds 1,2
  EXIT 2 STDERR_MATCH "--seed excludes --seeds")

dgkit_cli_test(NAME train.usage.seeds_twice
  SETUP "${MAKE_TDS}"
  COMMAND ${DGT} e2e-nt --dataset ds -o run --seeds 1,2,1
  EXIT 2 STDERR_MATCH "--seeds: seed 1 is given twice")

dgkit_cli_test(NAME train.usage.predict_unfinished_seed
  SETUP "file(MAKE_DIRECTORY @WORK@/run/seed-3)\n"
  COMMAND ${DGT} predict --model run --dataset ds -o p.csv
  EXIT 2 STDERR_MATCH "--model run: run seed-3 has not finished")

dgkit_cli_test(NAME train.usage.dataset_twice
  SETUP "${MAKE_TDS}"
  COMMAND ${DGT} e2e-nt --dataset ds --dataset ./ds -o run --steps 1
  EXIT 2 STDERR_MATCH "--dataset ./ds is given twice")

dgkit_cli_test(NAME train.usage.unknown_preset
  COMMAND ${DGT} ours --dataset ds -o run --preset huge
  EXIT 2 STDERR_MATCH "--preset: unknown preset 'huge' \\(known: cpu-small, cpu, paper\\)")

dgkit_cli_test(NAME train.usage.unknown_config_key
  SETUP "file(WRITE @WORK@/c.json \"{\\\"stepz\\\": 2}\")\n"
  COMMAND ${DGT} ours --dataset ds -o run --config c.json
  EXIT 2 STDERR_MATCH "--config c.json: unknown option 'stepz'")

dgkit_cli_test(NAME train.usage.cuda_unavailable
  SETUP "${MAKE_TDS}"
  COMMAND ${DGT} e2e-nt --dataset ds -o run --device cuda --steps 1
  EXIT 2 STDERR_MATCH "--device cuda: CUDA is not available")

dgkit_cli_test(NAME train.usage.resume_without_checkpoint
  SETUP "${MAKE_TDS}"
  COMMAND ${DGT} e2e-nt --dataset ds -o run --resume --steps 1
  EXIT 2 STDERR_MATCH "--resume: no checkpoint .*last.pt")

# Learning check: e2e-nt over-fits the 64 frames (with a full 3 s future) of one generated
# RobotCar run; the real predict + dgeval path scores it under half of constant velocity's ADE
# (the run starts from rest: x = v·t is far off). One torch thread: the check must not depend
# on how busy the machine is.
set(MAKE_SYNTH "execute_process(COMMAND @BIN@/dgsynth --map @SRC@/samples/osm/oxford.osm.bz2 --origin 51.7520,-1.2577,0 --width 64 --style robotcar --frames 112 --seed 3 -o @WORK@/raw OUTPUT_QUIET)\nexecute_process(COMMAND @BIN@/dgconvert robotcar @WORK@/raw/2014-12-09-13-21-02 --origin 51.7520,-1.2577,0 --width 100 --height 50 -o @WORK@/ds OUTPUT_QUIET ERROR_QUIET)\n")
dgkit_cli_test(NAME train.learns.overfits_one_run
  SETUP "${MAKE_SYNTH}"
  COMMAND sh -c "${DGT} e2e-nt --dataset ds -o run --preset cpu-small --steps 400 --batch 16 --threads 1 2> /dev/null > /dev/null && ${DGT} predict --model run/model.pt --dataset ds -o p.csv --threads 1 > /dev/null 2>&1 && @BIN@/dgeval predict --baseline cv --dataset ds -o cv.csv > /dev/null && @BIN@/dgeval --ade --dataset ds --pred p.csv --format json > m.json && @BIN@/dgeval --ade --dataset ds --pred cv.csv --format json > b.json && /usr/bin/python3 @SRC@/tests/cli/ade_ratio.py m.json b.json 0.5"
  STDOUT_MATCH "model ADE [0-9.]+ m, baseline [0-9.]+ m, ratio 0\\.[0-4][0-9]*")

# Live route maps: the crops dgtrain draws at load time equal dgraster batch's PNG files of the
# same frames (same renderer, same route rules), through the whole sample (resize included).
set(OSM "@SRC@/samples/osm/oxford.osm.bz2")
dgkit_cli_test(NAME train.live.crops_equal_dgraster_batch
  SETUP "${MAKE_SYNTH}"
  COMMAND sh -c "@BIN@/dgraster batch --dataset ds --map ${OSM} --route gt-future --name gt --no-progress > /dev/null && ${DGT} samples --dataset ds --index 0,17,40 -o files.json > /dev/null && ${DGT} samples --dataset ds --index 0,17,40 --routemaps live --map ${OSM} --route gt-future -o live.json > /dev/null && /usr/bin/python3 @SRC@/tests/cli/compare_samples.py files.json live.json"
  STDOUT_MATCH "3 samples identical \\(6x50x100 input, future, mask\\); route channels non-empty")

dgkit_cli_test(NAME train.live.trains_and_predicts_without_crop_files
  SETUP "${MAKE_SYNTH}"
  COMMAND sh -c "${DGT} e2e-nt --dataset ds -o run --routemaps live --map ${OSM} --route gt-future --jitter-heading 5 --jitter-offset 1 --steps 3 --batch 4 --threads 1 && ${DGT} predict --model run/model.pt --dataset ds -o p.csv --threads 1"
  STDOUT_MATCH "dgtrain e2e-nt: 3 steps.*wrote 112 predicted frames")

# Live crops of two datasets, a map each (here the same file twice): predict needs the test
# dataset's map (--map), since the model has one per training dataset.
dgkit_cli_test(NAME train.live.several_datasets_and_maps
  SETUP "${MAKE_SYNTH}file(COPY @WORK@/ds/ DESTINATION @WORK@/ds2)\n"
  COMMAND sh -c "${DGT} e2e-nt --dataset ds --dataset ds2 -o run --routemaps live --map ${OSM} --map ${OSM} --steps 2 --batch 4 --threads 1 > /dev/null && ! ${DGT} predict --model run/model.pt --dataset ds2 -o p.csv --threads 1 && ${DGT} predict --model run/model.pt --dataset ds2 --map ${OSM} -o p.csv --threads 1"
  STDERR_MATCH "--map: the model was trained on 2 datasets with a map each; give the map of ds2"
  STDOUT_MATCH "^wrote 112 predicted frames")

dgkit_cli_test(NAME train.usage.live_needs_map
  COMMAND ${DGT} e2e-nt --dataset ds -o run --routemaps live
  EXIT 2 STDERR_MATCH "routemaps = live: needs a map file \\(--map FILE\\)")

dgkit_cli_test(NAME train.usage.samples_index_out_of_range
  SETUP "${MAKE_SYNTH}"
  COMMAND ${DGT} samples --dataset ds --index 5000 -o s.json
  EXIT 2 STDERR_MATCH "--index 5000: the dataset has [0-9]+ training samples")

# The data source names its field (routemaps); dgtrain says the flag.
dgkit_cli_test(NAME train.usage.unknown_routemaps_set
  SETUP "${MAKE_SYNTH}"
  COMMAND ${DGT} e2e-nt --dataset ds -o run --routemaps nosuch --steps 1 --threads 1
  EXIT 2 STDERR_MATCH "^dgtrain: error: --routemaps = 'nosuch': no such set in [^\n]*routemaps \\(found: none\\)\n$")

# bench_train runs the network of each preset against its Python twin (the cpu preset's encoder
# takes the speed history and group norm; the twin is given both), and on a dataset's batches
# as the trainer builds them.
if(DGKIT_BUILD_BENCH)
  dgkit_cli_test(NAME train.bench_cpu_preset_against_its_twin
    SETUP "${MAKE_TDS}"
    COMMAND sh -c "@BIN@/../bench/bench_train --preset cpu --steps 1 --threads 1 --dataset ds"
    STDOUT_MATCH "model \\(preset cpu\\): batch 48 of 6x32x64, .*\\(group norm\\) -> [0-9]+ features \\+ 17 kinematic inputs.*\nC\\+\\+    step: risk [0-9.]+ ms.*\nPython step: risk [0-9.]+ ms.*\nratio python/C\\+\\+: risk [0-9.]+.*\nloader \\(decode every batch, 2 threads\\): wait [0-9.]+ ms of [0-9.]+ ms per step")
endif()

# Model selection: leave one environment out over two environments (ds "kitti", ds2 "rain"),
# two grid points; a re-run trains nothing again; the oracle is labelled an upper bound.
dgkit_cli_test(NAME train.select_loeo_and_oracle
  SETUP "${MAKE_TDS2}"
  COMMAND sh -c "${DGT} e2e-nt --dataset ds --dataset ds2 -o sel --select loeo --grid '{\"lr\": [0.001, 0.0003]}' --steps 2 --batch 4 --threads 2 --no-progress 2> /dev/null | tail -4 && ls sel sel/point-1 && head -2 sel/selection.csv && ${DGT} e2e-nt --dataset ds --dataset ds2 -o sel --select loeo --grid '{\"lr\": [0.001, 0.0003]}' --steps 2 --batch 4 --threads 2 2> /dev/null | grep -c 'train: steps' || true && ${DGT} e2e-nt --dataset ds -o orc --select oracle --oracle ds2 --grid '{\"lr\": [0.001]}' --steps 2 --batch 4 --threads 2 2> /dev/null | tail -1 && grep -c 'upper bound' orc/selection.json"
  STDOUT_MATCH "selection \\(loeo\\): mean ADE over folds \\[m\\]\n  point 0 +[0-9.]+  {\"lr\":0\\.001}\n  point 1 +[0-9.]+  {\"lr\":0\\.0003}\nchosen: point [01] .*\nsel:\npoint-0\npoint-1\nselection.csv\nselection.json\n\nsel/point-1:\nwithout-kitti\nwithout-rain\npoint,config,fold,held_out,ade,frames\n0,\"{\"\"lr\"\":0\\.001}\",without-kitti,kitti,[0-9.]+,123\n0\nchosen: point 0 {\"lr\":0\\.001} \\(test-domain oracle: an upper bound only\\)\n1\n$")

dgkit_cli_test(NAME train.usage.select_one_environment
  SETUP "${MAKE_TDS}"
  COMMAND ${DGT} e2e-nt --dataset ds -o sel --select loeo --grid "{\"lr\": [0.001]}"
  EXIT 2 STDERR_MATCH "--select loeo: the training datasets hold 1 environment; leaving one out needs at least two")

dgkit_cli_test(NAME train.usage.select_bad_grid
  SETUP "${MAKE_TDS2}"
  COMMAND ${DGT} e2e-nt --dataset ds --dataset ds2 -o sel --select loeo --grid "{\"lr\": []}"
  EXIT 2 STDERR_MATCH "--grid: 'lr' must be a non-empty list of values")

dgkit_cli_test(NAME train.usage.select_unknown_option
  SETUP "${MAKE_TDS2}"
  COMMAND ${DGT} e2e-nt --dataset ds --dataset ds2 -o sel --select loeo --grid "{\"lerning_rate\": [1]}"
  EXIT 2 STDERR_MATCH "lerning_rate")

# The map options of every map-reading tool (dgraster, dgalign): a cut extract is read with the
# same warning, word for word; --map-cache writes the cache; --strict-map refuses the extract;
# one cache file for several maps is refused before anything is read.
set(CUT_MAP "@SRC@/tests/fixtures/osm/missing_node.osm")
dgkit_cli_test(NAME train.live.cut_map_warns_as_dgraster
  SETUP "${MAKE_TDS}"
  COMMAND sh -c "${DGT} samples --dataset ds --index 0 --routemaps live --map ${CUT_MAP} --map-cache g.bin -o s.json && test -s g.bin && echo cache written"
  STDOUT_MATCH "^wrote 1 of 123 samples to s.json\ncache written\n$"
  STDERR_MATCH "^dgtrain: warning: map '[^']*missing_node.osm': 1 drivable way\\(s\\) reference 1 node\\(s\\) not in the file \\(first: way 20 -> node 99\\)\\; kept their known parts \\(0 way\\(s\\) dropped\\)\n$")
dgkit_cli_test(NAME train.live.strict_map
  SETUP "${MAKE_TDS}"
  COMMAND ${DGT} e2e-nt --dataset ds -o run --routemaps live --map ${CUT_MAP} --strict-map --steps 1
  EXIT 1 STDERR_MATCH "^dgtrain: error: file '[^']*missing_node.osm': way 20 references node 99, which is not in the file")
dgkit_cli_test(NAME train.usage.one_map_cache_for_several_maps
  SETUP "${MAKE_TDS2}"
  COMMAND ${DGT} e2e-nt --dataset ds --dataset ds2 -o run --routemaps live --map a.osm --map b.osm --map-cache g.bin
  EXIT 2 STDERR_MATCH "--map-cache = g.bin: one cache file for 2 maps. use auto")
