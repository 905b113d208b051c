# dgsynth: generated -> dgconvert -> dgalign against ground_truth.tum, for each format, on the
# bundled Oxford map at 64x48; same seed -> same bytes; re-runs; broken arguments and inputs.
set(SYN "@BIN@/dgsynth")
set(DGC "@BIN@/dgconvert")
set(DGA "@BIN@/dgalign")
set(OSM "@SRC@/samples/osm/oxford.osm.bz2")
set(ORIGIN "51.7520,-1.2577,0")
set(SMALL "--map ${OSM} --width 64 --height 48 --origin ${ORIGIN}")
# All six APE statistics (rmse mean median std min max) below 1 mm.
set(Z " +0\\.000[0-9]+")
set(SUB_MM "APE trans \\(m\\)${Z}${Z}${Z}${Z}${Z}${Z}\n")  # (CMake regex has no {n})

dgkit_cli_test(NAME synth.kitti.recovered
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --frames 30 --noise off -o raw > /dev/null && ${DGC} kitti raw/2011_09_26/2011_09_26_drive_0001_sync --origin ${ORIGIN} -o ds > /dev/null && ${DGA} traj --ref raw/ground_truth.tum --est ds"
  STDOUT_MATCH "pairs: 30 .*${SUB_MM}")

dgkit_cli_test(NAME synth.kitti.noise_within_bounds
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --frames 30 --seed 3 -o raw > /dev/null && ${DGC} kitti raw/2011_09_26/2011_09_26_drive_0001_sync --origin ${ORIGIN} -o ds > /dev/null && ${DGA} traj --ref raw/ground_truth.tum --est ds --dof origin"
  # rmse between 5 mm and 0.1 m (noise there, within its bounds), max below 0.5 m.
  STDOUT_MATCH "pairs: 30 .*APE trans \\(m\\) +0\\.0(0[5-9]|[1-9])[0-9]+ +0\\.0[0-9]+ +0\\.0[0-9]+ +0\\.0[0-9]+ +0\\.0[0-9]+ +0\\.[0-4][0-9]+\n")

dgkit_cli_test(NAME synth.robotcar.recovered
  COMMAND sh -c "${SYN} ${SMALL} --style robotcar --frames 32 --noise off -o raw > /dev/null && ${DGC} robotcar raw/2014-12-09-13-21-02 --origin ${ORIGIN} -o ds > /dev/null 2> qa.txt && ${DGA} traj --ref raw/ground_truth.tum --est ds && grep -c image_size qa.txt"
  STDOUT_MATCH "pairs: 32 .*${SUB_MM}.*\n[0-9]+\n$")

dgkit_cli_test(NAME synth.carla.recovered
  COMMAND sh -c "${SYN} ${SMALL} --style HeavyFogMorning --frames 30 -o raw > /dev/null && ${DGC} carla raw/HeavyFogMorning_route1 --xodr raw/HeavyFogMorning.xodr --origin ${ORIGIN} -o ds > /dev/null && ${DGA} traj --ref raw/ground_truth.tum --est ds && ${DGC} carla raw/recorder/HeavyFogMorning_route1.log --image-dir raw/recorder/images --xodr raw/HeavyFogMorning.xodr --origin ${ORIGIN} -o rec > /dev/null && ${DGA} traj --ref raw/ground_truth.tum --est rec && grep -c '\"weather\": \"HeavyFogMorning\"' raw/HeavyFogMorning_route1/measurements/0000.json"
  STDOUT_MATCH "pairs: 30 .*${SUB_MM}.*pairs: 30 .*${SUB_MM}.*\n1\n$")

dgkit_cli_test(NAME synth.same_seed_same_bytes
  COMMAND sh -c "${SYN} ${SMALL} --style ClearNoon --frames 8 --seed 5 -o a > /dev/null && ${SYN} ${SMALL} --style ClearNoon --frames 8 --seed 5 -o b > /dev/null && diff -r a/ClearNoon_route5 b/ClearNoon_route5 && cmp a/ground_truth.csv b/ground_truth.csv && cmp a/recorder/ClearNoon_route5.log b/recorder/ClearNoon_route5.log && cmp a/synth.json b/synth.json && echo same && ${SYN} ${SMALL} --style ClearNoon --frames 8 --seed 6 -o c > /dev/null && (cmp -s a/ground_truth.csv c/ground_truth.csv || echo different)"
  STDOUT_MATCH "^same\ndifferent\n$")

