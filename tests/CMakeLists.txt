find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(talus_tests
  unit/test_neighbor.cpp
  unit/test_scenario_errors.cpp
  determinism/test_threads.cpp
  physics/test_impact.cpp
  physics/test_incline.cpp
  physics/test_conservation.cpp
)
target_link_libraries(talus_tests PRIVATE talus_lib GTest::gtest GTest::gtest_main)
target_include_directories(talus_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(talus_tests DISCOVERY_TIMEOUT 60)
