# Depth-camera inputs on the command line (docs/formats.md): PCD files and depth PNGs, read with
# --intrinsics, --units and --up-axis. The inputs are the fuzz seeds of tests/fuzz/corpus/.
set(MPUFACE_PCD ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus/pcd)
set(MPUFACE_DEPTH_PNG ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus/depth_png/depth16.png)

# A 4 x 3 organised cloud with one NaN pixel: 11 points, triangulated.
mpuface_cli_test(info_pcd_ascii 0 "\"points\": 11,.*\"triangles\": [1-9]"
                 ARGS info ${MPUFACE_PCD}/organised_ascii.pcd --json)
mpuface_cli_test(info_pcd_compressed 0 "points +11.*triangles +[1-9]"
                 ARGS info ${MPUFACE_PCD}/organised_compressed.pcd)
# Metres, in PCL's optical frame (y down, z forward): the face side at z -600 mm.
mpuface_cli_test(info_pcd_metres_optical_frame 0 "bbox min +-[0-9.]+ -[0-9.]+ -630\\.000 mm"
                 ARGS info ${MPUFACE_PCD}/organised_compressed.pcd --units m --up-axis -y)
mpuface_cli_test(convert_pcd 0 "-> .*pcd.ply: 11 points, [1-9][0-9]* triangles, normals"
                 ARGS convert ${MPUFACE_PCD}/normals_binary.pcd ${MPUFACE_CLI_TMP}/pcd.ply)
# 8 x 6 pixels, two without depth: 46 points, open across the jump between columns 3 and 4.
mpuface_cli_test(info_depth_png 0 "\"points\": 46,.*\"triangles\": [1-9]"
                 ARGS info ${MPUFACE_DEPTH_PNG} --intrinsics 525,525,3.5,2.5 --json)
mpuface_cli_test(info_depth_png_scale 0 "bbox min +[-0-9.]+ [-0-9.]+ -1500\\.000 mm"
                 ARGS info ${MPUFACE_DEPTH_PNG} --intrinsics 525,525,3.5,2.5,0.001 --units m)
mpuface_cli_test(info_depth_png_no_intrinsics 2
                 "depth16.png: a depth image needs the camera intrinsics: pass --intrinsics fx,fy,cx,cy"
                 ARGS info ${MPUFACE_DEPTH_PNG})
mpuface_cli_test(info_depth_png_no_intrinsics_json 2 "\"code\": \"bad_request\""
                 ARGS info ${MPUFACE_DEPTH_PNG} --json)
mpuface_cli_test(bad_intrinsics 2 "--intrinsics: intrinsics '525,x,3,2': fy 'x' is not a number"
                 ARGS info ${MPUFACE_DEPTH_PNG} --intrinsics 525,x,3,2)
mpuface_cli_test(bad_intrinsics_count 2 "intrinsics '525,525,3': 3 values"
                 ARGS convert ${MPUFACE_DEPTH_PNG} ${MPUFACE_CLI_TMP}/x.ply --intrinsics 525,525,3)
mpuface_cli_test(bad_units 2 "units 'inch' is not a length unit: mm, cm or m"
                 ARGS render ${MPUFACE_SAMPLE} --out ${MPUFACE_CLI_TMP}/x.png --units inch)
mpuface_cli_test(bad_up_axis 2 "up axis 'x' is not supported: y, z, -y or -z"
                 ARGS landmarks ${MPUFACE_SAMPLE} --up-axis x)
mpuface_cli_test(read_options_in_help 0 "--intrinsics.*--units.*--up-axis" ARGS identify --help)
mpuface_cli_test(enroll_read_options_in_help 0 "--intrinsics.*--units.*--up-axis"
                 ARGS enroll --help)
# enroll reads its scans with the same options: without intrinsics the PNG is rejected with the
# reason; with them it is read (and then too small to be a face).
mpuface_cli_test(enroll_depth_png_no_intrinsics 4
                 "rejected: .*depth16.png: a depth image needs the camera intrinsics"
                 ARGS enroll --gallery ${MPUFACE_CLI_TMP}/depth.db --subject d ${MPUFACE_DEPTH_PNG})
mpuface_cli_test(enroll_depth_png_read 4 "rejected: depth16.png: too few points for a face scan \\(46,"
                 ARGS enroll --gallery ${MPUFACE_CLI_TMP}/depth.db --subject d ${MPUFACE_DEPTH_PNG}
                      --intrinsics 525,525,3.5,2.5)
set_tests_properties(cli.enroll_depth_png_no_intrinsics cli.enroll_depth_png_read
                     PROPERTIES RESOURCE_LOCK depth_db)
