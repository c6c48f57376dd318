# The stages after the simulation meet it through run files only: bedload_render and
# bedload_report link bedload_core and bedload_runfile, never bedload_engine, directly or
# through another target. At configure time every target each stage links is listed,
# following LINK_LIBRARIES and INTERFACE_LINK_LIBRARIES to the end, into
# stage_links/<stage>.txt; the test StageLinks.* fails when bedload_engine is among them.
# StageLinks.CheckSeesAnEngineLink runs the same check on a list that holds the engine and
# passes only when the check fails for that reason, so the check can fail. Imported targets
# of other directories (HDF5, PNG, ...) end the walk: they link nothing of the project.

# Appends to `out_var` every target `target` links, directly or through others.
function(bedload_linked_targets target out_var)
  set(seen ${${out_var}})
  foreach(property LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(libraries ${target} ${property})
    if(NOT libraries)
      continue()
    endif()
    foreach(library IN LISTS libraries)
      # $<LINK_ONLY:x> is how a static library passes on its private dependencies.
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" library "${library}")
      if(TARGET ${library} AND NOT library IN_LIST seen)
        get_target_property(aliased ${library} ALIASED_TARGET)
        if(aliased)
          set(library ${aliased})
        endif()
        list(APPEND seen ${library})
        bedload_linked_targets(${library} seen)
      endif()
    endforeach()
  endforeach()
  set(${out_var} ${seen} PARENT_SCOPE)
endfunction()

foreach(stage bedload_render bedload_report)
  if(NOT TARGET ${stage})
    message(FATAL_ERROR "stage_links: no target ${stage} (tests/ must come after render/ and report/)")
  endif()
  set(linked "")
  bedload_linked_targets(${stage} linked)
  list(JOIN linked "\n" lines)
  file(WRITE ${CMAKE_BINARY_DIR}/stage_links/${stage}.txt "${lines}\n")
  add_test(NAME StageLinks.${stage}_does_not_link_the_engine
           COMMAND ${CMAKE_COMMAND} -DLIST=${CMAKE_BINARY_DIR}/stage_links/${stage}.txt
                   -DSTAGE=${stage} -DFORBIDDEN=bedload_engine
                   -P ${CMAKE_CURRENT_LIST_DIR}/check_stage_links.cmake)
  set_tests_properties(StageLinks.${stage}_does_not_link_the_engine PROPERTIES LABELS fast)
endforeach()

file(WRITE ${CMAKE_BINARY_DIR}/stage_links/engine_linked.txt "bedload_core\nbedload_engine\n")
add_test(NAME StageLinks.CheckSeesAnEngineLink
         COMMAND ${CMAKE_COMMAND} -DLIST=${CMAKE_BINARY_DIR}/stage_links/engine_linked.txt
                 -DSTAGE=a_stage_that_links_the_engine -DFORBIDDEN=bedload_engine
                 -P ${CMAKE_CURRENT_LIST_DIR}/check_stage_links.cmake)
set_tests_properties(StageLinks.CheckSeesAnEngineLink PROPERTIES
  PASS_REGULAR_EXPRESSION "a_stage_that_links_the_engine links bedload_engine" LABELS fast)
