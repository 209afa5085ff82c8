# SPDX-License-Identifier: Apache-2.0
# limo::report: the self-contained HTML report (inline SVG plots, PNG cloud views).
limo_add_layer(report
  SOURCES report.cpp svg.cpp png.cpp calibration_plot.cpp
  PUBLIC limo::eval
  PRIVATE limo::io ZLIB::ZLIB)
