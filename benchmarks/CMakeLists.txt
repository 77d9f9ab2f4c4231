find_package(benchmark REQUIRED)

add_executable(sim_benchmark sim_benchmark.cc)
target_link_libraries(sim_benchmark PRIVATE uwsfm_sim benchmark::benchmark)

add_executable(kernels_benchmark kernels_benchmark.cc)
target_link_libraries(kernels_benchmark PRIVATE uwsfm_mapper uwsfm_dense uwsfm_features uwsfm_sim uwsfm_io benchmark::benchmark)

add_executable(peer_benchmark peer_benchmark.cc)
target_link_libraries(peer_benchmark PRIVATE uwsfm_io CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
