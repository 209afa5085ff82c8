// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Loading a scan and its encoder stream for the commands: from a bag or from plain files, with
// the command line's overrides of the rig's stream settings and of the input window.

#include <functional>
#include <string>

#include "commands.hpp"
#include "limo/core/config.hpp"
#include "limo/core/types.hpp"

namespace limo::cli {

/// True when stderr is a terminal (progress bars are drawn only then).
bool StderrIsTerminal();

/// A one-line progress bar on stderr, drawn only when enabled (a terminal, not --quiet).
class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  void Update(double fraction);
  /// A callback for the library (nullptr-equivalent when disabled).
  std::function<void(double)> Callback();
  void Clear();

 private:
  std::string label_;
  bool enabled_;
  int last_percent_ = -1;
  bool drawn_ = false;
};

/// The rig's lidar/motor stream settings with --lidar-topic, --motor-topic, --time-field and
/// --time-unit applied.
Rig WithOverrides(Rig rig, const InputOptions& o);
/// input.start_s / duration_s / max_points with --start, --duration and --max-points applied.
InputConfig WithOverrides(InputConfig c, const InputOptions& o);

/// What LoadInput read.
struct LoadedInput {
  Scan scan;
  EncoderSamples encoder;
  std::string source;   ///< the bag or the point file
  std::string details;  ///< one line for --verbose
};

/// Reads the window `input` selects from `--bag` or from `--points` + `--encoder`.
LoadedInput LoadInput(const InputOptions& o,
                      const Rig& rig,
                      const InputConfig& input,
                      bool show_progress);

/// Throws kInvalidConfig unless exactly one of --bag and --points/--encoder is given.
void CheckSources(const InputOptions& o);

}  // namespace limo::cli
