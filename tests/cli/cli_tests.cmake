# End-to-end tests of the mpuface command: exit status and output of real runs.
set(MPUFACE_BIN $<TARGET_FILE:mpuface_cli>)
set(MPUFACE_CHECK ${CMAKE_SOURCE_DIR}/cmake/run_and_check.cmake)
set(MPUFACE_SAMPLE ${CMAKE_SOURCE_DIR}/samples/face_sample.wrl)
set(MPUFACE_CLI_TMP ${CMAKE_BINARY_DIR}/cli_tests)
file(MAKE_DIRECTORY ${MPUFACE_CLI_TMP}/no_icd)

# mpuface_cli_test(NAME RC REGEX ARGS... [ENV k=v...]) runs `mpuface ARGS`.
function(mpuface_cli_test name rc regex)
  cmake_parse_arguments(T "" "" "ARGS;ENV;REJECT" ${ARGN})
  # Lists travel as "|"-separated strings: CTest would keep escaped semicolons literally.
  string(REPLACE ";" "|" args "${T_ARGS}")
  string(REPLACE ";" "|" env "${T_ENV}")
  set(extra "")
  if(T_REJECT)
    set(extra -DREJECT_REGEX=${T_REJECT})
  endif()
  add_test(NAME cli.${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=${MPUFACE_BIN}|${args}" -DEXPECT_RC=${rc}
                   "-DEXPECT_REGEX=${regex}" "-DENV=${env}" ${extra} -P ${MPUFACE_CHECK})
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 120)
endfunction()

mpuface_cli_test(devices 0 "self-test PASS" ARGS devices REJECT "FAIL")
mpuface_cli_test(devices_json 0 "\"selftest\": \"pass\"" ARGS devices --json REJECT "\"fail\"")
mpuface_cli_test(devices_by_name 0 "\\* \\[[0-9]+\\] Portable" ARGS --device pocl devices)
mpuface_cli_test(devices_env 0 "\\* \\[0\\]" ARGS devices ENV MPUFACE_OPENCL_DEVICE=0)
mpuface_cli_test(devices_no_match 6 "no OpenCL device matches 'no-such-card'"
                 ARGS --device no-such-card devices)
mpuface_cli_test(devices_bad_index 6 "index 99 does not exist" ARGS --device 99 devices)
mpuface_cli_test(devices_no_platform 6 "apt-get install pocl-opencl-icd" ARGS devices
                 ENV OCL_ICD_VENDORS=${MPUFACE_CLI_TMP}/no_icd)
mpuface_cli_test(info_sample 0 "\"points\": [1-9][0-9]+.*\"spacing_mm\""
                 ARGS info ${MPUFACE_SAMPLE} --json)
mpuface_cli_test(info_sample_text 0 "boundary +[0-9]+ edges" ARGS info ${MPUFACE_SAMPLE})
mpuface_cli_test(info_missing 3 "nowhere.ply: cannot read" ARGS info ${MPUFACE_CLI_TMP}/nowhere.ply)
mpuface_cli_test(info_directory 3 "is a directory" ARGS info ${MPUFACE_CLI_TMP})
mpuface_cli_test(info_unknown_format 4 "unknown scan format" ARGS info ${MPUFACE_CHECK})
mpuface_cli_test(convert_to_ply 0 "-> .*sample.ply: [0-9]+ points"
                 ARGS convert ${MPUFACE_SAMPLE} ${MPUFACE_CLI_TMP}/sample.ply)
mpuface_cli_test(convert_ascii_vrml 0 "note: --ascii has no effect on [^\n]*sample_ascii.wrl: only PLY has a binary form"
                 ARGS convert ${MPUFACE_SAMPLE} ${MPUFACE_CLI_TMP}/sample_ascii.wrl --ascii)
mpuface_cli_test(convert_bad_target 2 "can only write .ply or .wrl"
                 ARGS convert ${MPUFACE_SAMPLE} ${MPUFACE_CLI_TMP}/sample.obj)
mpuface_cli_test(no_subcommand 2 "A subcommand is required" ARGS "")
mpuface_cli_test(unknown_option 2 "The following argument was not expected: --bogus" ARGS info ${MPUFACE_SAMPLE} --bogus)

# Synthetic scans: a small dataset, then renders of it; the demo end to end.
set(MPUFACE_SYN ${MPUFACE_CLI_TMP}/synth)
mpuface_cli_test(synth_small 0 "wrote 2 scans of 1 subjects"
                 ARGS synth --subjects 1 --seed 3 --categories frontal1,sonrisa --out ${MPUFACE_SYN})
mpuface_cli_test(info_synth 0 "\"normals\": true" ARGS info ${MPUFACE_SYN}/cara1_frontal1.ply --json)
set_tests_properties(cli.synth_small PROPERTIES FIXTURES_SETUP synth_small)
set_tests_properties(cli.info_synth PROPERTIES FIXTURES_REQUIRED synth_small)
mpuface_cli_test(synth_missing_model 3 "no-such-model/model.json: cannot open .no folder .*--model builtin uses the built-in"
                 ARGS synth --model ${MPUFACE_CLI_TMP}/no-such-model --subjects 1 --out ${MPUFACE_CLI_TMP}/never)
mpuface_cli_test(synth_bad_preset 2 "laser not in.*gavabdb-head.*kinect2.*realsense"
                 ARGS synth --preset laser --out ${MPUFACE_SYN}x)
# A depth camera: points only (no triangles, no normals), in the camera frame (nose at z ~ -760).
mpuface_cli_test(synth_kinect2 0 "wrote 2 scans of 1 subjects"
                 ARGS synth --preset kinect2 --subjects 1 --seed 3 --categories frontal1,frontal2
                      --camera-frame --out ${MPUFACE_SYN}_kinect2)
mpuface_cli_test(info_synth_kinect2 0 "\"normals\": false.*\"triangles\": 0"
                 ARGS info ${MPUFACE_SYN}_kinect2/cara1_frontal1.ply --json)
set_tests_properties(cli.synth_kinect2 PROPERTIES FIXTURES_SETUP synth_kinect2)
set_tests_properties(cli.info_synth_kinect2 PROPERTIES FIXTURES_REQUIRED synth_kinect2)
mpuface_cli_test(synth_camera_frame_orthographic 2 "orthographic scanner"
                 ARGS synth --preset gavabdb --camera-frame --subjects 1 --categories frontal1
                      --out ${MPUFACE_SYN}_ortho)
mpuface_cli_test(synth_bad_category 2 "unknown category 'sideways'"
                 ARGS synth --categories sideways --out ${MPUFACE_SYN}y)
