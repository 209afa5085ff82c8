# SPDX-License-Identifier: Apache-2.0
# The paper's evaluation (Sec. V): planar regions, plane-fitting error, sweep and stability, and
# their CSV / JSON files (writers.cpp: one JSON and CSV writer, eval/json_csv.hpp).
limo_add_layer(eval
  SOURCES evaluate.cpp experiments.cpp writers.cpp
  PUBLIC limo::pipeline
  PRIVATE limo::io yaml-cpp TBB::tbb)
