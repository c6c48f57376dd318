# cmake -DLIST=FILE -DSTAGE=NAME -DFORBIDDEN=TARGET -P check_stage_links.cmake
# Fails when FILE (one linked target a line, written by stage_links.cmake) names TARGET.
cmake_minimum_required(VERSION 3.20)
file(STRINGS ${LIST} linked)
if(NOT linked)
  message(FATAL_ERROR "${LIST}: no linked targets listed for ${STAGE}")
endif()
if(FORBIDDEN IN_LIST linked)
  list(JOIN linked ", " all)
  message(FATAL_ERROR "${STAGE} links ${FORBIDDEN} (it links: ${all})")
endif()
message(STATUS "${STAGE} links ${linked}, not ${FORBIDDEN}")