mpuface_cli_test(synth_bad_model 3 "nomodel.*model.json"
                 ARGS synth --model ${MPUFACE_CLI_TMP}/nomodel --out ${MPUFACE_SYN}z)
mpuface_cli_test(render_sample 0 "sample.png: 200 x" ARGS render ${MPUFACE_SAMPLE} --width 200
                 --out ${MPUFACE_CLI_TMP}/sample.png)
mpuface_cli_test(demo 0 "demo done" ARGS demo --subjects 2 --out ${MPUFACE_CLI_TMP}/demo)

# --- Gallery store: mpuface gallery list|check|remove (self-contained block) ---
set(MPUFACE_GALLERY_TMP ${MPUFACE_CLI_TMP}/gallery_store)
file(MAKE_DIRECTORY ${MPUFACE_GALLERY_TMP})
mpuface_cli_test(gallery_list_missing 3 "nowhere.db: no such gallery"
                 ARGS gallery list --gallery ${MPUFACE_GALLERY_TMP}/nowhere.db)
mpuface_cli_test(gallery_list_not_a_gallery 2 "face_sample.wrl is not an mpuface gallery"
                 ARGS gallery list --gallery ${MPUFACE_SAMPLE})
mpuface_cli_test(gallery_check_not_a_gallery 2 "is not an mpuface gallery"
                 ARGS gallery check --gallery ${MPUFACE_CHECK} --json)
mpuface_cli_test(gallery_remove_needs_subject 2 "--subject is required"
                 ARGS gallery remove --gallery ${MPUFACE_GALLERY_TMP}/nowhere.db)
mpuface_cli_test(gallery_needs_action 2 "A subcommand is required" ARGS gallery)
# --- end of gallery store block ---

# Enrollment: a 2-subject synthetic gallery, enrolled from its manifest, listed and
# checked; a scan that is not a face is rejected with the reason and exit 4.
set(MPUFACE_ENR ${MPUFACE_CLI_TMP}/enroll)
add_test(NAME cli.enroll_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${MPUFACE_ENR})
set_tests_properties(cli.enroll_clean PROPERTIES FIXTURES_SETUP enroll_clean)
mpuface_cli_test(enroll_synth 0 "wrote 4 scans of 2 subjects"
                 ARGS synth --subjects 2 --seed 5 --categories frontal1,sonrisa --out ${MPUFACE_ENR})
mpuface_cli_test(enroll_manifest 0 "enrolled 2 of 2 scans.*enroll: 0/2 .0%.[^\n]*\nenroll: 1/2"
                 ARGS enroll --gallery ${MPUFACE_ENR}/g.db --manifest ${MPUFACE_ENR}/manifest.csv)
mpuface_cli_test(enroll_list 0 "2 subjects, 2 templates" ARGS gallery list --gallery ${MPUFACE_ENR}/g.db)
mpuface_cli_test(enroll_check 0 "OK \\(2 templates, 2 scans\\)"
                 ARGS gallery check --gallery ${MPUFACE_ENR}/g.db)
mpuface_cli_test(enroll_reject 4 "too few points for a face scan"
                 ARGS enroll --gallery ${MPUFACE_ENR}/g.db --subject bad
                      ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus/obj/quad.obj)
mpuface_cli_test(enroll_needs_input 2 "needs --subject ID SCAN... or --manifest"
                 ARGS enroll --gallery ${MPUFACE_ENR}/g2.db)
set_tests_properties(cli.enroll_synth PROPERTIES FIXTURES_SETUP enroll_synth
                                                 FIXTURES_REQUIRED enroll_clean)
set_tests_properties(cli.enroll_manifest PROPERTIES FIXTURES_REQUIRED enroll_synth
                                                    FIXTURES_SETUP enroll_gallery)
set_tests_properties(cli.enroll_list cli.enroll_check cli.enroll_reject
                     PROPERTIES FIXTURES_REQUIRED enroll_gallery)
set_tests_properties(cli.enroll_reject PROPERTIES DEPENDS "cli.enroll_list;cli.enroll_check")
# Re-runnable enrollment, on a gallery of its own: a folder stands for its manifest, the same
# command again skips what is there, --replace swaps a subject's templates, and a folder given
# as a scan is refused before any gallery file is created.
mpuface_cli_test(enroll_rerun_first 0 "enrolled 2 of 2 scans.*0 already enrolled"
                 ARGS enroll --gallery ${MPUFACE_ENR}/rerun.db --manifest ${MPUFACE_ENR})
mpuface_cli_test(enroll_rerun_again 0
    "enrolled 0 of 2 scans.*2 already enrolled.*skipped: [^\n]*cara1_frontal1.ply is already enrolled for 'cara1' \\(template 1\\)"
    ARGS enroll --gallery ${MPUFACE_ENR}/rerun.db --manifest ${MPUFACE_ENR})
mpuface_cli_test(enroll_rerun_replace 0 "enrolled 1 of 1 scans"
                 ARGS enroll --gallery ${MPUFACE_ENR}/rerun.db --subject cara1 --replace
                      ${MPUFACE_ENR}/cara1_sonrisa.ply)
mpuface_cli_test(enroll_rerun_list 0 "2 subjects, 2 templates"
                 ARGS gallery list --gallery ${MPUFACE_ENR}/rerun.db)
mpuface_cli_test(enroll_folder_as_scan 2 "enroll.*is a folder, not a scan.*--manifest"
                 ARGS enroll --gallery ${MPUFACE_ENR}/never.db --subject x ${MPUFACE_ENR})
mpuface_cli_test(enroll_folder_left_no_gallery 3 "never.db: no such gallery"
                 ARGS gallery list --gallery ${MPUFACE_ENR}/never.db)
set_tests_properties(cli.enroll_folder_as_scan PROPERTIES FIXTURES_REQUIRED enroll_synth)
set_tests_properties(cli.enroll_rerun_first PROPERTIES FIXTURES_REQUIRED enroll_synth
                                                       FIXTURES_SETUP enroll_rerun)
set_tests_properties(cli.enroll_rerun_again PROPERTIES DEPENDS cli.enroll_rerun_first
                                                       FIXTURES_REQUIRED "enroll_synth;enroll_rerun")
set_tests_properties(cli.enroll_rerun_replace PROPERTIES DEPENDS cli.enroll_rerun_again
                                                         FIXTURES_REQUIRED "enroll_synth;enroll_rerun")
set_tests_properties(cli.enroll_rerun_list PROPERTIES DEPENDS cli.enroll_rerun_replace
                                                      FIXTURES_REQUIRED "enroll_synth;enroll_rerun")
