find_package(tomlplusplus REQUIRED)  # Debian: libtomlplusplus-dev (scene files)
find_package(CLI11 2.1 CONFIG REQUIRED)  # Debian: libcli11-dev (the command line)
find_package(nlohmann_json 3.2 CONFIG REQUIRED)  # Debian: nlohmann-json3-dev (run.json)
add_executable(sph-dambreak main.cpp run_predictor_corrector.cpp run_verlet.cpp run_symplectic.cpp
  run_symplectic_mdbc.cpp)
target_link_libraries(sph-dambreak PRIVATE sph::sph sph_project_flags sph_examples_common
  tomlplusplus::tomlplusplus CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(sph-dambreak PRIVATE
  SPH_DAMBREAK_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# With the distributed layer, the same program runs under mpirun (run_distributed*.cpp).
if(SPH_WITH_MPI)
  target_sources(sph-dambreak PRIVATE run_distributed.cpp run_distributed_verlet.cpp
    run_distributed_mdbc.cpp)
  target_link_libraries(sph-dambreak PRIVATE sph::mpi)
  target_compile_definitions(sph-dambreak PRIVATE SPH_DAMBREAK_MPI)
endif()

if(SPH_BUILD_TESTS)
  # Debian's interpreter, which has python3-vtk9, before any other on the PATH.
  find_program(SPH_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(SPH_SYSTEM_PYTHON python3)
  add_test(NAME dambreak_smoke
    COMMAND ${SPH_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tests/dambreak_smoke.py $<TARGET_FILE:sph-dambreak>)
  add_test(NAME dambreak_bad_input
    COMMAND ${SPH_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tests/dambreak_bad_input.py $<TARGET_FILE:sph-dambreak>)
  add_test(NAME dambreak_reliability
    COMMAND ${SPH_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tests/dambreak_reliability.py $<TARGET_FILE:sph-dambreak>)
  add_test(NAME checkpoint_crash_consistency
    COMMAND ${SPH_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tests/checkpoint_crash_consistency.py $<TARGET_FILE:sph-dambreak>)
  add_test(NAME dambreak_output_errors
    COMMAND ${SPH_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tests/dambreak_output_errors.py $<TARGET_FILE:sph-dambreak>)
  if(SPH_WITH_MPI)
    add_test(NAME dambreak_ranks
      COMMAND ${SPH_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tests/mpi/dambreak_ranks.py
        ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:sph-dambreak>)
    set_tests_properties(dambreak_ranks PROPERTIES LABELS mpi TIMEOUT 900 ENVIRONMENT
      "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  endif()
endif()
