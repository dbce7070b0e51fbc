# Reliability tests of `mpuface serve`, loopback only. Each script (tests/service/,
# /usr/bin/python3 with the standard library) makes its own small `mpuface synth` dataset in a
# temporary folder, starts its own server on port 0 and always kills it at the end.
#  - service.crash_safety: SIGKILL in the middle of an enrollment stream (3 kills), restart, every
#    acknowledged enrollment is there and `gallery check` passes.
#  - service.concurrency: concurrent enroll / remove / identify, checked against a serial replay.
#  - service.load_smoke: the mpuface_load client at 1 and 4 connections, no errors, bounded RSS.
set(MPUFACE_SERVICE_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/service)
set(MPUFACE_SERVICE_CONCURRENCY_S 30 CACHE STRING
    "Seconds of concurrent enroll/remove/identify in service.concurrency")

add_test(NAME service.crash_safety
         COMMAND /usr/bin/python3 ${MPUFACE_SERVICE_TESTS}/crash_safety.py
                 --mpuface $<TARGET_FILE:mpuface_cli>)
add_test(NAME service.concurrency
         COMMAND /usr/bin/python3 ${MPUFACE_SERVICE_TESTS}/concurrency.py
                 --mpuface $<TARGET_FILE:mpuface_cli>
                 --duration-s ${MPUFACE_SERVICE_CONCURRENCY_S})
set_tests_properties(service.crash_safety PROPERTIES TIMEOUT 180)
set_tests_properties(service.concurrency PROPERTIES TIMEOUT 240)

# mpuface_load is built in bench/ (next to the benchmarks).
if(MPUFACE_BUILD_BENCH)
  add_test(NAME service.load_smoke
           COMMAND /usr/bin/python3 ${MPUFACE_SERVICE_TESTS}/load_smoke.py
                   --mpuface $<TARGET_FILE:mpuface_cli> --load $<TARGET_FILE:mpuface_load>
                   --duration-s 3)
  set_tests_properties(service.load_smoke PROPERTIES TIMEOUT 180)
endif()

# The service's bodies against docs/schemas/ (needs python3-jsonschema, from scripts/setup).
add_test(NAME service.json_schemas
         COMMAND /usr/bin/python3 ${MPUFACE_SERVICE_TESTS}/json_schemas.py
                 --mpuface $<TARGET_FILE:mpuface_cli> --schemas ${CMAKE_SOURCE_DIR}/docs/schemas)
set_tests_properties(service.json_schemas PROPERTIES TIMEOUT 180)

# `serve` refuses to start open where it was meant to be closed, or on a mistyped gallery path:
# a token file that group or others may read (as ssh does with keys), and a missing gallery
# without --create (never a new empty one in its place).
set(MPUFACE_SERVE_TMP ${CMAKE_CURRENT_BINARY_DIR}/serve_refusals)
file(WRITE ${MPUFACE_SERVE_TMP}/open_token.txt "a-token\n")  # mode from the umask: 06x4
mpuface_cli_test(serve_token_file_readable_by_others 2
    "open_token.txt: the token file is readable by group or others \\(mode 06[0-7][0-7]\\); chmod 600 it"
    ARGS serve --gallery ${MPUFACE_SERVE_TMP}/g.db --create --listen 127.0.0.1:0
         --token-file ${MPUFACE_SERVE_TMP}/open_token.txt)
# One gallery: --gallery or --shards, and --shards has a folder of one split.
mpuface_cli_test(serve_needs_a_gallery 2
    "serve: give the gallery either as --gallery or as --shards"
    ARGS serve --listen 127.0.0.1:0)
mpuface_cli_test(serve_shards_missing_folder 3 "nowhere: no such folder of shards"
    ARGS serve --shards ${MPUFACE_SERVE_TMP}/nowhere --listen 127.0.0.1:0)
mpuface_cli_test(serve_missing_gallery_needs_create 3
    "nowhere.db: no such gallery \\(serve creates a new one only with --create\\)"
    ARGS serve --gallery ${MPUFACE_SERVE_TMP}/nowhere.db --listen 127.0.0.1:0)
# Beyond loopback without a token: a warning (before the missing gallery stops it).
mpuface_cli_test(serve_beyond_loopback_warns 3
    "listening on 0\\.0\\.0\\.0 without a token: anyone who reaches this address may enroll"
    ARGS serve --gallery ${MPUFACE_SERVE_TMP}/nowhere.db --listen 0.0.0.0:0)
# A token file with a malformed line or no token at all is refused, naming the file and line.
file(WRITE ${MPUFACE_SERVE_TMP}/bad_tokens.txt "# tokens\nreader read r-1\nwriter maybe w-2\n")
file(WRITE ${MPUFACE_SERVE_TMP}/no_tokens.txt "# nothing here\n\n")
file(CHMOD ${MPUFACE_SERVE_TMP}/bad_tokens.txt ${MPUFACE_SERVE_TMP}/no_tokens.txt
     PERMISSIONS OWNER_READ OWNER_WRITE)
mpuface_cli_test(serve_token_file_bad_line 2
    "bad_tokens.txt:3: expected TOKEN or 'NAME read\\|write TOKEN', got 3 fields"
    ARGS serve --gallery ${MPUFACE_SERVE_TMP}/g.db --create --listen 127.0.0.1:0
         --token-file ${MPUFACE_SERVE_TMP}/bad_tokens.txt)
mpuface_cli_test(serve_token_file_empty 2 "no_tokens.txt: the token file holds no token"
    ARGS serve --gallery ${MPUFACE_SERVE_TMP}/g.db --create --listen 127.0.0.1:0
         --token-file ${MPUFACE_SERVE_TMP}/no_tokens.txt)
