# Only where MPI is found (Debian: libopenmpi-dev); uwsfm builds and runs without it.
add_library(uwsfm_distributed mpi_cluster_jobs.cc mpi_map.cc)
target_link_libraries(uwsfm_distributed PUBLIC uwsfm_mapper MPI::MPI_CXX PRIVATE fmt::fmt)
