# A user-defined kernel and equation of state, checked against the library's concepts and
# plugged into sph::Solver.
add_executable(sph-custom-components custom_components.cpp)
target_link_libraries(sph-custom-components PRIVATE sph::sph sph_project_flags)

if(SPH_BUILD_TESTS)
  add_test(NAME example_custom_components COMMAND sph-custom-components)
  set_tests_properties(example_custom_components PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
endif()
