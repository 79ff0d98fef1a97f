# Still water settling in a 2D tank: pressure against depth, mass conservation.
add_executable(sph-hydrostatic-2d hydrostatic_2d.cpp)
target_link_libraries(sph-hydrostatic-2d PRIVATE sph::sph sph_project_flags sph_examples_common)

if(SPH_BUILD_TESTS)
  # A coarse run (dx = 0.02 m, 300 particles, 1 s); the program exits 1 when the pressure at
  # mid depth is off by more than 3 % or fluid is lost.
  add_test(NAME example_hydrostatic_2d COMMAND sph-hydrostatic-2d --dx 0.02)
  set_tests_properties(example_hydrostatic_2d PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
endif()
