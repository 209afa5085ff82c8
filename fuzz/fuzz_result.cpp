// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Result YAML (ReadResult, which reads only from a path: every input is written to one
// temporary file first). Input: the file.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_util.hpp"
#include "limo/core/error.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"

namespace {

std::string g_path;

void RemoveTemp() {
  if (!g_path.empty()) std::remove(g_path.c_str());
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  const char* dir = std::getenv("TMPDIR");
  std::string name = std::string(dir && *dir ? dir : "/tmp") + "/limo_fuzz_result_XXXXXX";
  const int fd = mkstemp(name.data());
  if (fd < 0) {
    std::perror("fuzz_result: mkstemp");
    std::abort();
  }
  close(fd);
  g_path = name;
  std::atexit(RemoveTemp);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(g_path.c_str(), "wb");
  LIMO_FUZZ_CHECK(f != nullptr);
  LIMO_FUZZ_CHECK(std::fwrite(data, 1, size, f) == size);
  LIMO_FUZZ_CHECK(std::fclose(f) == 0);
  try {
    const limo::CalibrationResult r = limo::ReadResult(g_path);
    LIMO_FUZZ_CHECK(r.rig.motor.sign == 1 || r.rig.motor.sign == -1);
  } catch (const limo::Error& e) {
    limo::fuzz::Rejected(e);
  }
  return 0;
}
