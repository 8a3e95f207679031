#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "app/main_job.hpp"
#include "config/config.hpp"

// `run`'s configuration: the board's compiled-in defaults < the configuration file < the
// options given on the command line (docs/CONFIG.md).
namespace sh::app {

struct RunConfigArguments {
  std::string file;  // --config; empty: the default file, where it exists
  bool print = false;
};

// --config and --print-config.
void add_config_options(CLI::App& cmd, RunConfigArguments& args);

// Sets the job's options that have a key to the configuration's values; the others (the
// synthetic scene's geometry) are left alone.
void set_job_options(const config::Config& c, MainJobOptions& o);

// What runs with the merged options: run_main_job, or the training phase alone; the
// function reads the configuration again (SIGHUP).
using ConfiguredJob = std::function<void(const MainJobOptions&, const std::function<MainJobOptions()>&)>;

// Merges and validates the configuration, then prints it or runs `run` with it. `given`
// holds the options as parsed; only those given on `cmd` override the file.
void run_configured(const CLI::App& cmd, const MainJobOptions& given, const RunConfigArguments& args,
                    const ConfiguredJob& run);

}  // namespace sh::app