set_tests_properties(cli.enroll_folder_left_no_gallery PROPERTIES DEPENDS cli.enroll_folder_as_scan
                                                                  FIXTURES_REQUIRED enroll_synth)
# A subject with two templates exports both, each file named with its template id.
mpuface_cli_test(enroll_rerun_second 0 "enrolled 1 of 1 scans"
                 ARGS enroll --gallery ${MPUFACE_ENR}/rerun.db --subject cara2
                      ${MPUFACE_ENR}/cara2_sonrisa.ply)
mpuface_cli_test(enroll_export_all 0
    "two_([0-9]+).ply: template [0-9]+ of 'cara2' as [0-9]+ vertices[^\n]*two_[0-9]+_scan.ply\n[^\n]*two_[0-9]+.ply: template [0-9]+ of 'cara2'"
    ARGS gallery export --gallery ${MPUFACE_ENR}/rerun.db --subject cara2
         --out ${MPUFACE_ENR}/two.ply)
set_tests_properties(cli.enroll_rerun_second PROPERTIES DEPENDS cli.enroll_rerun_list
                                                        FIXTURES_REQUIRED "enroll_synth;enroll_rerun"
                                                        FIXTURES_SETUP enroll_rerun_two)
set_tests_properties(cli.enroll_export_all PROPERTIES FIXTURES_REQUIRED
                                                      "enroll_synth;enroll_rerun;enroll_rerun_two")
# A new subject whose capture matches an enrolled subject above the threshold is reported as a
# likely duplicate identity (not refused); --no-duplicate-check skips the matching.
mpuface_cli_test(enroll_duplicate_base 0 "enrolled 2 of 2 scans"
                 ARGS enroll --gallery ${MPUFACE_ENR}/dup.db --manifest ${MPUFACE_ENR}
                 REJECT "warning: new subject")
mpuface_cli_test(enroll_duplicate_warns 0
    "enrolled 1 of 1 scans.*warning: new subject 'twin' .template 3. matches enrolled subject 'cara1' .template 1. at score 0\\.[89][0-9]+ >= 0\\.80: the same person under two ids"
    ARGS enroll --gallery ${MPUFACE_ENR}/dup.db --subject twin ${MPUFACE_ENR}/cara1_frontal1.ply)
mpuface_cli_test(enroll_duplicate_unchecked 0 "enrolled 1 of 1 scans"
    ARGS enroll --gallery ${MPUFACE_ENR}/dup.db --subject twin2 ${MPUFACE_ENR}/cara2_frontal1.ply
         --no-duplicate-check
    REJECT "warning: new subject")
set_tests_properties(cli.enroll_duplicate_base PROPERTIES FIXTURES_REQUIRED enroll_synth
                                                          FIXTURES_SETUP enroll_duplicate)
set_tests_properties(cli.enroll_duplicate_warns PROPERTIES FIXTURES_REQUIRED "enroll_synth;enroll_duplicate")
set_tests_properties(cli.enroll_duplicate_unchecked PROPERTIES DEPENDS cli.enroll_duplicate_warns
                     FIXTURES_REQUIRED "enroll_synth;enroll_duplicate")
# Backup and restore: a checked copy, never over an existing file, restored into a new gallery.
mpuface_cli_test(gallery_backup 0 "g_backup.db: backup of [^\n]*g.db, checked .2 subjects, 2 templates."
                 ARGS gallery backup --gallery ${MPUFACE_ENR}/g.db --out ${MPUFACE_ENR}/g_backup.db)
mpuface_cli_test(gallery_backup_exists 2 "g_backup.db exists: a backup never overwrites a file"
                 ARGS gallery backup --gallery ${MPUFACE_ENR}/g.db --out ${MPUFACE_ENR}/g_backup.db)
mpuface_cli_test(gallery_restore 0 "restored.db: restored from [^\n]*g_backup.db .2 subjects, 2 templates."
                 ARGS gallery restore --gallery ${MPUFACE_ENR}/restored.db
                      --from ${MPUFACE_ENR}/g_backup.db)
mpuface_cli_test(gallery_restore_not_a_gallery 2 "manifest.csv is not an mpuface gallery"
                 ARGS gallery restore --gallery ${MPUFACE_ENR}/restored.db
                      --from ${MPUFACE_ENR}/manifest.csv)
set_tests_properties(cli.gallery_backup PROPERTIES FIXTURES_REQUIRED enroll_gallery
                                                   FIXTURES_SETUP enroll_backup)
set_tests_properties(cli.gallery_backup_exists cli.gallery_restore PROPERTIES
                     FIXTURES_REQUIRED "enroll_gallery;enroll_backup")
set_tests_properties(cli.gallery_restore_not_a_gallery PROPERTIES DEPENDS cli.gallery_restore
                     FIXTURES_REQUIRED "enroll_gallery;enroll_backup")
# Templates of the current format are left as they are (older ones: tests/store).
mpuface_cli_test(gallery_upgrade_current 0
                 "g_backup.db: all 2 templates already in template format [0-9]+"
                 ARGS gallery upgrade --gallery ${MPUFACE_ENR}/g_backup.db)
set_tests_properties(cli.gallery_upgrade_current PROPERTIES DEPENDS cli.gallery_restore_not_a_gallery
                     FIXTURES_REQUIRED "enroll_gallery;enroll_backup")
mpuface_cli_test(enroll_export 0 "template 1 of 'cara1' as [0-9]+ vertices"
                 ARGS gallery export --gallery ${MPUFACE_ENR}/g.db --subject cara1
                      --out ${MPUFACE_ENR}/cara1_template.ply)
set_tests_properties(cli.enroll_export PROPERTIES FIXTURES_REQUIRED enroll_gallery)

# Landmarks: one synthesized scan, then the evaluation on its dataset. The detector's
# accuracy is not checked here (see docs); a scan gives landmarks or the reason why none.
set(MPUFACE_LMK ${MPUFACE_CLI_TMP}/landmarks)
mpuface_cli_test(landmarks_synth 0 "wrote 2 scans of 2 subjects"
                 ARGS synth --subjects 2 --seed 7 --preset clean --categories frontal1
                      --out ${MPUFACE_LMK})
set_tests_properties(cli.landmarks_synth PROPERTIES FIXTURES_SETUP landmarks_synth)
mpuface_cli_test(landmarks_scan 0 "method +(hk|fallback|reference|none).*sensor +[0-9]+ points, spacing.*time +locate [0-9]+ ms, clean [0-9]+ ms"
                 ARGS landmarks ${MPUFACE_LMK}/cara1_frontal1.ply)
mpuface_cli_test(landmarks_scan_json 0
                 "\"landmarks\": {.*\"nose_tip\".*\"method\": \"(hk|fallback|none)\".*\"reason\""
                 ARGS landmarks ${MPUFACE_LMK}/cara1_frontal1.ply --json)
