# Bash completion of every tool (built from its CLI11 definition, tools/CMakeLists.txt):
# completion.<tool> checks it against the tool's own --help at every subcommand level
# (completion_check.sh); the rest pin examples by hand. Included from tests/CMakeLists.txt.
foreach(t IN LISTS DGKIT_TOOLS)
  add_test(NAME completion.${t}
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/completion_check.sh $<TARGET_FILE:${t}> ${DGKIT_COMPLETION_DIR}/${t})
  set_tests_properties(completion.${t} PROPERTIES TIMEOUT 300)
endforeach()

# complete_words FILE WORD...: what the completion offers for the last word (tests/cli/complete.sh).
set(_complete bash ${CMAKE_CURRENT_LIST_DIR}/complete.sh ${DGKIT_COMPLETION_DIR})
add_test(NAME completion.dgconvert_subcommands COMMAND ${_complete} dgconvert "")
set_tests_properties(completion.dgconvert_subcommands PROPERTIES
  PASS_REGULAR_EXPRESSION "^bench2drive carla comma2k19 info kitti nuscenes robotcar validate\n$")
add_test(NAME completion.dgconvert_kitti_frame_values COMMAND ${_complete} dgconvert kitti --frame "")
set_tests_properties(completion.dgconvert_kitti_frame_values PROPERTIES PASS_REGULAR_EXPRESSION "^enu kitti-mercator\n$")
add_test(NAME completion.dgconvert_comma2k19_env_by COMMAND ${_complete} dgconvert comma2k19 --env-by "")
set_tests_properties(completion.dgconvert_comma2k19_env_by PROPERTIES PASS_REGULAR_EXPRESSION "^car chunk\n$")
add_test(NAME completion.dgconvert_bench2drive_env_by COMMAND ${_complete} dgconvert bench2drive --env-by "")
set_tests_properties(completion.dgconvert_bench2drive_env_by PROPERTIES PASS_REGULAR_EXPRESSION "^scenario town weather\n$")
add_test(NAME completion.dgeval_compare_format COMMAND ${_complete} dgeval compare a,b,c --format "")
set_tests_properties(completion.dgeval_compare_format PROPERTIES PASS_REGULAR_EXPRESSION "^csv json latex md text\n$")
add_test(NAME completion.dgeval_plot_nested COMMAND ${_complete} dgeval plot "")
set_tests_properties(completion.dgeval_plot_nested PROPERTIES PASS_REGULAR_EXPRESSION "^diagnostics domains gap horizon overlay\n$")
add_test(NAME completion.dgalign_traj_options COMMAND ${_complete} dgalign traj --e)
set_tests_properties(completion.dgalign_traj_options PROPERTIES PASS_REGULAR_EXPRESSION "^--est --est-format --est-times\n$")
if(DGKIT_BUILD_RASTERIZE)
  # `dgraster batch --<TAB>`: the real flags of docs/dgraster.md (a value after --map is a file).
  add_test(NAME completion.dgraster_batch_flags COMMAND ${_complete} dgraster batch --map M.osm --)
  set_tests_properties(completion.dgraster_batch_flags PROPERTIES
    PASS_REGULAR_EXPRESSION "(^| )--dataset .*(^| )--map .*(^| )--route .*(^| )--shard( |\n)")
endif()
# Not a shell but bash: exit 2, one line naming the flag.
dgkit_cli_test(NAME completion.broken.unknown_shell COMMAND @BIN@/dgconvert --completion zsh
  EXIT 2 STDERR_MATCH "^dgconvert: error: --completion: give the shell, and only bash is supported \\('dgconvert --completion bash'\\)\n$")
