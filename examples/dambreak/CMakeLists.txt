add_executable(sph-dambreak main.cpp run_predictor_corrector.cpp run_verlet.cpp run_symplectic.cpp)
target_link_libraries(sph-dambreak PRIVATE sph::sph sph_project_flags)
target_compile_definitions(sph-dambreak PRIVATE
  SPH_DAMBREAK_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