mpuface_cli_test(landmarks_eval_json 0
                 "\"categories\": {.*\"frontal1\": {.*\"gross_failure_rate\": [0-9.e+-]+.*\"landmarks\": {.*\"nose_tip\": {.*\"median_mm\".*\"p95_mm\".*\"ms_per_scan\": [0-9.e+-]+.*\"scans\": 2"
                 ARGS landmarks --eval ${MPUFACE_LMK} --json --threads 2)
mpuface_cli_test(landmarks_eval_text 0 "frontal1 +2 .*all +2 +[0-9.]+ .*gross failures: [0-2]"
                 ARGS landmarks --eval ${MPUFACE_LMK}/manifest.csv --categories frontal1
                      --list-failures --threads 2)
set_tests_properties(cli.landmarks_scan cli.landmarks_scan_json cli.landmarks_eval_json
                     cli.landmarks_eval_text PROPERTIES FIXTURES_REQUIRED landmarks_synth)
mpuface_cli_test(landmarks_eval_missing 3 "no_dataset: cannot read"
                 ARGS landmarks --eval ${MPUFACE_CLI_TMP}/no_dataset)
mpuface_cli_test(landmarks_eval_bad_category 2 "no rows with category 'arriba'"
                 ARGS landmarks --eval ${MPUFACE_LMK} --categories arriba)
set_tests_properties(cli.landmarks_eval_bad_category PROPERTIES FIXTURES_REQUIRED landmarks_synth)
mpuface_cli_test(landmarks_needs_input 2 "needs a SCAN or --eval DATASET" ARGS landmarks)
mpuface_cli_test(landmarks_scan_missing 3 "nowhere.ply: cannot read"
                 ARGS landmarks ${MPUFACE_CLI_TMP}/nowhere.ply)

# render --curvature / --landmarks / --truth on the synth_small scans: HK colours of
# the coarse MPU level with a legend, the detected landmarks (coordinates, or the reason there
# are none; the image is written either way) and the true ones from the manifest.
set(MPUFACE_RENDER_TMP ${MPUFACE_CLI_TMP}/render)
set(MPUFACE_RENDER_PNGS curvature level3 detect detect_only truth)
list(TRANSFORM MPUFACE_RENDER_PNGS PREPEND ${MPUFACE_RENDER_TMP}/)
list(TRANSFORM MPUFACE_RENDER_PNGS APPEND .png)
file(MAKE_DIRECTORY ${MPUFACE_RENDER_TMP})
add_test(NAME cli.render_clean COMMAND ${CMAKE_COMMAND} -E rm -f ${MPUFACE_RENDER_PNGS})
set_tests_properties(cli.render_clean PROPERTIES FIXTURES_SETUP render_clean)
mpuface_cli_test(render_curvature 0
                 "curvature: level [0-9]+, .*convex_elliptical +red +[0-9.]+ %.*concave_elliptical +dark blue +[0-9.]+ %.*not_on_level +dark grey.*truth \\(manifest\\):.*nose_tip +\\([-0-9., ]+\\) mm, convex_elliptical \\(H 0\\.[0-9]+ /mm, K 0\\.[0-9]+ /mm\\^2\\).*curvature.png: 320 x [0-9]+, (9|10|11) landmarks marked"
                 ARGS render ${MPUFACE_SYN}/cara1_frontal1.ply --curvature --truth --width 320
                      --out ${MPUFACE_RENDER_TMP}/curvature.png)
mpuface_cli_test(render_curvature_level 0 "curvature: level 3, .*level3.png: 200 x"
                 ARGS render ${MPUFACE_SYN}/cara1_frontal1.ply --curvature --level 3 --width 200
                      --out ${MPUFACE_RENDER_TMP}/level3.png)
mpuface_cli_test(render_detect 0
                 "(landmarks: method (hk|fallback), confidence [0-9.]+.*nose_tip +(\\([-0-9.]+, [-0-9.]+, [-0-9.]+\\) mm, confidence [0-9.]+|not found)|landmarks: not detected: [a-zA-Z]).*detect.png: 320 x [0-9]+, [0-9]+ landmarks marked"
                 ARGS render ${MPUFACE_SYN}/cara1_sonrisa.ply --landmarks --truth --curvature
                      --width 320 --out ${MPUFACE_RENDER_TMP}/detect.png)
mpuface_cli_test(render_detect_only 0
                 "(nose_tip +\\([-0-9.]+, |landmarks: not detected: [a-zA-Z]).*detect_only.png: 320 x"
                 ARGS render ${MPUFACE_SYN}/cara1_frontal1.ply --landmarks --width 320
                      --out ${MPUFACE_RENDER_TMP}/detect_only.png REJECT "curvature: level")
mpuface_cli_test(render_truth 0 "truth.png: 320 x [0-9]+, (9|10|11) landmarks marked"
                 ARGS render ${MPUFACE_SYN}/cara1_sonrisa.ply --truth --width 320
                      --out ${MPUFACE_RENDER_TMP}/truth.png)
set_tests_properties(cli.render_curvature cli.render_curvature_level cli.render_detect
                     cli.render_detect_only cli.render_truth
                     PROPERTIES FIXTURES_REQUIRED "synth_small;render_clean"
                                FIXTURES_SETUP render_images)
# The images exist (sha256sum fails on a missing file; render_clean removed old ones).
add_test(NAME cli.render_images_written
         COMMAND ${CMAKE_COMMAND} -E sha256sum ${MPUFACE_RENDER_PNGS})
set_tests_properties(cli.render_images_written PROPERTIES FIXTURES_REQUIRED render_images)
mpuface_cli_test(render_truth_no_manifest 2 "--truth needs .*manifest.csv"
                 ARGS render ${MPUFACE_SAMPLE} --truth --out ${MPUFACE_CLI_TMP}/x.png)
mpuface_cli_test(render_curvature_not_a_face 4 "quad.obj: too few points for a face scan"
                 ARGS render ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus/obj/quad.obj --curvature
                      --out ${MPUFACE_CLI_TMP}/x.png)
mpuface_cli_test(render_bad_level 2 "--level: Value 0 not in range"
                 ARGS render ${MPUFACE_SAMPLE} --curvature --level 0 --out ${MPUFACE_CLI_TMP}/x.png)

