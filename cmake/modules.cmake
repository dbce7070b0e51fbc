# The library's modules: one static library a folder, in one dependency order (docs/architecture.md).
#
#   mpuface_module(NAME DIR folder SOURCES ... [DEPS module...] [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
#
# makes the target mpuface_NAME from the listed sources (explicit: a new file is added here). Its
# headers are reachable only through its own include root, build/include_roots/NAME/, which holds
# one link NAME -> the module's folder: `#include "NAME/file.hpp"` compiles only in a target that
# links mpuface_NAME, directly or through a module that depends on it. DEPS are the modules it
# may include, linked PUBLIC (so the order is transitive); a module may name only modules declared
# before it, so the graph has no cycle. tests/layering/check_layering.py checks every #include line
# against this table (written to build/modules.txt), with the rules CMake cannot see.
set(MPUFACE_MODULES "")
set(MPUFACE_MODULE_TABLE "")

function(mpuface_module name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "DIR" "SOURCES;DEPS;PUBLIC_LIBS;PRIVATE_LIBS")
  foreach(dep IN LISTS arg_DEPS)
    if(NOT dep IN_LIST MPUFACE_MODULES)
      message(FATAL_ERROR "module ${name}: dependency ${dep} is not declared before it")
    endif()
  endforeach()
  get_filename_component(folder_name ${arg_DIR} NAME)
  if(NOT folder_name STREQUAL name)
    message(FATAL_ERROR "module ${name}: its folder ${arg_DIR} must be named like the module")
  endif()
  set(sources "")
  foreach(src IN LISTS arg_SOURCES)
    if(IS_ABSOLUTE ${src})
      list(APPEND sources ${src})
    else()
      list(APPEND sources ${CMAKE_SOURCE_DIR}/${arg_DIR}/${src})
    endif()
  endforeach()
  set(target mpuface_${name})
  add_library(${target} STATIC ${sources})
  set(root ${CMAKE_BINARY_DIR}/include_roots/${name})
  file(MAKE_DIRECTORY ${root})
  file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${arg_DIR} ${root}/${name} SYMBOLIC)
  target_include_directories(${target} PUBLIC ${root})
  set(dep_targets "")
  foreach(dep IN LISTS arg_DEPS)
    list(APPEND dep_targets mpuface_${dep})
  endforeach()
  target_link_libraries(${target} PUBLIC ${dep_targets} ${arg_PUBLIC_LIBS}
                                  PRIVATE ${arg_PRIVATE_LIBS})
  target_compile_options(${target} PRIVATE ${MPUFACE_WARNINGS})
  list(APPEND MPUFACE_MODULES ${name})
  set(MPUFACE_MODULES ${MPUFACE_MODULES} PARENT_SCOPE)
  list(JOIN arg_DEPS "," deps)
  set(MPUFACE_MODULE_TABLE "${MPUFACE_MODULE_TABLE}${name} ${arg_DIR} ${deps}\n" PARENT_SCOPE)
endfunction()

# Embeds FILES into a generated source (cmake/embed_kernels.cmake) as table NAMESPACE; the
# generated file's path is returned in OUT_VAR.
function(mpuface_embed out_var namespace from)
  set(files ${ARGN})
  set(out ${CMAKE_BINARY_DIR}/generated/${namespace}.cpp)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} "-DFILES=${files}" -DNAMESPACE=${namespace}
            -DFROM=${from} -P ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
    DEPENDS ${files} ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
    COMMENT "Embedding ${from}"
    VERBATIM)
  set(${out_var} ${out} PARENT_SCOPE)
endfunction()

# ---- the I/O core: no dependency but Eigen and libpng, so that the fuzzers can build it alone ---
mpuface_module(core DIR host/core SOURCES clock.cpp error.cpp format.cpp PUBLIC_LIBS Eigen3::Eigen)
target_include_directories(mpuface_core PUBLIC ${CMAKE_SOURCE_DIR}/host/include)
mpuface_module(io DIR host/io DEPS core
  SOURCES abs_reader.cpp bnt_reader.cpp declared_size.cpp grid_mesh.cpp lzf.cpp manifest.cpp
          obj_reader.cpp
          off_reader.cpp pcd_header.cpp pcd_reader.cpp ply_header.cpp ply_reader.cpp ply_writer.cpp
          png_depth_reader.cpp reader_util.cpp scan.cpp scan_io.cpp scan_options.cpp
          text_cursor.cpp vrml_parser.cpp vrml_reader.cpp vrml_tokens.cpp vrml_writer.cpp
          xyz_reader.cpp
  PRIVATE_LIBS PNG::PNG)
if(MPUFACE_FUZZ)
  return()
endif()

# ---- the chain ---------------------------------------------------------------------------------
mpuface_module(geometry DIR host/geometry DEPS io
  SOURCES filters.cpp kdtree.cpp normals.cpp resample.cpp scan_stats.cpp smooth.cpp
  PUBLIC_LIBS OpenMP::OpenMP_CXX)
mpuface_module(mpu DIR gallery/mpu DEPS geometry
  SOURCES mpu_build.cpp mpu_eval.cpp mpu_fits.cpp mpu_sharp.cpp mpu_support.cpp)
mpuface_module(registration DIR host/registration DEPS geometry
  SOURCES icp.cpp kdtree_correspondence.cpp score.cpp)

