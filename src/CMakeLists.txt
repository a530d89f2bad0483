add_library(wetdem_core STATIC
  wetdem/contact/contact_table.cpp
  wetdem/io/checkpoint.cpp
  wetdem/io/particle_csv.cpp
  wetdem/io/snapshot.cpp
  wetdem/io/vtu.cpp
  wetdem/liquid/migration.cpp
  wetdem/neighbor/linked_cells.cpp
  wetdem/sim/config.cpp
  wetdem/sim/forces.cpp
  wetdem/sim/run.cpp
  wetdem/sim/setup.cpp
  wetdem/sim/system.cpp
  wetdem/state/particles.cpp
)
target_include_directories(wetdem_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(wetdem_core
  PUBLIC OpenMP::OpenMP_CXX fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::TOMLPP ZLIB::ZLIB wetdem_warnings)