dgkit_cli_test(NAME synth.rerun_is_a_noop
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --frames 5 -o raw > /dev/null && ${SYN} ${SMALL} --style kitti --frames 5 -o raw && ${SYN} ${SMALL} --style kitti --frames 5 -o raw --json | grep -c '\"up_to_date\": true'"
  STDOUT_MATCH "raw is up to date \\(same recipe\\); nothing to do\nconvert: dgconvert kitti raw/2011_09_26/2011_09_26_drive_0001_sync --origin 51\\.752,-1\\.2577,0 -o DATASET\n1\n$")

dgkit_cli_test(NAME synth.broken.other_recipe
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --frames 5 -o raw > /dev/null && ${SYN} ${SMALL} --style kitti --frames 6 -o raw"
  EXIT 2 STDERR_MATCH "dgsynth: error: -o raw: holds a dgsynth output made with other options")

dgkit_cli_test(NAME synth.broken.not_ours
  SETUP "file(MAKE_DIRECTORY @WORK@/mine)\n"
  COMMAND ${SYN} --map ${OSM} --style kitti --frames 5 --width 64 --height 48 --origin ${ORIGIN} -o mine
  EXIT 2 STDERR_MATCH "-o mine: exists and is not a dgsynth output")

dgkit_cli_test(NAME synth.broken.unknown_style
  COMMAND ${SYN} --map ${OSM} --style Sunny --frames 5 -o raw
  EXIT 2 STDERR_MATCH "dgsynth: error: .*Sunny.*robotcar")

dgkit_cli_test(NAME synth.broken.rate
  COMMAND ${SYN} --map ${OSM} --style kitti --frames 5 --rate 15 -o raw
  EXIT 2 STDERR_MATCH "--rate = 15: 15 Hz does not divide the 400 Hz integration rate")

dgkit_cli_test(NAME synth.broken.noise_value
  COMMAND ${SYN} --map ${OSM} --style kitti --frames 5 --noise maybe -o raw
  EXIT 2 STDERR_MATCH "--noise: expected on or off, got 'maybe'")

dgkit_cli_test(NAME synth.broken.odd_bayer
  COMMAND ${SYN} --map ${OSM} --style robotcar --frames 5 --width 63 --height 47 -o raw
  EXIT 2 STDERR_MATCH "^dgsynth: error: --width/--height/--scale = 63x47: the RobotCar Bayer mosaic needs an even width and height\n$")

dgkit_cli_test(NAME synth.broken.no_roads
  SETUP "file(WRITE @WORK@/empty.osm \"<?xml version='1.0' encoding='UTF-8'?>\\n<osm version='0.6'>\\n <node id='1' lat='51.75' lon='-1.25'/>\\n</osm>\\n\")\n"
  COMMAND ${SYN} --map empty.osm --style kitti --frames 5 -o raw
  EXIT 1 STDERR_MATCH "empty\\.osm.*no drivable roads")

# Without --origin the frame sits at the centre of the map's roads (central Oxford here).
dgkit_cli_test(NAME synth.default_origin_is_the_map_centre
  COMMAND ${SYN} --map ${OSM} --style ClearNoon --frames 3 --width 32 -o raw
  STDOUT_MATCH "convert: dgconvert carla raw/ClearNoon_route1 --xodr raw/ClearNoon\\.xodr --fps 20 --origin 51\\.7[4-7][0-9]*,-1\\.2[0-9]*,0 -o DATASET\n$")

