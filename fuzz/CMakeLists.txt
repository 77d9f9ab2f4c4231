# The readers of user files under fuzzing. The targets are a library: the libFuzzer executables
# (UWSFM_FUZZ=ON, clang) and the corpus replay test (any compiler) both link it.
add_library(uwsfm_fuzz_targets STATIC fuzz_targets.cc scratch_files.cc)
target_include_directories(uwsfm_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(uwsfm_fuzz_targets PUBLIC uwsfm_io uwsfm_core)

if(UWSFM_FUZZ)
  foreach(target NavCsv CameraYaml RigYaml ColmapTextModel ColmapBinaryModel Database)
    string(REGEX REPLACE "([a-z])([A-Z])" "\\1_\\2" name ${target})
    string(TOLOWER "fuzz_${name}" executable)
    add_executable(${executable} libfuzzer_entry.cc)
    target_compile_definitions(${executable} PRIVATE UWSFM_FUZZ_TARGET=Fuzz${target})
    target_link_libraries(${executable} PRIVATE uwsfm_fuzz_targets)
    target_link_options(${executable} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
