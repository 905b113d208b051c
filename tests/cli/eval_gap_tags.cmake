# dgeval plot gap (the domain gap, paired where the drives are) and frame tags (--tags, --by tag),
# checked against dgeval ade on the frames each figure covers; reuses TWO_DOMAINS, SEEDS and DGE
# from eval.cmake (sun and fog: the same KITTI drive converted twice, environments sunny and fog).
set(BOTH_BASELINES "${SEEDS}execute_process(COMMAND @BIN@/dgeval predict --baseline ca --dataset @WORK@/fog -o @WORK@/ca_fog.csv OUTPUT_QUIET)
")
dgkit_cli_test(NAME eval.plot_gap SETUP "${BOTH_BASELINES}"
  COMMAND /usr/bin/python3 @SRC@/tests/cli/gap_check.py @BIN@/dgeval
  STDOUT_MATCH "^wrote g.png \\([0-9]+ bytes\\) and g.csv\nCV: ratio .*paired 1\n.*Sub: ratio [0-9.]+ .* paired 0\n.*gap: ratios and differences as dgeval ade gives them\n$")

dgkit_cli_test(NAME eval.plot_gap.csv SETUP "${TWO_DOMAINS}"
  COMMAND sh -c "${DGE} plot gap CV,sun,cv_sun.csv CV,fog,cv_fog.csv --reference sunny --bootstrap 100 -o g.png && cat g.csv"
  STDOUT_MATCH "^wrote g.png \\([0-9]+ bytes\\) and g.csv\nmethod,domain,reference,metric,ratio,ci_lo,ci_hi,paired,frames,seeds\nCV,fog,sunny,ade,0\\.99[0-9]+,0\\.9[0-9]+,1\\.0[0-9]+,1,123,1\n$")

dgkit_cli_test(NAME eval.plot_gap.needs_reference SETUP "${TWO_DOMAINS}"
  COMMAND ${DGE} plot gap CV,sun,cv_sun.csv CV,fog,cv_fog.csv -o g.png
  EXIT 2 STDERR_MATCH "--reference is required")

dgkit_cli_test(NAME eval.plot_gap.unknown_reference SETUP "${TWO_DOMAINS}"
  COMMAND ${DGE} plot gap CV,sun,cv_sun.csv CV,fog,cv_fog.csv --reference rain -o g.png
  EXIT 2 STDERR_MATCH "^dgeval: error: --reference = rain: no run has this environment \\(the runs have fog, sunny\\)\n$")

dgkit_cli_test(NAME eval.plot_gap.method_without_reference SETUP "${TWO_DOMAINS}"
  COMMAND ${DGE} plot gap CV,sun,cv_sun.csv CV,fog,cv_fog.csv Still,fog,zero.csv --reference sunny -o g.png
  EXIT 2 STDERR_MATCH "^dgeval: error: gap: method 'Still' has no run on the reference environment 'sunny'\n$")

dgkit_cli_test(NAME eval.report.gap SETUP "${TWO_DOMAINS}"
  COMMAND sh -c "${DGE} report CV,sun,cv_sun.csv CV,fog,cv_fog.csv --reference sunny --no-diagnostics --bootstrap 50 -o r.html && grep -o '<h2 id=\"gap\">[^<]*</h2>' r.html && grep -c '<table class=\"gap\" id=\"gap-ade\">' r.html && grep -c '<figure id=\"fig-gap\"><img alt=\"[^\"]*\" src=\"data:image/png' r.html && ${DGE} report CV,sun,cv_sun.csv CV,fog,cv_fog.csv --no-diagnostics -o plain.html && ! grep -q 'id=\"gap' plain.html && echo 'no gap section without --reference'"
  STDOUT_MATCH "^wrote r.html \\([0-9]+ bytes, 2 runs\\)\n<h2 id=\"gap\">Domain gap relative to sunny</h2>\n1\n1\nwrote plain.html \\([0-9]+ bytes, 2 runs\\)\nno gap section without --reference\n$")

# Tags: per-tag figures equal the tag's frames scored alone; compare --by tag --vs per ENV/TAG.
dgkit_cli_test(NAME eval.tags SETUP "${SEEDS}"
  COMMAND /usr/bin/python3 @SRC@/tests/cli/tags_check.py @BIN@/dgeval
  STDOUT_MATCH "^free: ADE [0-9.]+ over 30 frames, as scored alone\nlead: .*\nlight: .*\nuntagged: .*\nCA - CV on sunny/free: .*\ntags: every tag's figures as its frames scored alone\n$")

set(TAGS_OTHER "${TWO_DOMAINS}file(WRITE @WORK@/t.csv \"sequence,t_ns,tag\\nanother_drive,1,light\\nanother_drive,2,lead\\nanother_drive,3,free\\n\")
")
dgkit_cli_test(NAME eval.tags.none_matched SETUP "${TAGS_OTHER}"
  COMMAND ${DGE} ade --dataset sun --pred cv_sun.csv --tags t.csv --by tag
  STDOUT_MATCH "\ntag=untagged .* 123 +31\n.*\ntags: 0 of 3 rows of t.csv named a frame of the dataset"
  STDERR_MATCH "^dgeval: warning: tags: 0 of 3 tagged frames matched a frame of the dataset; the other 3 are ignored")

dgkit_cli_test(NAME eval.tags.two_tags SETUP "${TWO_DOMAINS}file(WRITE @WORK@/t.csv \"sequence,index,tag\\n2011_09_26_drive_0000_sync,4,light\\n2011_09_26_drive_0000_sync,4,lead\\n\")"
  COMMAND ${DGE} ade --dataset sun --pred cv_sun.csv --tags t.csv --by tag
  EXIT 1 STDERR_MATCH "^dgeval: error: file 't.csv' line 3: frame 4 of sequence '2011_09_26_drive_0000_sync' is tagged 'lead' here and 'light' in file 't.csv' line 2 \\(a frame has one tag\\)\n$")

dgkit_cli_test(NAME eval.tags.bad_file SETUP "${TWO_DOMAINS}file(WRITE @WORK@/t.csv \"sequence,tag\\na,x\\n\")"
  COMMAND ${DGE} compare CV,sun,cv_sun.csv --tags t.csv --by tag
  EXIT 1 STDERR_MATCH "^dgeval: error: file 't.csv' line 1: missing column 'index' or 't_ns'")

dgkit_cli_test(NAME eval.tags.by_tag_needs_tags SETUP "${TWO_DOMAINS}"
  COMMAND ${DGE} ade --dataset sun --pred cv_sun.csv --by tag
  EXIT 2 STDERR_MATCH "^dgeval: error: --by tag needs --tags FILE")

dgkit_cli_test(NAME eval.tags.tags_need_by_tag SETUP "${TAGS_OTHER}"
  COMMAND ${DGE} compare CV,sun,cv_sun.csv --tags t.csv
  EXIT 2 STDERR_MATCH "^dgeval: error: --tags needs --by tag\n$")

dgkit_cli_test(NAME eval.tags.compare_by_turn SETUP "${TWO_DOMAINS}"
  COMMAND ${DGE} plot domains CV,sun,cv_sun.csv --by turn -o d.png
  EXIT 2 STDERR_MATCH "^dgeval: error: --by = 'turn': expected env or tag\n$")
