# SPDX-License-Identifier: Apache-2.0
# Files: PCD / PLY point clouds, the encoder CSV, and the rig, config and result YAML (over the
# YAML toolkit of yaml.cpp), and the transform exported for robots (export.cpp).
limo_add_layer(io
  SOURCES fields.cpp pcd.cpp ply.cpp point_cloud_writer.cpp encoder_csv.cpp files.cpp
          yaml.cpp config_yaml.cpp rig_yaml.cpp result_yaml.cpp
          export.cpp result_summary.cpp
  PUBLIC limo::core
  PRIVATE yaml-cpp liblzf::liblzf)
