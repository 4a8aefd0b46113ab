add_executable(talus_bench flume_bench.cpp)
target_link_libraries(talus_bench PRIVATE talus_lib)
target_compile_definitions(talus_bench PRIVATE TALUS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
