# SPDX-License-Identifier: Apache-2.0
# The ground-truth simulator: Mid-360 scan pattern, scenes, motor, disturbances.
limo_add_layer(sim
  SOURCES mid360.cpp scene.cpp disturbances.cpp real_scene.cpp simulate.cpp
  PUBLIC limo::core
  PRIVATE limo::io TBB::tbb)