file(GLOB MPUFACE_KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.cl
     ${CMAKE_SOURCE_DIR}/kernels/*.h)
mpuface_embed(MPUFACE_KERNELS_CPP cl_embedded kernels/ ${MPUFACE_KERNEL_FILES})
mpuface_module(cl DIR host/cl DEPS core
  SOURCES cl_error.cpp devices.cpp kernel_sources.cpp runtime.cpp selftest.cpp
          ${MPUFACE_KERNELS_CPP}
  PUBLIC_LIBS OpenCL::OpenCL spdlog::spdlog)
target_compile_definitions(mpuface_cl PUBLIC CL_HPP_TARGET_OPENCL_VERSION=120
                                             CL_HPP_MINIMUM_OPENCL_VERSION=120)
mpuface_module(embree DIR host/embree DEPS registration
  SOURCES embree_closest.cpp embree_mesh.cpp embree_ray.cpp embree_scene.cpp PUBLIC_LIBS embree)

mpuface_embed(MPUFACE_FACE_ASSETS_CPP face_embedded host/face/assets/
              ${CMAKE_SOURCE_DIR}/host/face/assets/reference_upper_face.ply)
mpuface_module(face DIR host/face DEPS mpu registration
  SOURCES crop.cpp curvature.cpp detect.cpp detect_regions.cpp fallback.cpp frame.cpp
          frame_refine.cpp locate_face.cpp nose_candidates.cpp prepare_face.cpp probe.cpp
          scan_quality.cpp symmetry.cpp ${MPUFACE_FACE_ASSETS_CPP})

# kernels/: the layout headers that the template code shares with the OpenCL programs.
add_library(mpuface_kernel_headers INTERFACE)
target_include_directories(mpuface_kernel_headers INTERFACE ${CMAKE_SOURCE_DIR}/kernels)
mpuface_module(bake DIR gallery/bake DEPS mpu
  SOURCES arena.cpp bake.cpp sampler.cpp template_format.cpp template_mesh.cpp template_prune.cpp
  PUBLIC_LIBS mpuface_kernel_headers)
mpuface_module(match DIR host/match DEPS bake cl embree registration
  SOURCES adaptive_cpu.cpp adaptive_ocl.cpp adaptive_ocl_apron.cpp adaptive_ocl_batch.cpp
          adaptive_ocl_device.cpp adaptive_ocl_stream.cpp embree_matcher.cpp kdtree_centroid.cpp kdtree_matcher.cpp
          matcher.cpp matcher_registry.cpp)
mpuface_module(identify DIR host/identify DEPS match
  SOURCES decision_threshold.cpp identify.cpp identify_detail.cpp probe_norm.cpp score_norm.cpp
          identify_sharded.cpp verify.cpp wire.cpp)
mpuface_module(store DIR gallery/store DEPS identify
  SOURCES gallery_calibration.cpp gallery_cohort.cpp gallery_load.cpp gallery_schema.cpp gallery_shard.cpp
          gallery_store.cpp gallery_upgrade.cpp sqlite_db.cpp
  PUBLIC_LIBS SQLite::SQLite3)
mpuface_module(enroll DIR gallery/enroll DEPS store face
  SOURCES calibrate.cpp cohort.cpp duplicate_check.cpp enroll.cpp enroll_batch.cpp)
mpuface_module(api DIR host/api DEPS enroll
  SOURCES batcher.cpp c_api.cpp c_api_results.cpp engine.cpp engine_gallery.cpp engine_shard.cpp
          status.cpp
          version.cpp
  PUBLIC_LIBS Threads::Threads)
mpuface_module(service DIR host/service DEPS api
  SOURCES http_connection.cpp http_errors.cpp http_exchange.cpp http_message.cpp http_server.cpp
          metrics.cpp request_screen.cpp routes.cpp routes_admin.cpp routes_scan.cpp scan_body.cpp
          quality_json.cpp service.cpp
  PUBLIC_LIBS nlohmann_json::nlohmann_json spdlog::spdlog
  PRIVATE_LIBS Boost::headers OpenSSL::SSL OpenSSL::Crypto)

# ---- beside the chain: the data generator and the evaluation (nothing in the chain uses them) --
mpuface_module(synth DIR host/synth DEPS face embree
  SOURCES artefacts.cpp builtin_face.cpp builtin_face_parts.cpp camera_presets.cpp capture.cpp
          capture_head.cpp capture_pose.cpp dataset.cpp depth_camera.cpp face_model.cpp
          fmm_reader.cpp head_body.cpp head_scene.cpp head_skull.cpp png_writer.cpp
          preset_fields.cpp presets.cpp range_mesh.cpp reference_face.cpp render.cpp
          render_legend.cpp scanner.cpp subdivide.cpp
  PUBLIC_LIBS nlohmann_json::nlohmann_json PRIVATE_LIBS OpenMeshCore OpenMeshTools PNG::PNG)
mpuface_embed(MPUFACE_EVAL_SCRIPTS_CPP eval_embedded host/eval/
              ${CMAKE_SOURCE_DIR}/host/eval/plot_eval.py)
mpuface_module(eval DIR host/eval DEPS enroll synth
  SOURCES basin.cpp clopper_pearson.cpp deviation_colors.cpp eval.cpp eval_inputs.cpp open_set.cpp
          eval_match.cpp landmark_eval.cpp
          metrics.cpp plots.cpp protocol.cpp raw_captures.cpp report.cpp report_json.cpp
          report_markdown.cpp report_open_set.cpp score_files.cpp side_by_side.cpp side_by_side_data.cpp
          side_by_side_items.cpp side_by_side_report.cpp side_by_side_setup.cpp
          ${MPUFACE_EVAL_SCRIPTS_CPP}
  PUBLIC_LIBS nlohmann_json::nlohmann_json)

file(WRITE ${CMAKE_BINARY_DIR}/modules.txt.tmp
     "# module folder dependencies (written by cmake/modules.cmake)\n${MPUFACE_MODULE_TABLE}")
file(COPY_FILE ${CMAKE_BINARY_DIR}/modules.txt.tmp ${CMAKE_BINARY_DIR}/modules.txt
     ONLY_IF_DIFFERENT)