# The map options of every map-reading tool: a cut extract is driven on with dgraster's warning,
# word for word, in the text summary's stderr and the JSON summary; --map-cache writes the
# cache (and a second run reads it: the same bytes); --strict-map (alias --strict) refuses it.
set(CUT_MAP "@SRC@/tests/fixtures/osm/missing_node.osm")
set(CUT_WARNING "map '[^']*missing_node.osm': 1 drivable way\\(s\\) reference 1 node\\(s\\) not in the file \\(first: way 20 -> node 99\\)\\; kept their known parts \\(0 way\\(s\\) dropped\\)")
dgkit_cli_test(NAME synth.map.cut_extract_warns_as_dgraster
  COMMAND sh -c "${SYN} --map ${CUT_MAP} --style kitti --frames 4 --width 32 --map-cache g.bin -o raw > /dev/null && test -s g.bin && ${SYN} --map ${CUT_MAP} --style kitti --frames 4 --width 32 --map-cache g.bin -o raw2 --format json 2> /dev/null && cmp raw/2011_09_26/2011_09_26_drive_0001_sync/oxts/data/0000000003.txt raw2/2011_09_26/2011_09_26_drive_0001_sync/oxts/data/0000000003.txt"
  STDOUT_MATCH "\"map_warnings\": \\[\n +\"${CUT_WARNING}\"\n +\\],\n +\"map_cache_note\": \"\","
  STDERR_MATCH "^dgsynth: warning: ${CUT_WARNING}\n$")
foreach(flag --strict-map --strict)
  dgkit_cli_test(NAME synth.map.strict_${flag}
    COMMAND ${SYN} --map ${CUT_MAP} ${flag} --style kitti --frames 4 --width 32 -o raw
    EXIT 1 STDERR_MATCH "^dgsynth: error: file '[^']*missing_node.osm': way 20 references node 99, which is not in the file")
endforeach()

# Appearance apart from motion: the same drive (style, seed) rendered in another style's look
# gives byte-identical pose logs, timestamps and ground truth, and other images; every
# combination of raw format and look is allowed.
dgkit_cli_test(NAME synth.appearance.kitti_drive_in_fog
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --frames 6 -o a > /dev/null && ${SYN} ${SMALL} --style kitti --appearance HeavyFogMorning --frames 6 -o b > /dev/null && D=2011_09_26/2011_09_26_drive_0001_sync && diff -r a/$D/oxts b/$D/oxts && cmp a/$D/image_02/timestamps.txt b/$D/image_02/timestamps.txt && cmp a/ground_truth.tum b/ground_truth.tum && ! cmp -s a/$D/image_02/data/0000000003.png b/$D/image_02/data/0000000003.png && echo same drive, other pixels"
  STDOUT_MATCH "^same drive, other pixels\n$")
dgkit_cli_test(NAME synth.appearance.robotcar_run_in_carla_look
  COMMAND sh -c "${SYN} ${SMALL} --style robotcar --frames 6 -o a > /dev/null && ${SYN} ${SMALL} --style robotcar --appearance HardRainSunset --frames 6 -o b --format json > b.json && R=$(cd a && ls -d 20*) && diff a/$R/gps/ins.csv b/$R/gps/ins.csv && cmp a/$R/vo/vo.csv b/$R/vo/vo.csv && cmp a/$R/stereo.timestamps b/$R/stereo.timestamps && F=$(ls a/$R/stereo/centre | head -3 | tail -1) && ! cmp -s a/$R/stereo/centre/$F b/$R/stereo/centre/$F && grep -c HardRainSunset b.json"
  STDOUT_MATCH "^[1-9][0-9]*\n$")
dgkit_cli_test(NAME synth.usage.unknown_appearance
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --appearance Snow --frames 6 -o a"
  EXIT 2 STDERR_MATCH "--appearance: unknown style 'Snow'")
dgkit_cli_test(NAME synth.appearance.carla_log_in_robotcar_dusk_look
  COMMAND sh -c "${SYN} ${SMALL} --style ClearNoon --name route --env town --frames 6 -o a > /dev/null && ${SYN} ${SMALL} --style ClearNoon --appearance robotcar-dusk --name route --env town --frames 6 -o b > /dev/null && grep -h weather b/route/measurements/0001.json && /usr/bin/python3 @SRC@/tests/cli/same_drive.py a b"
  STDOUT_MATCH "\"weather\": \"robotcar-dusk\",?\n.*log files the same, [0-9]+ of [0-9]+ images differ\n$")

# A drive can start at speed (the test domains' drives need both: a start from rest is a third of
# a 20 s drive's futures); out of range is a usage error naming the flag.
set(GT_SPEED "awk -F, 'NR == 2 { print ($11 > 5 ? \"moving\" : \"at rest\") }' raw/ground_truth.csv")
dgkit_cli_test(NAME synth.start_speed
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --frames 4 -o raw > /dev/null && ${GT_SPEED} && rm -r raw && ${SYN} ${SMALL} --style kitti --frames 4 --start-speed 8 -o raw > /dev/null && ${GT_SPEED}"
  STDOUT_MATCH "^at rest\nmoving\n$")
