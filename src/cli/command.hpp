#pragma once
// Shared plumbing of the auger subcommands: registration, output format options, progress output.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "auger/core/progress.hpp"
#include "auger/io/json.hpp"

namespace auger::cli {

/// Each subcommand file registers a setup function that adds its subcommand(s) to the app.
/// `order` fixes the position in `auger --help`.
using CommandSetup = std::function<void(CLI::App& app)>;
struct CommandRegistrar {
  CommandRegistrar(int order, CommandSetup setup);
};
void setup_all_commands(CLI::App& app);

/// The subcommand group `name` of `app` (e.g. "doe"), created with `description` when it does not exist yet.
CLI::App* subcommand_group(CLI::App& app, const std::string& name, const std::string& description);

/// `--format text|json` and `--out FILE` (default: standard output).
struct OutputOptions {
  std::string format = "text";
  std::string out;
};
void add_output_options(CLI::App* cmd, OutputOptions& opts);
/// Writes `json` (format json) or `text` (format text) to --out (atomically) or stdout.
void emit(const OutputOptions& opts, const std::string& text, const io::Json& json);

/// The process's progress renderer on standard error (so that standard output stays machine-readable): a bar
/// per stage redrawn in place when standard error is a terminal, plain `progress stage=...` lines otherwise;
/// AUGER_PROGRESS=plain|terminal|none chooses one explicitly.
ProgressSink& progress_sink();
/// A progress message ("auger: " + line) through progress_sink().
void progress(const std::string& line);

/// Splits "A,B,C" into names (trimmed, empty entries dropped).
std::vector<std::string> split_list(const std::string& s);

/// A factor given on the command line as NAME:LOW:HIGH (or NAME:LOW:HIGH:UNIT when `allow_unit`).
struct NamedRange {
  std::string name, unit;
  double low = 0, high = 0;
};
/// Parses `spec`; InputError naming `option` and showing `example` when it is malformed.
NamedRange parse_named_range(const std::string& spec, const std::string& option, const std::string& example,
                             bool allow_unit = false);

}  // namespace auger::cli
