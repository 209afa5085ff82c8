// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// `limo`: LiDAR-motor calibration from ROS 1 / ROS 2 bags or plain files, and the ground-truth
// simulator.
//   limo calibrate --points scan.pcd --encoder encoder.csv --rig rig.yaml --output result.yaml
//   limo calibrate --bag scan.bag --rig rig.yaml --output result.yaml
//   limo inspect scan.bag | limo extract scan.bag --out dir/ | limo assemble --bag ... --out-bag
//   limo simulate --scene room --out sim/
//   limo export result.yaml --as urdf|xacro|static-tf|json
//   limo demo            (simulate a scene, calibrate it, compare with the truth)

#include <malloc.h>
#include <unistd.h>

#include <cstdlib>

#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.hpp"
#include "limo/core/error.hpp"

int main(int argc, char** argv) {
  // glibc backs the heap with transparent huge pages only when told at start-up. A 500k-point
  // calibration touches about 100 MB; with 4 kB pages its ~19,000 first-touch faults cost 0.15 to
  // 0.2 s on the 2-core VMs we measured, with huge pages ~1,300 (docs/speed.md). So the tool
  // re-executes itself once with the tunable set, unless GLIBC_TUNABLES or LIMO_NO_HUGEPAGES is
  // already in the environment; if the exec fails it simply carries on.
  if (!std::getenv("GLIBC_TUNABLES") && !std::getenv("LIMO_NO_HUGEPAGES")) {
    setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1);
    execv("/proc/self/exe", argv);
    unsetenv("GLIBC_TUNABLES");
  }
  // Each outer pass allocates and frees tens of MB; by default glibc returns such blocks to the
  // kernel and every pass pays the page faults again (a third of the run time measured on a VM).
  // Keep freed memory in the heap instead.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // the largest value glibc accepts
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  CLI::App app{"limo: on-site LiDAR-motor calibration (LiMo-Calib) and a ground-truth simulator"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "limo 0.1.0");
  app.add_flag("--reproducible",
               limo::cli::Reproducible(),
               "write no wall-clock values (run times, date) into output files: the same input "
               "and seed give byte-identical files")
      ->configurable(false);
  app.fallthrough();  // `limo calibrate ... --reproducible` works too
  limo::cli::CalibrateOptions calibrate;
  limo::cli::SimulateOptions simulate;
  limo::cli::DemoOptions demo;
  limo::cli::ConfigOptions config;
  limo::cli::InspectOptions inspect;
  limo::cli::ExtractOptions extract;
  limo::cli::AssembleOptions assemble;
  limo::cli::EvaluateOptions evaluate;
  limo::cli::SweepOptions sweep;
  limo::cli::StabilityOptions stability;
  limo::cli::ReportCommandOptions report;
  limo::cli::ExportOptions export_options;
  limo::cli::AddCalibrate(&app, &calibrate);
  limo::cli::AddSimulate(&app, &simulate);
  limo::cli::AddDemo(&app, &demo);
  limo::cli::AddConfig(&app, &config);
  limo::cli::AddInspect(&app, &inspect);
  limo::cli::AddExtract(&app, &extract);
  limo::cli::AddAssemble(&app, &assemble);
  limo::cli::AddEvaluate(&app, &evaluate);
  limo::cli::AddSweep(&app, &sweep);
  limo::cli::AddStability(&app, &stability);
  limo::cli::AddReport(&app, &report);
  limo::cli::AddExport(&app, &export_options);
  limo::cli::SetInvocation(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : limo::cli::kExitUsage;
  }
  try {
    if (app.got_subcommand("calibrate")) return limo::cli::RunCalibrate(calibrate);
    if (app.got_subcommand("simulate")) return limo::cli::RunSimulate(simulate);
    if (app.got_subcommand("demo")) return limo::cli::RunDemo(demo);
    if (app.got_subcommand("config")) return limo::cli::RunConfig(config);
    if (app.got_subcommand("inspect")) return limo::cli::RunInspect(inspect);
    if (app.got_subcommand("extract")) return limo::cli::RunExtract(extract);
    if (app.got_subcommand("assemble")) return limo::cli::RunAssemble(assemble);
    if (app.got_subcommand("evaluate")) return limo::cli::RunEvaluate(evaluate);
    if (app.got_subcommand("sweep")) return limo::cli::RunSweep(sweep);
    if (app.got_subcommand("stability")) return limo::cli::RunStability(stability);
    if (app.got_subcommand("report")) return limo::cli::RunReport(report);
    if (app.got_subcommand("export")) return limo::cli::RunExport(export_options);
  } catch (const limo::Error& e) {
    std::cerr << "limo: " << limo::ToString(e.code()) << ": " << e.what() << "\n";
    return limo::cli::ExitCodeOf(e.code());
  } catch (const std::exception& e) {
    std::cerr << "limo: internal error: " << e.what() << "\n";
    return limo::cli::kExitInternal;
  }
  return limo::cli::kExitUsage;
}
