find_package(benchmark REQUIRED)

add_executable(sim_benchmark sim_benchmark.cc)
target_link_libraries(sim_benchmark PRIVATE uwsfm_sim benchmark::benchmark)
