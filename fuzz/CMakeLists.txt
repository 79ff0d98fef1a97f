# Fuzz targets (libFuzzer, AddressSanitizer + UndefinedBehaviorSanitizer) for every reader of
# outside data: scene files, checkpoints, the command line, measured-series CSV files.
# Configured by the top-level CMakeLists.txt with -DSPH_BUILD_FUZZ=ON and clang++; run them
# with scripts/fuzz.sh SECONDS (docs/reliability.md, "Fuzzing").
find_package(tomlplusplus REQUIRED)
find_package(CLI11 2.1 CONFIG REQUIRED)

set(SPH_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
  -fno-omit-frame-pointer -g)

# Where the dam-break example's sources and scene files are.
set(SPH_FUZZ_DAMBREAK_DIR ${PROJECT_SOURCE_DIR}/examples/dambreak)

function(sph_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${SPH_FUZZ_FLAGS} -Wall -Wextra -Wpedantic
    $<$<BOOL:${SPH_WARNINGS_AS_ERRORS}>:-Werror>)
  target_link_options(${name} PRIVATE ${SPH_FUZZ_FLAGS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
    ${SPH_FUZZ_DAMBREAK_DIR} ${PROJECT_SOURCE_DIR}/examples)
  target_compile_definitions(${name} PRIVATE SPH_DAMBREAK_DIR="${SPH_FUZZ_DAMBREAK_DIR}")
  target_link_libraries(${name} PRIVATE sph::sph tomlplusplus::tomlplusplus CLI11::CLI11)
endfunction()

sph_fuzz_target(fuzz_scene)
sph_fuzz_target(fuzz_command_line)
sph_fuzz_target(fuzz_csv)
sph_fuzz_target(fuzz_checkpoint_file)
sph_fuzz_target(fuzz_checkpoint_state)

# The seed checkpoints: an ordinary (uninstrumented) program writing real states.
add_executable(sph_fuzz_make_seeds make_seeds.cpp)
target_include_directories(sph_fuzz_make_seeds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(sph_fuzz_make_seeds PRIVATE -Wall -Wextra -Wpedantic
  $<$<BOOL:${SPH_WARNINGS_AS_ERRORS}>:-Werror>)
target_link_libraries(sph_fuzz_make_seeds PRIVATE sph::sph)
