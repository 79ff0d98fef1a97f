# The distributed layer's multi-rank tests (SPH_WITH_MPI): one doctest executable run on 1, 2, 3
# and 4 ranks, and the failure modes of a job. Open MPI refuses to start as root and more ranks
# than cores unless told; CI runs as root on 2 cores.
add_executable(sph_mpi_tests main.cpp test_exchange.cpp test_distributed_rates.cpp
  test_distributed_solver.cpp test_distributed_checkpoint.cpp)
target_include_directories(sph_mpi_tests PRIVATE ${DOCTEST_INCLUDE_DIR})
target_link_libraries(sph_mpi_tests PRIVATE sph::mpi sph_project_flags)

add_executable(sph_mpi_failure_probe failure_probe.cpp)
target_link_libraries(sph_mpi_failure_probe PRIVATE sph::mpi sph_project_flags)

set(SPH_MPI_TEST_ENV OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1)
foreach(ranks 1 2 3 4)
  add_test(NAME sph_mpi_tests_${ranks}
    COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe
      ${MPIEXEC_PREFLAGS} $<TARGET_FILE:sph_mpi_tests> ${MPIEXEC_POSTFLAGS})
  set_tests_properties(sph_mpi_tests_${ranks} PROPERTIES ENVIRONMENT "${SPH_MPI_TEST_ENV}"
    TIMEOUT 300 LABELS mpi)
endforeach()
add_test(NAME sph_mpi_failure_modes
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/failure_modes.py ${MPIEXEC_EXECUTABLE}
    $<TARGET_FILE:sph_mpi_failure_probe> 2)
set_tests_properties(sph_mpi_failure_modes PROPERTIES ENVIRONMENT "${SPH_MPI_TEST_ENV}"
  TIMEOUT 300 LABELS mpi)
