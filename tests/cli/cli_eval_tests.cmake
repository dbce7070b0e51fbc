# `mpuface eval`: a 3-subject dataset with a profile that has no landmarks (a failure
# to acquire, counted as a miss), the JSON with the issue's keys, the table and the report files
# from the cached gallery, the naive peer, and the usage errors (a synth preset override that
# does not exist too).
# Uses mpuface_cli_test from cli_tests.cmake.
set(MPUFACE_EVAL_DS ${MPUFACE_CLI_TMP}/eval)
add_test(NAME cli.eval_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${MPUFACE_EVAL_DS})
set_tests_properties(cli.eval_clean PROPERTIES FIXTURES_SETUP eval_clean)
mpuface_cli_test(eval_synth 0 "wrote 9 scans of 3 subjects"
                 ARGS synth --subjects 3 --seed 6 --categories frontal1,sonrisa,izquierda
                      --set smile_strength=0.5 --out ${MPUFACE_EVAL_DS}/data)
set_tests_properties(cli.eval_synth PROPERTIES FIXTURES_REQUIRED eval_clean
                                               FIXTURES_SETUP eval_dataset)
mpuface_cli_test(eval_json 0
                 "\"protocol\": \"gallery = manifest role 'gallery'.*\"seed\": 6,.*\"matchers\": {.*\"kdtree\": {.*\"ms_per_match\".*\"eer\".*\"fnmr_at_fmr_0.001\".*\"categories\": {.*\"izquierda\": {.*\"probes\": 3,.*\"hits\": 0,.*\"rank1\": 0"
                 ARGS eval --dataset ${MPUFACE_EVAL_DS}/data --matchers adaptive-cpu,kdtree
                      --out ${MPUFACE_EVAL_DS}/report --json --no-plots
                      --cache ${MPUFACE_EVAL_DS}/cache)
mpuface_cli_test(eval_table_cached 0
                 "smiling +[0-9.]+ % \\([0-3]/3\\) +[0-9.]+ % \\([0-3]/3\\).*left profile +0\\.0 % \\(0/3\\).*report: .*report.md"
                 ARGS eval --dataset ${MPUFACE_EVAL_DS}/data --matchers adaptive-cpu,kdtree
                      --out ${MPUFACE_EVAL_DS}/report2 --probes sonrisa,izquierda --no-plots
                      --cache ${MPUFACE_EVAL_DS}/cache
                 REJECT "enroll: ")
set_tests_properties(cli.eval_json cli.eval_table_cached PROPERTIES FIXTURES_REQUIRED eval_dataset)
set_tests_properties(cli.eval_table_cached PROPERTIES DEPENDS cli.eval_json)
# The caches went to --cache: the dataset folder holds no gallery and no prepared probes.
add_test(NAME cli.eval_leaves_dataset_alone
         COMMAND /usr/bin/python3 -c
                 "import os, sys; d = sys.argv[1]; bad = [n for n in os.listdir(d) if n.startswith(('eval_gallery', 'bench_probes'))]; sys.exit('written into the dataset: ' + ', '.join(bad) if bad else 0)"
                 ${MPUFACE_EVAL_DS}/data)
set_tests_properties(cli.eval_leaves_dataset_alone PROPERTIES FIXTURES_REQUIRED eval_dataset
                                                             DEPENDS cli.eval_table_cached)
# report.json against docs/schemas/cli-eval.schema.json, after the runs that fill the cache.
mpuface_schema_test(schema_eval cli-eval 0 eval --dataset ${MPUFACE_EVAL_DS}/data
                    --matchers adaptive-cpu,kdtree --out ${MPUFACE_EVAL_DS}/report3 --json
                    --no-plots)
set_tests_properties(cli.schema_eval PROPERTIES FIXTURES_REQUIRED eval_dataset
                                                DEPENDS cli.eval_table_cached)
# The naive peer on the raw captures: the profile without landmarks is matched too (a probe
# row like the others), and `match` refuses it (it takes raw captures, not prepared probes).
mpuface_cli_test(eval_naive_peer 0
                 "\"kdtree-centroid\": {.*\"categories\": {.*\"sonrisa\": {.*\"probes\": 3,.*\"izquierda\": {.*\"probes\": 3,"
                 ARGS eval --dataset ${MPUFACE_EVAL_DS}/data --matchers kdtree,kdtree-centroid
                      --probes sonrisa,izquierda --out ${MPUFACE_EVAL_DS}/report_peer --json
                      --no-plots)
set_tests_properties(cli.eval_naive_peer PROPERTIES FIXTURES_REQUIRED eval_dataset
                                                    DEPENDS cli.eval_json)
mpuface_cli_test(match_naive_peer_refused 2 "matcher 'kdtree-centroid' takes raw captures"
                 ARGS match ${MPUFACE_EVAL_DS}/data/cara1_sonrisa.ply
                      ${MPUFACE_EVAL_DS}/data/cara1_frontal1.ply --matcher kdtree-centroid)
set_tests_properties(cli.match_naive_peer_refused PROPERTIES FIXTURES_REQUIRED eval_dataset)
mpuface_cli_test(eval_unknown_matcher 2 "unknown matcher 'nope'"
                 ARGS eval --dataset ${MPUFACE_EVAL_DS}/data --matchers kdtree,nope
                      --out ${MPUFACE_EVAL_DS}/bad)
set_tests_properties(cli.eval_unknown_matcher PROPERTIES FIXTURES_REQUIRED eval_dataset)
mpuface_cli_test(eval_no_dataset 3 "nowhere: no such dataset folder"
                 ARGS eval --dataset ${MPUFACE_CLI_TMP}/nowhere --out ${MPUFACE_EVAL_DS}/bad)
mpuface_cli_test(eval_bad_sizes 2 "'lots' is not a count"
                 ARGS eval --dataset ${MPUFACE_EVAL_DS}/data --gallery-sizes 5,lots
                      --out ${MPUFACE_EVAL_DS}/bad)
mpuface_cli_test(synth_bad_override 2 "unknown key"
                 ARGS synth --subjects 1 --set wobble=3 --out ${MPUFACE_EVAL_DS}/bad)

# A yaw sweep of the built-in face (0-90 degrees both ways, 15-degree steps): every probe up to
# 45 degrees acquired and identified, the rest matched or refused with a reason.
add_test(NAME cli.yaw_sweep
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/yaw_sweep_test.py
                 $<TARGET_FILE:mpuface_cli> ${MPUFACE_CLI_TMP}/yaw_sweep)
set_tests_properties(cli.yaw_sweep PROPERTIES TIMEOUT 900)
