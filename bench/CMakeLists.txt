add_executable(talus_bench flume_bench.cpp)
target_link_libraries(talus_bench PRIVATE talus_lib)
