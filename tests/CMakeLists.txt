find_package(GTest REQUIRED)
include(GoogleTest)

# Every test file in unit/, physics/ and regression/ becomes part of one test binary; each
# GoogleTest case is registered with ctest on its own.
file(GLOB WETDEM_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/physics/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/regression/*.cpp)
add_executable(wetdem_tests ${WETDEM_TEST_SOURCES})
target_include_directories(wetdem_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wetdem_tests PRIVATE wetdem_core GTest::gtest GTest::gtest_main wetdem_warnings)
target_compile_definitions(wetdem_tests PRIVATE
  WETDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WETDEM_BINARY="$<TARGET_FILE:wetdem>")
add_dependencies(wetdem_tests wetdem)
gtest_discover_tests(wetdem_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
