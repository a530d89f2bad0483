add_executable(wetdem main.cpp)
target_link_libraries(wetdem PRIVATE wetdem_core CLI11::CLI11 wetdem_warnings)
