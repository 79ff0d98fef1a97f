add_subdirectory(dambreak)
