add_library(wetdem_core STATIC
  wetdem/analysis/analyze.cpp
  wetdem/analysis/fields.cpp
  wetdem/analysis/frames.cpp
  wetdem/analysis/maps.cpp
  wetdem/analysis/migration.cpp
  wetdem/analysis/options.cpp
  wetdem/analysis/pdf.cpp
  wetdem/analysis/recorder.cpp
  wetdem/analysis/repose.cpp
  wetdem/contact/contact_table.cpp
  wetdem/io/checkpoint.cpp
  wetdem/io/particle_csv.cpp
  wetdem/io/snapshot.cpp
  wetdem/io/vtu.cpp
  wetdem/liquid/migration.cpp
  wetdem/neighbor/linked_cells.cpp
  wetdem/neighbor/search_avx512.cpp
  wetdem/sim/config.cpp
  wetdem/sim/forces.cpp
  wetdem/sim/pair_kernel_avx512.cpp
  wetdem/sim/run.cpp
  wetdem/sim/setup.cpp
  wetdem/sim/system.cpp
  wetdem/state/particles.cpp
  wetdem/study/scheduler.cpp
  wetdem/study/study.cpp
)
# The AVX-512 pair kernel and search test are built for AVX-512 and called only on processors
# that have it (sim/pair_kernel.hpp, neighbor/search_kernel.hpp); every other unit stays portable.
set_source_files_properties(wetdem/sim/pair_kernel_avx512.cpp wetdem/neighbor/search_avx512.cpp
  PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512vl;-mbmi2")
target_include_directories(wetdem_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
# the figures script of `wetdem analyze`, built into the binary
set(WETDEM_FIGURES_SCRIPT ${PROJECT_SOURCE_DIR}/scripts/wetdem_figures.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${WETDEM_FIGURES_SCRIPT})
file(READ ${WETDEM_FIGURES_SCRIPT} WETDEM_FIGURES_PY)
configure_file(wetdem/analysis/figures_script.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/wetdem_figures_script.hpp @ONLY)
# the figures script of `wetdem study`, built into the binary
set(WETDEM_STUDY_FIGURES_SCRIPT ${PROJECT_SOURCE_DIR}/scripts/wetdem_study_figures.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${WETDEM_STUDY_FIGURES_SCRIPT})
file(READ ${WETDEM_STUDY_FIGURES_SCRIPT} WETDEM_STUDY_FIGURES_PY)
configure_file(wetdem/study/study_figures_script.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/wetdem_study_figures_script.hpp @ONLY)
target_include_directories(wetdem_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(wetdem_core
  PUBLIC OpenMP::OpenMP_CXX fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::TOMLPP PkgConfig::ZSTD ZLIB::ZLIB wetdem_warnings)
