# SPDX-License-Identifier: Apache-2.0
# The paper's method (Sec. IV), one file per stage, and the orchestrator Calibrate().
limo_add_layer(pipeline
  SOURCES
    motor.cpp            # stage 1: theta(t) from the encoder
    preprocess.cpp       # stage 0: ranges, coverage, crop boxes
    assemble.cpp         # eq. 1: points into the base frame
    kernels.cpp          # IV-A: voxel kernels
    neighbors.cpp        # eq. 6: adaptive kNN neighbourhoods
    plane_fit.cpp        # eqs. 7-8: weighted plane fit and planarity
    homogenize.cpp       # IV-A: normal homogenization
    correspondences.cpp  # eq. 4: point pairs across motor angles
    residuals.cpp        # eqs. 9-10 and the point-to-plane refinement, analytic Jacobians
    solve.cpp            # eqs. 11-12: Levenberg-Marquardt (Ceres)
    solve_reduced.cpp    # the refinement's reduced solver
    solve_pairs.cpp      # the point-pair levels' analytic solver
    uncertainty.cpp      # covariance and observability per parameter
    level.cpp            # stage 9: one outer pass, and the passes of one level
    starts.cpp           # the first level's several starts and their agreement
    diagnose.cpp         # the verdict, held parameters, hints and warnings
    calibrate.cpp        # the orchestrator: Prepare, RunStarts, RunLevels, MakeResult, Diagnose
  PUBLIC limo::core
  PRIVATE Ceres::ceres TBB::tbb)