# --- Identification: mpuface identify | verify | match (self-contained block) ---
# A 3-subject synthetic gallery (frontal1 enrolled); frontal2 and sonrisa are the probes, and
# derecha (a profile) is a face-sized scan on which no landmarks are found. The default matcher
# ("adaptive", OpenCL) unless a test names another.
set(MPUFACE_IDN ${MPUFACE_CLI_TMP}/identify)
set(MPUFACE_IDN_DB ${MPUFACE_IDN}/g.db)
set(MPUFACE_IDN_NUM "[0-9.e+-]+")
add_test(NAME cli.identify_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${MPUFACE_IDN})
set_tests_properties(cli.identify_clean PROPERTIES FIXTURES_SETUP identify_clean)
mpuface_cli_test(identify_synth 0 "wrote 12 scans of 3 subjects"
                 ARGS synth --subjects 3 --seed 5 --categories frontal1,frontal2,sonrisa,derecha
                      --out ${MPUFACE_IDN})
mpuface_cli_test(identify_enroll 0 "enrolled 3 of 3 scans"
                 ARGS enroll --gallery ${MPUFACE_IDN_DB} --manifest ${MPUFACE_IDN}/manifest.csv)
set_tests_properties(cli.identify_synth PROPERTIES FIXTURES_REQUIRED identify_clean
                                                   FIXTURES_SETUP identify_synth)
set_tests_properties(cli.identify_enroll PROPERTIES FIXTURES_REQUIRED identify_synth
                                                    FIXTURES_SETUP identify_gallery)
set(MPUFACE_IDN_TESTS "")
# A function, not a macro: a macro would expand the regex escapes a second time.
function(mpuface_identify_test name)
  mpuface_cli_test(${name} ${ARGN})
  set(MPUFACE_IDN_TESTS ${MPUFACE_IDN_TESTS} cli.${name} PARENT_SCOPE)
endfunction()

# identify: the table (rank 1 is the probe's subject), top-k, JSON keys, other matchers.
mpuface_identify_test(identify_text 0
    "rank +subject +score +normalised +mse mm\\^2 +inliers +iterations\n +1 +cara2 +0\\.[0-9]+ [^\n]*\n +2 +cara[13] [^\n]*\n +3 +cara[13] .*matcher adaptive: 3 matches in [0-9.]+ ms \\([0-9]+ matches/s"
    ARGS identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/cara2_frontal2.ply)
mpuface_identify_test(identify_top_k 0 "\n +1 +cara3 +0\\.[0-9]+ "
    ARGS identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/cara3_sonrisa.ply -k 1
    REJECT "\n +2 +cara")
# nlohmann::json writes keys in sorted order; [^}]* skips the extra keys between them. A literal
# "[" is matched with "." : an unbalanced bracket would stop CMake splitting the argument list.
mpuface_identify_test(identify_json 0
    "\"candidates\": .\n +{[^}]*\"inlier_fraction\": ${MPUFACE_IDN_NUM},[^}]*\"mse\": ${MPUFACE_IDN_NUM},[^}]*\"rank\": 1,[^}]*\"score\": ${MPUFACE_IDN_NUM},[^}]*\"subject\": \"cara1\"[^}]*}.*\"rank\": 3,.*\"matcher\": \"adaptive\",.*\"ms\": ${MPUFACE_IDN_NUM},"
    ARGS identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/cara1_frontal2.ply --json)
# The open-set decision of an uncalibrated gallery: the default threshold, said so.
mpuface_identify_test(identify_decision_uncalibrated 0
    "\"decision\": {\n *\"calibrated\": false,\n *\"calibrated_templates\": null,\n *\"mate_found\": true,\n *\"score\": 0\.[0-9]+,\n *\"subject\": \"cara1\",\n *\"target_fpir\": null,\n *\"threshold\": 0.8\n"
    ARGS identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/cara1_frontal2.ply --json)
mpuface_identify_test(identify_decision_table 0 "decision: mate found, cara1 .*uncalibrated default"
    ARGS identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/cara1_frontal2.ply)
mpuface_identify_test(identify_cpu_probe_normals 0
    "\"rank\": 1,[^}]*\"subject\": \"cara1\".*\"matcher\": \"adaptive-cpu\",.*\"normal\": \"probe\""
    ARGS identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/cara1_sonrisa.ply --json
         --matcher adaptive-cpu --normal probe)
mpuface_identify_test(identify_kdtree 0 "\n +1 +cara3 .*matcher kdtree: 3 matches"
    ARGS identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/cara3_frontal2.ply --matcher kdtree)

# verify: accepted (exit 0), rejected (exit 10), JSON, and a chosen threshold.
mpuface_identify_test(verify_accepted 0
    "cara2_sonrisa.ply as 'cara2': ACCEPTED \\(score 0\\.[0-9]+ >= threshold 0\\.8000\\).*matcher adaptive:"
    ARGS verify --gallery ${MPUFACE_IDN_DB} --subject cara2 ${MPUFACE_IDN}/cara2_sonrisa.ply)
mpuface_identify_test(verify_rejected 10 "as 'cara1': REJECTED \\(score 0\\.[0-9]+ < threshold"
    ARGS verify --gallery ${MPUFACE_IDN_DB} --subject cara1 ${MPUFACE_IDN}/cara2_frontal2.ply)
mpuface_identify_test(verify_json 0
    "\"accepted\": true,.*\"score\": ${MPUFACE_IDN_NUM},.*\"subject\": \"cara3\",.*\"threshold\": 0\\.5"
    ARGS verify --gallery ${MPUFACE_IDN_DB} --subject cara3 ${MPUFACE_IDN}/cara3_frontal2.ply
         --threshold 0.5 --json)
mpuface_identify_test(verify_threshold_one 10 "\"accepted\": false,.*\"threshold\": 1\\.0"
    ARGS verify --gallery ${MPUFACE_IDN_DB} --subject cara3 ${MPUFACE_IDN}/cara3_frontal2.ply
         --threshold 1 --json)

# match: one pair, the whole result, the coloured aligned probe as PLY and PNG.
set(MPUFACE_IDN_OUT ${MPUFACE_IDN}/aligned.ply ${MPUFACE_IDN}/aligned.png)
mpuface_identify_test(match_pair 0
    "upper-face points.*template of [0-9]+ bricks.*matcher adaptive: [0-9]+ iterations, converged, [0-9]+ inliers.*score 0\\.[0-9]+.*pose \\(probe -> template frame\\):\n( +-?[0-9.]+)+\n( +-?[0-9.]+)+\n( +-?[0-9.]+)+\n +0\\.0+ +0\\.0+ +0\\.0+ +1\\.0+\n.*deviation histogram.*wrote [^\n]*aligned.ply: the aligned probe coloured by signed deviation.*wrote [^\n]*aligned.png: 320 x [0-9]+"
    ARGS match ${MPUFACE_IDN}/cara1_sonrisa.ply ${MPUFACE_IDN}/cara1_frontal1.ply
         --out-aligned ${MPUFACE_IDN}/aligned.ply --png ${MPUFACE_IDN}/aligned.png --width 320)
