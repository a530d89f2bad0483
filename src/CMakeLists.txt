set(WETDEM_CORE_SOURCES
  wetdem/analysis/analyze.cpp
  wetdem/analysis/depth_profile.cpp
  wetdem/analysis/discharge.cpp
  wetdem/analysis/fields.cpp
  wetdem/analysis/frames.cpp
  wetdem/analysis/heap.cpp
  wetdem/analysis/maps.cpp
  wetdem/analysis/migration.cpp
  wetdem/analysis/options.cpp
  wetdem/analysis/pdf.cpp
  wetdem/analysis/recorder.cpp
  wetdem/analysis/repose.cpp
  wetdem/boundary/periodic.cpp
  wetdem/case/config.cpp
  wetdem/core/build_info.cpp
  wetdem/core/simd.cpp
  wetdem/contact/contact_table.cpp
  wetdem/engine/forces.cpp
  wetdem/engine/pair_kernel_simd.cpp
  wetdem/engine/system.cpp
  wetdem/io/checkpoint.cpp
  wetdem/io/state_digest.cpp
  wetdem/engine/wall_loads.cpp
  wetdem/analysis/wall_loads_summary.cpp
  wetdem/io/particle_csv.cpp
  wetdem/io/snapshot.cpp
  wetdem/io/vtu.cpp
  wetdem/liquid/migration.cpp
  wetdem/mesh/mesh_contacts.cpp
  wetdem/mesh/stl.cpp
  wetdem/mesh/triangle_grid.cpp
  wetdem/mesh/triangle_mesh.cpp
  wetdem/neighbor/linked_cells.cpp
  wetdem/neighbor/search_simd.cpp
  wetdem/parallel/rank_team.cpp
  wetdem/parallel/slabs.cpp
  wetdem/parallel/state_packet.cpp
  wetdem/run/info.cpp
  wetdem/run/run.cpp
  wetdem/run/steady.cpp
  wetdem/scene/random_placement.cpp
  wetdem/scene/scene_kind.cpp
  wetdem/scene/species.cpp
  wetdem/scene/setup.cpp
  wetdem/state/particles.cpp
  wetdem/study/scheduler.cpp
  wetdem/study/study.cpp
  wetdem/walls/mesh_wall.cpp
  wetdem/walls/motion_table.cpp
)
# the figures scripts of `wetdem analyze` and `wetdem study`, built into the binary
set(WETDEM_FIGURES_SCRIPT ${PROJECT_SOURCE_DIR}/scripts/wetdem_figures.py)
set(WETDEM_STUDY_FIGURES_SCRIPT ${PROJECT_SOURCE_DIR}/scripts/wetdem_study_figures.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${WETDEM_FIGURES_SCRIPT}
                                                               ${WETDEM_STUDY_FIGURES_SCRIPT})
file(READ ${WETDEM_FIGURES_SCRIPT} WETDEM_FIGURES_PY)
file(READ ${WETDEM_STUDY_FIGURES_SCRIPT} WETDEM_STUDY_FIGURES_PY)
configure_file(wetdem/analysis/figures_script.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/wetdem_figures_script.hpp @ONLY)
configure_file(wetdem/study/study_figures_script.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/wetdem_study_figures_script.hpp @ONLY)

