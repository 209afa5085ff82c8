# SPDX-License-Identifier: Apache-2.0
# The paper's evaluation (Sec. V): planar regions, plane-fitting error, sweep and stability.
limo_add_layer(eval
  SOURCES evaluate.cpp experiments.cpp
  PUBLIC limo::pipeline
  PRIVATE limo::io yaml-cpp TBB::tbb)
