add_library(hmps_formfinding STATIC
  checkpoint.cpp
  filter.cpp
  formfind.cpp
  inner.cpp
  report.cpp
  report_html.cpp
  settings.cpp
  simp.cpp
  sites.cpp
  steps.cpp
  update.cpp
)
add_library(hmps::formfinding ALIAS hmps_formfinding)
target_include_directories(hmps_formfinding PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hmps_formfinding PUBLIC hmps::analysis hmps::geometry hmps::io hmps::solver)
# the filter's sums round as separate products and sums (no fused multiply-add, which the
# compiler chose for one neighbourhood layout and not the other), so that a form's history is
# the same whichever layout build_filter takes
set_source_files_properties(filter.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# report.html's 3-D view: three.js and OrbitControls from Debian's libjs-three, inlined into the
# library (.incbin) so that the page needs no network; without them the page shows the PNGs
set(HMPS_THREE_DIR /usr/share/javascript/three)
if(EXISTS ${HMPS_THREE_DIR}/three.min.js
   AND EXISTS ${HMPS_THREE_DIR}/examples/js/controls/OrbitControls.js)
  set_source_files_properties(report_html.cpp PROPERTIES
    COMPILE_DEFINITIONS "HMPS_THREE_JS=\"${HMPS_THREE_DIR}/three.min.js\";HMPS_ORBIT_JS=\"${HMPS_THREE_DIR}/examples/js/controls/OrbitControls.js\""
    OBJECT_DEPENDS "${HMPS_THREE_DIR}/three.min.js;${HMPS_THREE_DIR}/examples/js/controls/OrbitControls.js")
else()
  message(STATUS "libjs-three not found: report.html without its 3-D view")
endif()
