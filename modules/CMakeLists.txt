# Pure computation: no I/O, no threads, no clocks, no allocation after init.
# One library per module folder; exo_modules gathers them.
add_library(exo_modules INTERFACE)
foreach(m control gait primitives learning strategy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
    target_link_libraries(exo_modules INTERFACE exo_${m})
  endif()
endforeach()
