#include "command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>

#include "auger/core/error.hpp"
#include "auger/core/text.hpp"
#include "auger/io/atomic_file.hpp"

namespace auger::cli {

namespace {
std::multimap<int, CommandSetup>& registry() {
  static std::multimap<int, CommandSetup> r;
  return r;
}
}  // namespace

CommandRegistrar::CommandRegistrar(int order, CommandSetup setup) { registry().emplace(order, std::move(setup)); }

void setup_all_commands(CLI::App& app) {
  for (auto& [order, setup] : registry()) setup(app);
}

CLI::App* subcommand_group(CLI::App& app, const std::string& name, const std::string& description) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    if (sub->get_name() == name) return sub;
  CLI::App* g = app.add_subcommand(name, description);
  g->require_subcommand(1);
  return g;
}

void add_output_options(CLI::App* cmd, OutputOptions& opts) {
  cmd->add_option("--format", opts.format, "output format")->check(CLI::IsMember({"text", "json"}))->capture_default_str();
  cmd->add_option("--out", opts.out, "write the result to this file instead of standard output");
}

void emit(const OutputOptions& opts, const std::string& text, const io::Json& json) {
  const std::string body = opts.format == "json" ? io::to_json_text(json) : text;
  if (opts.out.empty()) {
    std::cout << body;
    std::cout.flush();
  } else {
    io::write_file_atomic(opts.out, body);
  }
}

namespace {
class SilentProgress : public ProgressSink {
 public:
  void report(const ProgressReport&) override {}
  void message(const std::string& line) override { std::cerr << line << '\n'; }
};

std::unique_ptr<ProgressSink> make_progress_sink() {
  const char* env = std::getenv("AUGER_PROGRESS");
  const std::string choice = env != nullptr ? env : "";
  if (choice == "none") return std::make_unique<SilentProgress>();
  if (choice == "plain") return std::make_unique<PlainProgressRenderer>(std::cerr);
  if (choice == "terminal" || (choice.empty() && ::isatty(STDERR_FILENO) == 1)) {
    return std::make_unique<TerminalProgressRenderer>(std::cerr);
  }
  if (!choice.empty()) {
    throw InputError("AUGER_PROGRESS", "'" + choice + "' is not a progress style",
                     "set AUGER_PROGRESS to plain, terminal or none (or unset it: a bar on a terminal, plain "
                     "lines otherwise)");
  }
  return std::make_unique<PlainProgressRenderer>(std::cerr);
}
}  // namespace

ProgressSink& progress_sink() {
  static const std::unique_ptr<ProgressSink> sink = make_progress_sink();
  return *sink;
}

void progress(const std::string& line) { progress_sink().message("auger: " + line); }

std::vector<std::string> split_list(const std::string& s) { return split(s, ','); }

NamedRange parse_named_range(const std::string& spec, const std::string& option, const std::string& example,
                             bool allow_unit) {
  const auto parts = split(spec, ':', false);
  const std::string form = allow_unit ? "NAME:LOW:HIGH or NAME:LOW:HIGH:UNIT" : "NAME:LOW:HIGH";
  if (parts.size() < 3 || parts.size() > (allow_unit ? 4u : 3u) || parts[0].empty())
    throw InputError(option + " " + spec, "this is written " + form, "e.g. " + option + " " + example);
  NamedRange r;
  r.name = parts[0];
  if (!parse_finite_double(parts[1], r.low) || !parse_finite_double(parts[2], r.high))
    throw InputError(option + " " + spec, "levels '" + parts[1] + "' and '" + parts[2] + "' must be numbers",
                     "e.g. " + option + " " + example);
  if (parts.size() == 4) r.unit = parts[3];
  return r;
}

}  // namespace auger::cli
