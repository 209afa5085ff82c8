// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Running the independent reference implementations of tests/npm/ from a test: node with the
// packages scripts/test.sh installs (`npm ci` of tests/npm/package-lock.json into <build>/npm),
// and python3. The target gets LIMO_NODE (the node program, empty when none was found) and
// LIMO_NPM_MODULES (<build>/npm/node_modules) from limo_use_npm() in tests/CMakeLists.txt.
//
// Without node or the packages (a developer build that did not run scripts/test.sh) the tests
// skip and say why; with LIMO_REQUIRE_NPM=1 in the environment (scripts/test.sh, CI) they fail.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "../cli_run.hpp"

namespace limo::test {

/// Empty when node and the reference packages are there, else what is missing.
inline std::string NpmMissing() {
  const std::string node = LIMO_NODE;
  if (node.empty() || ::access(node.c_str(), X_OK) != 0)
    return "node not found (install Debian's nodejs: scripts/install_deps.sh)";
  const std::string modules = LIMO_NPM_MODULES;
  for (const char* package : {"@mcap/core", "@foxglove/rosmsg2-serialization"}) {
    if (!std::filesystem::exists(modules + "/" + package + "/package.json")) {
      return "the reference packages are not installed in " + modules +
             " (scripts/test.sh runs `npm ci --prefix <build>/npm`)";
    }
  }
  return "";
}

/// True when LIMO_REQUIRE_NPM=1: a missing node or package is a failure, not a skip.
inline bool NpmRequired() {
  const char* v = std::getenv("LIMO_REQUIRE_NPM");
  return v != nullptr && std::string(v) == "1";
}

/// `node <tests/npm/script> <args>` with the reference packages on NODE_PATH.
inline CliResult RunNode(const std::string& script,
                         const std::string& args,
                         const std::string& scratch_dir) {
  return RunShell(std::string("NODE_PATH='") + LIMO_NPM_MODULES + "' '" + LIMO_NODE + "' '" +
                      LIMO_SOURCE_DIR + "/tests/npm/" + script + "' " + args,
                  scratch_dir);
}

/// `python3 <tests/npm/script> <args>` (Debian's python3 and its sqlite3 module).
inline CliResult RunPython(const std::string& script,
                           const std::string& args,
                           const std::string& scratch_dir) {
  return RunShell(std::string("python3 '") + LIMO_SOURCE_DIR + "/tests/npm/" + script + "' " + args,
                  scratch_dir);
}

}  // namespace limo::test

/// Skips the test (or fails it, with LIMO_REQUIRE_NPM=1) when node or the packages are missing.
#define LIMO_NEED_NPM()                                                                       \
  do {                                                                                        \
    const std::string limo_npm_missing = ::limo::test::NpmMissing();                          \
    if (!limo_npm_missing.empty()) {                                                          \
      if (::limo::test::NpmRequired()) FAIL() << limo_npm_missing << " (LIMO_REQUIRE_NPM=1)"; \
      GTEST_SKIP() << limo_npm_missing;                                                       \
    }                                                                                         \
  } while (0)
