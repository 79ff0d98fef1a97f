find_package(benchmark REQUIRED)
# Every bench/bench_*.cpp becomes its own Google Benchmark executable.
file(GLOB SPH_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${SPH_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sph::sph sph_project_flags benchmark::benchmark)
endforeach()
# bench_solver and bench_decomposition build the dam-break example's MARIN scene from its file.
find_package(tomlplusplus REQUIRED)
foreach(name bench_solver bench_decomposition)
  target_link_libraries(${name} PRIVATE tomlplusplus::tomlplusplus)
  target_compile_definitions(${name} PRIVATE
    SPH_DAMBREAK_DIR="${PROJECT_SOURCE_DIR}/examples/dambreak")
endforeach()
# With the distributed layer: the exchanges between ranks, timed under mpirun.
if(SPH_WITH_MPI)
  add_executable(bench_exchange mpi/bench_exchange.cpp)
  target_link_libraries(bench_exchange PRIVATE sph::mpi sph_project_flags benchmark::benchmark
    tomlplusplus::tomlplusplus)
  target_compile_definitions(bench_exchange PRIVATE
    SPH_DAMBREAK_DIR="${PROJECT_SOURCE_DIR}/examples/dambreak")
endif()
