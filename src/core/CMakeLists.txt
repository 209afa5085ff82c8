# SPDX-License-Identifier: Apache-2.0
# Plain data and the rules on it: Scan, EncoderSamples, Rig, every config struct with its
# defaults and Validate(), CalibrationResult, limo::Error, the data-file finder.
limo_add_layer(core
  SOURCES error.cpp types.cpp config.cpp parameters.cpp result.cpp format.cpp data_files.cpp
  PUBLIC Eigen3::Eigen)