set_tests_properties(cli.match_pair PROPERTIES FIXTURES_SETUP identify_aligned)
mpuface_cli_test(match_aligned_ply 0 "\"colors\": true,.*\"normals\": true,.*\"points\": [1-9][0-9]+"
                 ARGS info ${MPUFACE_IDN}/aligned.ply --json)
add_test(NAME cli.match_files_written COMMAND ${CMAKE_COMMAND} -E sha256sum ${MPUFACE_IDN_OUT})
set_tests_properties(cli.match_aligned_ply cli.match_files_written
                     PROPERTIES FIXTURES_REQUIRED identify_aligned)
mpuface_identify_test(match_json 0
    "\"converged\": true,.*\"histogram\": .[0-9, \n]+.,.*\"inlier_fraction\": ${MPUFACE_IDN_NUM},.*\"mse\": ${MPUFACE_IDN_NUM},.*\"pose\": ..*\"score\": ${MPUFACE_IDN_NUM},.*\"sd\": ${MPUFACE_IDN_NUM}"
    ARGS match ${MPUFACE_IDN}/cara2_frontal2.ply ${MPUFACE_IDN}/cara2_frontal1.ply --json)
# search: batch identification over the manifest's probes, line by line equal to identify.
add_test(NAME cli.search_equals_identify
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/search_test.py
                 $<TARGET_FILE:mpuface_cli> ${MPUFACE_IDN_DB} ${MPUFACE_IDN}
                 ${CMAKE_SOURCE_DIR}/docs/schemas ${MPUFACE_IDN}/search)
set(MPUFACE_IDN_TESTS ${MPUFACE_IDN_TESTS} cli.search_equals_identify)
# search --shards under mpirun (Open MPI), equal to one process; skipped without mpirun.
find_program(MPUFACE_MPIRUN mpirun)
if(NOT MPUFACE_MPIRUN OR NOT MPUFACE_HAVE_MPI)
  set(MPUFACE_MPIRUN /nonexistent/mpirun)
endif()
add_test(NAME cli.search_sharded_mpi
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/search_mpi_test.py
                 $<TARGET_FILE:mpuface_cli> ${MPUFACE_MPIRUN} ${MPUFACE_IDN_DB} ${MPUFACE_IDN}
                 ${MPUFACE_IDN}/search_mpi)
