# ctest example_collapse_2d: runs sph-collapse-2d (EXE) to T = 0.5 into OUT, requires exit
# status 0 and OUT/surge_front.csv.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${EXE} --t-end 0.5 --out ${OUT} RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "sph-collapse-2d exited with status ${status}")
endif()
if(NOT EXISTS ${OUT}/surge_front.csv)
  message(FATAL_ERROR "sph-collapse-2d did not write ${OUT}/surge_front.csv")
endif()