# The vector kernels (engine/pair_kernel_simd.cpp, neighbor/search_simd.cpp) are compiled by
# Highway for every target of this architecture and dispatched at run time (core/simd.hpp); every
# unit is built for the baseline processor. SVE's vector types are sizeless and cannot be members
# of the lane law's structs: on 64-bit Arm the kernel units are compiled again, once per SVE
# vector length that Highway has a target for (SVE_256: 256 bits, e.g. Neoverse V1, Graviton 3;
# SVE2_128: 128 bits, e.g. Neoverse N2, Graviton 4), with -msve-vector-bits, so that the lanes
# keep fixed-length SVE types (engine/simd_lanes-inl.h); each such unit compiles that target
# only, and core/simd.cpp calls it where the processor has that length. The length-agnostic SVE
# targets and RISC-V V stay out; SSSE3 is below the SSE4 floor.
set(WETDEM_HWY_DISABLED "HWY_DISABLED_TARGETS=(HWY_SVE|HWY_SVE2|HWY_SVE_256|HWY_SVE2_128|HWY_RVV|HWY_SSSE3)")
set(WETDEM_SVE_OBJECTS "")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  foreach(sve IN ITEMS "256;HWY_SVE_256;sve256" "128;HWY_SVE2_128;sve2_128")
    list(GET sve 0 bits)
    list(GET sve 1 target)
    list(GET sve 2 name)
    set(others "HWY_SVE|HWY_SVE2|HWY_SVE_256|HWY_SVE2_128")
    string(REPLACE "${target}" "0" others "${others}")
    add_library(wetdem_${name} OBJECT wetdem/engine/pair_kernel_simd.cpp
                                      wetdem/neighbor/search_simd.cpp)
    set_target_properties(wetdem_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_include_directories(wetdem_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_compile_options(wetdem_${name} PRIVATE -msve-vector-bits=${bits})
    target_compile_definitions(wetdem_${name} PRIVATE WETDEM_SVE_BITS=${bits}
      WETDEM_SVE_NAMESPACE=${name} "HWY_DISABLED_TARGETS=(${others}|HWY_RVV|HWY_SSSE3)")
    target_link_libraries(wetdem_${name} PRIVATE hwy::hwy wetdem_warnings fmt::fmt)
    list(APPEND WETDEM_SVE_OBJECTS $<TARGET_OBJECTS:wetdem_${name}>)
  endforeach()
endif()

# The build's provenance (core/build_info.hpp): the commit of the source tree, looked up at every
# build; the header changes, and build_info.cpp is compiled again, only when the commit does.
set(WETDEM_BUILD_INFO_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/wetdem_build_info.hpp)
add_custom_target(wetdem_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${WETDEM_BUILD_INFO_HEADER}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${WETDEM_BUILD_INFO_HEADER}
  VERBATIM)

# The library; `name` PIC for the Python module (a copy: the command line's stays non-PIC).
function(wetdem_core_library name pic)
  add_library(${name} STATIC ${WETDEM_CORE_SOURCES} ${WETDEM_SVE_OBJECTS})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ${pic})
  add_dependencies(${name} wetdem_build_info)
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_link_libraries(${name}
    PUBLIC OpenMP::OpenMP_CXX fmt::fmt nlohmann_json::nlohmann_json
    PRIVATE PkgConfig::TOMLPP PkgConfig::ZSTD ZLIB::ZLIB hwy::hwy wetdem_warnings)
  target_compile_definitions(${name} PRIVATE "${WETDEM_HWY_DISABLED}")
  if(WETDEM_SVE_OBJECTS)
    target_compile_definitions(${name} PRIVATE WETDEM_SVE_UNITS)
  endif()
endfunction()
wetdem_core_library(wetdem_core OFF)
if(WETDEM_PYTHON)
  wetdem_core_library(wetdem_core_pic ON)
endif()

# Several ranks (parallel/mpi_team.cpp): built where MPI is found (scripts/setup.sh installs
# OpenMPI); without it wetdem builds and runs on one rank as before.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND AND WETDEM_MPI)
  add_library(wetdem_mpi STATIC wetdem/parallel/mpi_team.cpp)
  target_link_libraries(wetdem_mpi PUBLIC wetdem_core MPI::MPI_CXX PRIVATE wetdem_warnings)
  target_compile_definitions(wetdem_mpi PUBLIC WETDEM_MPI)
  message(STATUS "wetdem: MPI found (${MPI_CXX_LIBRARY_VERSION_STRING}): runs on several ranks")
elseif(WETDEM_MPI)
  message(STATUS "wetdem: no MPI found: runs on one rank (scripts/setup.sh installs OpenMPI)")
endif()
