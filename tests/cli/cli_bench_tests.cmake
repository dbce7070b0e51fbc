# `mpuface bench` (the side-by-side harness): a 2-subject dataset, the JSON report with
# the issue's keys (kdtree's ratio to itself is 1), the text table from the cached gallery (no
# second enrollment), and the usage errors. Uses mpuface_cli_test from cli_tests.cmake.
set(MPUFACE_BENCH_DS ${MPUFACE_CLI_TMP}/bench)
add_test(NAME cli.bench_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${MPUFACE_BENCH_DS})
set_tests_properties(cli.bench_clean PROPERTIES FIXTURES_SETUP bench_clean)
mpuface_cli_test(bench_synth 0 "wrote 4 scans of 2 subjects"
                 ARGS synth --subjects 2 --seed 4 --categories frontal1,frontal2
                      --out ${MPUFACE_BENCH_DS})
set_tests_properties(cli.bench_synth PROPERTIES FIXTURES_REQUIRED bench_clean
                                                FIXTURES_SETUP bench_dataset)
mpuface_cli_test(bench_json 0
                 "\"iterations\": 30,.*\"matchers\": {.*\"kdtree\": {.*\"ratio_vs_kdtree\": 1\\.0.*\"threads\": 2"
                 ARGS bench --dataset ${MPUFACE_BENCH_DS} --matchers adaptive-cpu,kdtree
                      --probes frontal2 --json)
mpuface_cli_test(bench_table_cached 0
                 "\\| adaptive-cpu \\| [0-9.]+ \\| [0-9]+ \\| [0-9.]+ \\|.*\\| kdtree \\| [0-9.]+ \\| [0-9]+ \\| 1\\.00 \\| [0-9.]+ \\| 1\\.00 \\| [0-9.]+ \\| [0-2]/2 \\| [0-2]/2 \\|"
                 ARGS bench --dataset ${MPUFACE_BENCH_DS} --matchers adaptive-cpu,kdtree
                      --probes frontal2 --threads 1
                 REJECT "enroll: ")
set_tests_properties(cli.bench_json cli.bench_table_cached PROPERTIES FIXTURES_REQUIRED bench_dataset)
set_tests_properties(cli.bench_table_cached PROPERTIES DEPENDS cli.bench_json)
# The JSON against docs/schemas/cli-bench.schema.json, after the runs that fill the cache.
mpuface_schema_test(schema_bench cli-bench 0 bench --dataset ${MPUFACE_BENCH_DS}
                    --matchers adaptive-cpu,kdtree --probes frontal2 --json)
set_tests_properties(cli.schema_bench PROPERTIES FIXTURES_REQUIRED bench_dataset
                                                 DEPENDS cli.bench_table_cached)
mpuface_cli_test(bench_unknown_matcher 2 "unknown matcher 'nope'"
                 ARGS bench --dataset ${MPUFACE_BENCH_DS} --matchers kdtree,nope)
mpuface_cli_test(bench_no_dataset 3 "nowhere.*manifest.csv"
                 ARGS bench --dataset ${MPUFACE_CLI_TMP}/nowhere --matchers kdtree)
mpuface_cli_test(bench_bad_normal 2 "sideways not in"
                 ARGS bench --dataset ${MPUFACE_BENCH_DS} --matchers kdtree --normal sideways)
