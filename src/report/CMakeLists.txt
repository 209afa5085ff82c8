# SPDX-License-Identifier: Apache-2.0
# limo::report: the self-contained HTML report (inline SVG plots, PNG cloud views).
add_library(limo_report
  report.cpp
  svg.cpp
  png.cpp
)
add_library(limo::report ALIAS limo_report)
set_target_properties(limo_report PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
target_include_directories(limo_report PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(limo_report PUBLIC limo::limo PRIVATE ZLIB::ZLIB)
limo_set_warnings(limo_report)