dgkit_cli_test(NAME synth.usage.start_speed_out_of_range
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --frames 4 --start-speed 90 -o raw"
  EXIT 2 STDERR_MATCH "--start-speed = 90: must be in \\[0, 40\\] m/s")

# Traffic (docs/dgsynth.md "Traffic"): lights and other vehicles' ground truth joins the
# converted dataset frame for frame in every format (dgeval --tags reads scene.csv); one drive
# with traffic in two appearances has the same logs and ground truth, other images; bad values
# are usage errors naming the flag.
set(TRAFFIC "--traffic-lights 1 --lead-vehicles 10 --oncoming 10")
set(SCENE_OK "frames joined; lights [1-9][0-9]*; vehicles yes; tags ")
dgkit_cli_test(NAME synth.traffic.kitti_scene_joins_frames
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --frames 120 --seed 3 ${TRAFFIC} -o raw > /dev/null && ${DGC} kitti raw/2011_09_26/2011_09_26_drive_0001_sync --origin ${ORIGIN} -o ds > /dev/null && /usr/bin/python3 @SRC@/tests/cli/scene_tags.py raw ds"
  STDOUT_MATCH "^120 ${SCENE_OK}")
dgkit_cli_test(NAME synth.traffic.robotcar_scene_joins_frames
  COMMAND sh -c "${SYN} ${SMALL} --style robotcar --frames 96 --seed 3 ${TRAFFIC} -o raw > /dev/null && ${DGC} robotcar raw/2014-12-09-13-21-02 --origin ${ORIGIN} -o ds > /dev/null 2>&1 && /usr/bin/python3 @SRC@/tests/cli/scene_tags.py raw ds"
  STDOUT_MATCH "^96 ${SCENE_OK}")
dgkit_cli_test(NAME synth.traffic.carla_scene_joins_frames
  COMMAND sh -c "${SYN} ${SMALL} --style ClearNoon --frames 100 --seed 3 ${TRAFFIC} -o raw > /dev/null && ${DGC} carla raw/ClearNoon_route3 --xodr raw/ClearNoon.xodr --origin ${ORIGIN} -o ds > /dev/null && /usr/bin/python3 @SRC@/tests/cli/scene_tags.py raw ds"
  STDOUT_MATCH "^100 ${SCENE_OK}")
dgkit_cli_test(NAME synth.traffic.same_drive_two_appearances
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --frames 30 ${TRAFFIC} -o a > /dev/null && ${SYN} ${SMALL} --style kitti --appearance HeavyFogMorning --frames 30 ${TRAFFIC} -o b > /dev/null && cmp a/scene.csv b/scene.csv && cmp a/traffic.csv b/traffic.csv && /usr/bin/python3 @SRC@/tests/cli/same_drive.py a b"
  STDOUT_MATCH "log files the same, [0-9]+ of 30 images differ\n$")
dgkit_cli_test(NAME synth.usage.traffic_lights_out_of_range
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --frames 4 --traffic-lights 2 -o raw"
  EXIT 2 STDERR_MATCH "--traffic-lights = 2: must be in \\[0, 1\\]")
dgkit_cli_test(NAME synth.usage.light_cycle
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --frames 4 --light-cycle 10,3 -o raw"
  EXIT 2 STDERR_MATCH "--light-cycle")
dgkit_cli_test(NAME synth.traffic.no_traffic_no_files
  COMMAND sh -c "${SYN} ${SMALL} --style kitti --frames 4 -o raw > /dev/null && ls raw"
  STDOUT_MATCH "^2011_09_26\nground_truth.csv\nground_truth.tum\nsynth.json\n$")

# samples/scene_events.py: the frame tags the experiment's camera_by_event table reads (the
# light's colour, the ego moving or standing, a phase change within the horizon), on a
# hand-written scene.csv.
dgkit_cli_test(NAME synth.traffic.scene_events
  COMMAND sh -c "/usr/bin/python3 @SRC@/samples/scene_events.py ev @SRC@/tests/fixtures/scene_events/d1/scene.csv && cmp ev/d1.csv @SRC@/tests/fixtures/scene_events/d1.expected.csv")