set_tests_properties(cli.search_sharded_mpi PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
set(MPUFACE_IDN_TESTS ${MPUFACE_IDN_TESTS} cli.search_sharded_mpi)
# serve --shards under mpirun (1, 2 and 4 ranks), equal to one server; skipped without mpirun.
add_test(NAME service.serve_sharded_mpi
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/service/serve_mpi.py
                 --mpuface $<TARGET_FILE:mpuface_cli> --mpirun ${MPUFACE_MPIRUN}
                 --gallery ${MPUFACE_IDN_DB} --dataset ${MPUFACE_IDN}
                 --work ${MPUFACE_IDN}/serve_mpi)
set_tests_properties(service.serve_sharded_mpi PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
set(MPUFACE_IDN_TESTS ${MPUFACE_IDN_TESTS} service.serve_sharded_mpi)
# --weighting: the score's weighted parts and the weighting are reported (their values are
# tested in tests/registration); an unknown name is a usage error.
mpuface_identify_test(match_weighting_default 0
    "\"score\": ${MPUFACE_IDN_NUM},.*\"weighted_fraction\": ${MPUFACE_IDN_NUM},.*\"weighting\": \"full\""
    ARGS match ${MPUFACE_IDN}/cara2_frontal2.ply ${MPUFACE_IDN}/cara2_frontal1.ply --json)
mpuface_identify_test(match_weighting_off 0
    "\"weighted_fraction\": ${MPUFACE_IDN_NUM},.*\"weighting\": \"off\""
    ARGS match ${MPUFACE_IDN}/cara2_frontal2.ply ${MPUFACE_IDN}/cara2_frontal1.ply --json
         --weighting off)
mpuface_cli_test(match_weighting_unknown 2 "--weighting: sideways not in .off,score,full."
    ARGS match ${MPUFACE_IDN}/cara2_frontal2.ply ${MPUFACE_IDN}/cara2_frontal1.ply
         --weighting sideways)

# README.md's command table names every subcommand.
add_test(NAME cli.readme_lists_every_command
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/readme_commands_test.py
                 $<TARGET_FILE:mpuface_cli> ${CMAKE_SOURCE_DIR}/README.md)

# The JSON outputs against their schemas (docs/schemas/), errors included.
set(MPUFACE_SCHEMAS ${CMAKE_SOURCE_DIR}/docs/schemas)
function(mpuface_schema_test name schema status)
  add_test(NAME cli.${name}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/schemas/check_json_output.py
                   ${MPUFACE_SCHEMAS}/${schema}.schema.json ${status} $<TARGET_FILE:mpuface_cli>
                   ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 300)
endfunction()
mpuface_schema_test(schema_identify cli-identify 0
    identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/cara1_frontal2.ply --json)
mpuface_schema_test(schema_verify cli-verify 10
    verify --gallery ${MPUFACE_IDN_DB} --subject cara1 ${MPUFACE_IDN}/cara2_frontal2.ply --json)
mpuface_schema_test(schema_match cli-match 0
    match ${MPUFACE_IDN}/cara2_frontal2.ply ${MPUFACE_IDN}/cara2_frontal1.ply --json)
mpuface_schema_test(schema_error_no_landmarks error 4
    identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/cara1_derecha.ply --json)
mpuface_schema_test(schema_error_usage error 2 identify ${MPUFACE_SAMPLE} --json)
mpuface_schema_test(schema_error_missing_file error 3
    verify --gallery ${MPUFACE_IDN_DB} --subject cara1 ${MPUFACE_IDN}/nowhere.ply --json)
mpuface_schema_test(schema_landmarks cli-landmarks 0
    landmarks ${MPUFACE_IDN}/cara1_frontal2.ply --json)
mpuface_schema_test(schema_landmarks_eval cli-landmarks-eval 0
    landmarks --eval ${MPUFACE_IDN} --json --categories frontal2)
mpuface_schema_test(schema_enroll cli-enroll 0
    enroll --gallery ${MPUFACE_IDN}/schema_enroll.db --subject cara3
    ${MPUFACE_IDN}/cara3_frontal1.ply --json)
mpuface_schema_test(schema_gallery_remove cli-gallery-remove 0
    gallery remove --gallery ${MPUFACE_IDN}/schema_enroll.db --subject cara3 --json)
set_tests_properties(cli.schema_gallery_remove PROPERTIES DEPENDS cli.schema_enroll)
mpuface_schema_test(schema_gallery_list cli-gallery-list 0
    gallery list --gallery ${MPUFACE_IDN_DB} --json)
mpuface_schema_test(schema_gallery_list_subject cli-gallery-list 0
    gallery list --gallery ${MPUFACE_IDN_DB} --subject cara1 --json)
mpuface_schema_test(schema_gallery_check cli-gallery-check 0
    gallery check --gallery ${MPUFACE_IDN_DB} --json)
mpuface_schema_test(schema_gallery_backup cli-gallery-backup 0
    gallery backup --gallery ${MPUFACE_IDN_DB} --out ${MPUFACE_IDN}/schema_backup.db --json)
mpuface_schema_test(schema_gallery_restore cli-gallery-restore 0
    gallery restore --gallery ${MPUFACE_IDN}/schema_restored.db
    --from ${MPUFACE_IDN}/schema_backup.db --json)
set_tests_properties(cli.schema_gallery_restore PROPERTIES DEPENDS cli.schema_gallery_backup)
mpuface_schema_test(schema_gallery_upgrade cli-gallery-upgrade 0
    gallery upgrade --gallery ${MPUFACE_IDN}/schema_restored.db --json)
set_tests_properties(cli.schema_gallery_upgrade PROPERTIES DEPENDS cli.schema_gallery_restore)
mpuface_schema_test(schema_gallery_export cli-gallery-export 0
    gallery export --gallery ${MPUFACE_IDN_DB} --subject cara1
    --out ${MPUFACE_IDN}/schema_export.ply --json)
# The score normalisation's cohort, on a copy of the shared gallery (which stays as it is).
set(MPUFACE_COHORT_DB ${MPUFACE_IDN}/cohort.db)
add_test(NAME cli.gallery_cohort_clean COMMAND ${CMAKE_COMMAND} -E rm -f ${MPUFACE_COHORT_DB})
set_tests_properties(cli.gallery_cohort_clean PROPERTIES FIXTURES_SETUP cohort_clean)
mpuface_cli_test(gallery_cohort_copy 0 "backup of"
    ARGS gallery backup --gallery ${MPUFACE_IDN_DB} --out ${MPUFACE_COHORT_DB})
set_tests_properties(cli.gallery_cohort_copy PROPERTIES FIXTURES_SETUP cohort_gallery
                     FIXTURES_REQUIRED "identify_gallery;cohort_clean")
mpuface_schema_test(schema_gallery_cohort cli-gallery-cohort 0
    gallery cohort --gallery ${MPUFACE_COHORT_DB} --json)
mpuface_cli_test(gallery_cohort_small 0
    "cohort of [0-9]+ subjects, [0-9]+ templates normalised.*scores stay raw until the cohort has more than 30 subjects"
    ARGS gallery cohort --gallery ${MPUFACE_COHORT_DB})
mpuface_cli_test(gallery_cohort_identify 0 "rank +subject +score +normalised"
    ARGS identify --gallery ${MPUFACE_COHORT_DB} ${MPUFACE_IDN}/cara1_frontal2.ply)
# The cohort calibrated the decisions: verify takes its threshold unless --threshold is given,
# identify says its decision is calibrated; `calibrate` is the same command at the top level.
mpuface_cli_test(calibrate_verify 0 "\"calibrated\": true,.*\"threshold\": 0\\.[0-9]+"
    ARGS verify --gallery ${MPUFACE_COHORT_DB} --subject cara1 ${MPUFACE_IDN}/cara1_frontal2.ply --json)
mpuface_cli_test(calibrate_verify_given 0 "\"calibrated\": false,.*\"threshold\": 0\\.5,"
    ARGS verify --gallery ${MPUFACE_COHORT_DB} --subject cara1 ${MPUFACE_IDN}/cara1_frontal2.ply
         --threshold 0.5 --json)
mpuface_cli_test(calibrate_identify 0
    "\"decision\": {\n *\"calibrated\": true,\n *\"calibrated_templates\": 3,\n *\"mate_found\": true,\n *\"score\": 0\\.[0-9]+,\n *\"subject\": \"cara1\",\n *\"target_fpir\": 0\\.01,"
    ARGS identify --gallery ${MPUFACE_COHORT_DB} ${MPUFACE_IDN}/cara1_frontal2.ply --json)
# Ranked on the raw score, the identify threshold (measured normalised) does not apply.
mpuface_cli_test(calibrate_identify_raw 0 "\"decision\": {\n *\"calibrated\": false,"
    ARGS identify --gallery ${MPUFACE_COHORT_DB} ${MPUFACE_IDN}/cara1_frontal2.ply --normalise none
         --json)
mpuface_cli_test(calibrate_command 0
    "calibrated: verify accepts at score >= 0\\.[0-9]+ \\(FMR <= 0\\.0001 over 6 impostor pairs\\); identify names a mate at decision score >= 0\\.[0-9]+ \\(FPIR <= 0\\.05 over 3 searches"
    ARGS calibrate --gallery ${MPUFACE_COHORT_DB} --target-fmr 0.0001 --target-fpir 0.05)
set_tests_properties(cli.calibrate_verify cli.calibrate_verify_given cli.calibrate_identify
                     cli.calibrate_identify_raw cli.calibrate_command PROPERTIES
                     FIXTURES_REQUIRED cohort_gallery DEPENDS cli.gallery_cohort_identify)
set_tests_properties(cli.calibrate_command PROPERTIES DEPENDS
    "cli.calibrate_verify;cli.calibrate_verify_given;cli.calibrate_identify;cli.calibrate_identify_raw")
# A gallery grown past twice the size it was calibrated on is told to calibrate again (the
# calibration's size set to 1 in a copy, as if two templates had been enrolled since).
set(MPUFACE_STALE_DB ${MPUFACE_IDN}/stale.db)
add_test(NAME cli.calibrate_stale_setup
         COMMAND /usr/bin/python3 -c "import shutil, sqlite3; shutil.copy('${MPUFACE_COHORT_DB}', '${MPUFACE_STALE_DB}'); c = sqlite3.connect('${MPUFACE_STALE_DB}'); c.execute(\"UPDATE meta SET value = '1' WHERE key = 'calibration_templates'\"); c.commit()")
set_tests_properties(cli.calibrate_stale_setup PROPERTIES FIXTURES_REQUIRED cohort_gallery
                     DEPENDS cli.calibrate_command)
mpuface_cli_test(calibrate_stale 0 "calibrated for FPIR 0\\.05 on 1 templates; the gallery has 3 now: run `mpuface calibrate` again"
    ARGS identify --gallery ${MPUFACE_STALE_DB} ${MPUFACE_IDN}/cara1_frontal2.ply)
set_tests_properties(cli.calibrate_stale PROPERTIES DEPENDS cli.calibrate_stale_setup
                     FIXTURES_REQUIRED cohort_gallery)
mpuface_schema_test(schema_gallery_cohort_clear cli-gallery-cohort 0
    gallery cohort --gallery ${MPUFACE_COHORT_DB} --clear --json)
mpuface_cli_test(gallery_cohort_missing 3 "nowhere.db: no such gallery"
    ARGS gallery cohort --gallery ${MPUFACE_IDN}/nowhere.db)
set_tests_properties(cli.schema_gallery_cohort cli.gallery_cohort_small cli.gallery_cohort_identify
                     cli.schema_gallery_cohort_clear PROPERTIES FIXTURES_REQUIRED cohort_gallery)
set_tests_properties(cli.gallery_cohort_small PROPERTIES DEPENDS cli.schema_gallery_cohort)
set_tests_properties(cli.gallery_cohort_identify PROPERTIES DEPENDS cli.gallery_cohort_small)
set_tests_properties(cli.schema_gallery_cohort_clear PROPERTIES DEPENDS
                     "cli.calibrate_command;cli.calibrate_stale_setup")
set(MPUFACE_IDN_TESTS ${MPUFACE_IDN_TESTS} cli.schema_identify cli.schema_verify cli.schema_match
                      cli.schema_error_no_landmarks cli.schema_error_missing_file
                      cli.schema_landmarks cli.schema_landmarks_eval cli.schema_enroll
                      cli.schema_gallery_remove cli.schema_gallery_list
                      cli.schema_gallery_list_subject cli.schema_gallery_check
                      cli.schema_gallery_export cli.schema_gallery_backup
                      cli.schema_gallery_restore cli.schema_gallery_upgrade)
mpuface_schema_test(schema_devices cli-devices 0 devices --json)
mpuface_schema_test(schema_convert cli-convert 0
    convert ${MPUFACE_SAMPLE} ${MPUFACE_CLI_TMP}/schema_convert.ply --json)
mpuface_schema_test(schema_demo cli-demo 0 demo --subjects 2 --out ${MPUFACE_CLI_TMP}/demo_json --json)
mpuface_schema_test(schema_render cli-render 0
    render ${MPUFACE_SAMPLE} --out ${MPUFACE_CLI_TMP}/schema_render.png --curvature --json)
mpuface_schema_test(schema_synth cli-synth 0
    synth --subjects 1 --categories frontal1 --out ${MPUFACE_CLI_TMP}/schema_synth --json)
mpuface_schema_test(schema_info cli-info 0 info ${MPUFACE_SAMPLE} --json)
mpuface_identify_test(identify_json_error_on_stdout 4
    "\"code\": \"no_landmarks\",[^}]*\"exit_status\": 4,[^}]*\"message\": \"[^\"]*cara1_derecha.ply: no landmarks found"
    ARGS identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/cara1_derecha.ply --json)

# Errors: the file (or name) in the message, the exit status of its kind.
mpuface_identify_test(identify_no_landmarks 4 "cara1_derecha.ply: no landmarks found"
    ARGS identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/cara1_derecha.ply)
mpuface_identify_test(identify_missing_scan 3 "nowhere.ply: cannot read"
    ARGS identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/nowhere.ply)
mpuface_identify_test(identify_unknown_matcher 2 "unknown matcher 'nope' \\(known: adaptive, "
    ARGS identify --gallery ${MPUFACE_IDN_DB} ${MPUFACE_IDN}/cara1_frontal2.ply --matcher nope)
mpuface_identify_test(verify_unknown_subject 2 "g.db: no subject 'nobody'"
    ARGS verify --gallery ${MPUFACE_IDN_DB} --subject nobody ${MPUFACE_IDN}/cara1_frontal2.ply)
mpuface_identify_test(match_not_a_face 4 "quad.obj: too few points for a face scan"
    ARGS match ${MPUFACE_IDN}/cara1_frontal2.ply ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus/obj/quad.obj)
# An empty gallery (the rejected enrollment still creates it): no candidates, not an error, and
# no mate (exit 11).
mpuface_cli_test(identify_empty_setup 4 "enrolled 0 of 1 scans"
                 ARGS enroll --gallery ${MPUFACE_IDN}/empty.db --subject x
                      ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus/obj/quad.obj)
set_tests_properties(cli.identify_empty_setup PROPERTIES FIXTURES_REQUIRED identify_synth
                                                         FIXTURES_SETUP identify_empty)
mpuface_cli_test(identify_empty_gallery 11
                 "0 templates of 0 subjects.*no candidates: the gallery is empty"
                 ARGS identify --gallery ${MPUFACE_IDN}/empty.db ${MPUFACE_IDN}/cara1_frontal2.ply)
mpuface_cli_test(identify_empty_gallery_json 11 "\"candidates\": .],.*\"mate_found\": false"
                 ARGS identify --gallery ${MPUFACE_IDN}/empty.db ${MPUFACE_IDN}/cara1_frontal2.ply
                      --json)
set_tests_properties(cli.identify_empty_gallery cli.identify_empty_gallery_json
                     PROPERTIES FIXTURES_REQUIRED identify_empty)
set_tests_properties(${MPUFACE_IDN_TESTS} PROPERTIES FIXTURES_REQUIRED identify_gallery)
# These need no gallery fixture.
mpuface_cli_test(identify_missing_gallery 3 "nowhere.db: no such gallery"
                 ARGS identify --gallery ${MPUFACE_CLI_TMP}/nowhere.db ${MPUFACE_SAMPLE})
mpuface_cli_test(identify_not_a_gallery 2 "face_sample.wrl is not an mpuface gallery"
                 ARGS identify --gallery ${MPUFACE_SAMPLE} ${MPUFACE_SAMPLE})
mpuface_cli_test(identify_needs_gallery 2 "--gallery is required" ARGS identify ${MPUFACE_SAMPLE})
mpuface_cli_test(verify_bad_threshold 2 "--threshold: Value 2 not in range"
                 ARGS verify --gallery x.db --subject a ${MPUFACE_SAMPLE} --threshold 2)
mpuface_cli_test(match_missing_gallery_scan 3 "nowhere.ply: cannot read"
                 ARGS match ${MPUFACE_SAMPLE} ${MPUFACE_CLI_TMP}/nowhere.ply)
# --- end of identification block ---
