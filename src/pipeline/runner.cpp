#include "auger/pipeline/runner.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <thread>

#include "auger/core/error.hpp"
#include "auger/core/sha256.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/json.hpp"

#ifndef AUGER_VERSION_STRING
#define AUGER_VERSION_STRING "0.1.0"
#endif

namespace auger::pipeline {

namespace fs = std::filesystem;

namespace {
constexpr const char* cache_format = "auger-run-cache-1";

std::string hex_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

void check_name(const std::string& name, const std::string& what) {
  if (name.empty()) throw InputError("campaign run input", "empty " + what + " name", "name every parameter");
  for (unsigned char c : name)
    if (c == '=' || c < 0x20 || c == 0x7f)
      throw InputError("campaign run input", what + " name '" + name + "' contains '=' or a control character",
                       "use letters, digits, '_' and '.' in parameter names");
}

std::string result_text(const EvaluationResult& r) {
  io::Json j;
  j["mass_flow_kg_s_hex"] = hex_double(r.mass_flow_kg_s);
  j["std_error_kg_s_hex"] = hex_double(r.std_error_kg_s);
  j["mass_flow_kg_s"] = io::json_number(r.mass_flow_kg_s);
  j["std_error_kg_s"] = io::json_number(r.std_error_kg_s);
  if (!r.record_json.empty()) j["record"] = r.record_json;
  return j.dump();
}

FailureKind failure_from_string(const std::string& s) {
  for (auto k : {FailureKind::none, FailureKind::solver_error, FailureKind::not_finite, FailureKind::no_steady_state})
    if (to_string(k) == s) return k;
  return FailureKind::other;
}

/// A record as JSON for the exchange between ranks (doubles as exact hex).
io::Json record_to_json(std::size_t index, const RunRecord& r) {
  io::Json j;
  j["index"] = index;
  j["ok"] = r.result.ok();
  j["failure"] = to_string(r.result.failure);
  j["reason"] = r.result.reason;
  j["result"] = result_text(r.result);
  j["key"] = r.key;
  j["cached"] = r.cached;
  j["attempts"] = r.attempts;
  j["attempt_errors"] = r.attempt_errors;
  j["rank"] = r.rank;
  return j;
}

double parse_hex(const std::string& s) {
  if (s == "nan" || s == "-nan") return std::numeric_limits<double>::quiet_NaN();
  std::size_t used = 0;
  const double v = std::stod(s, &used);
  if (used != s.size()) throw std::invalid_argument("trailing characters");
  return v;
}

std::string format_seconds(double s) {
  std::ostringstream o;
  if (s < 120) o << static_cast<long>(std::lround(s)) << " s";
  else if (s < 7200) o << static_cast<long>(std::lround(s / 60)) << " min";
  else o << std::lround(s / 360) / 10.0 << " h";
  return o.str();
}
}  // namespace

LocalExecutor::LocalExecutor(int workers) : workers_(workers < 1 ? 1 : workers) {}

void LocalExecutor::for_each(std::size_t n, const std::function<void(std::size_t)>& body) {
  if (workers_ <= 1 || n <= 1) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  const std::size_t w = std::min<std::size_t>(static_cast<std::size_t>(workers_), n);
  for (std::size_t t = 0; t < w; ++t)
    pool.emplace_back([&] {
      for (std::size_t i = next++; i < n; i = next++) body(i);
    });
  for (auto& th : pool) th.join();
}

std::string canonical_input(const EvaluationInput& input, const std::string& backend, const std::string& version) {
  check_name(backend, "backend");
  std::ostringstream s;
  s << "format=" << cache_format << "\n"
    << "auger=" << AUGER_VERSION_STRING << "\n"
    << "backend=" << backend << "\n"
    << "version=" << version << "\n"
    << "case=" << input.case_id << "\n";
  if (!std::isfinite(input.speed_rpm))
    throw InputError("campaign run input", "speed " + format_value(input.speed_rpm) + " r/min is not finite", "give a finite speed");
  s << "speed_rpm=" << hex_double(input.speed_rpm) << "\n"
    << "seed=" << input.seed << "\n";
  for (const auto& [name, value] : input.parameters) {  // std::map: sorted by name
    check_name(name, "parameter");
    if (!std::isfinite(value))
      throw InputError("campaign run input", "parameter '" + name + "' = " + format_value(value) + " is not finite",
                       "give finite parameter values");
    s << "param." << name << "=" << hex_double(value) << "\n";
  }
  return s.str();
}

Runner::Runner(Evaluator& evaluator, RunnerOptions options) : evaluator_(evaluator), options_(std::move(options)) {
  if (options_.max_attempts < 1) options_.max_attempts = 1;
  if (!options_.cache_dir.empty()) io::ensure_writable_directory(options_.cache_dir);
}

fs::path Runner::cache_path(const std::string& key) const {
  if (options_.cache_dir.empty()) return {};
  return options_.cache_dir / key.substr(0, 2) / (key + ".json");
}

bool Runner::load_cached(RunRecord& record) {
  const fs::path p = cache_path(record.key);
  if (p.empty() || !fs::exists(p)) return false;
  try {
    const auto text = io::read_file(p, 1u << 20);
    const auto j = io::Json::parse(text);
    const std::string canon = canonical_input(record.input, evaluator_.backend(), evaluator_.version());
    if (j.at("format").get<std::string>() != cache_format || j.at("key").get<std::string>() != record.key ||
        j.at("canonical_input").get<std::string>() != canon)
      throw std::runtime_error("key or input mismatch");
    const std::string body = j.at("result").get<std::string>();
    if (sha256_hex(body) != j.at("checksum").get<std::string>()) throw std::runtime_error("checksum mismatch");
    const auto r = io::Json::parse(body);
    record.result = EvaluationResult::success(parse_hex(r.at("mass_flow_kg_s_hex").get<std::string>()),
                                              parse_hex(r.at("std_error_kg_s_hex").get<std::string>()));
    if (r.contains("record")) record.result.record_json = r.at("record").get<std::string>();
    if (!std::isfinite(record.result.mass_flow_kg_s)) throw std::runtime_error("non-finite cached response");
    record.cached = true;
    return true;
  } catch (const std::exception& e) {
    {
      static std::mutex m;
      std::lock_guard<std::mutex> lock(m);
      ++stats_.corrupt_entries;
    }
    if (options_.progress)
      options_.progress("cache entry " + p.string() + " is unusable (" + e.what() + "): recomputing it");
    return false;
  }
}

void Runner::store(const RunRecord& record) {
  if (options_.cache_dir.empty() || !record.result.ok()) return;
  const std::string body = result_text(record.result);
  io::Json j;
  j["format"] = cache_format;
  j["key"] = record.key;
  j["canonical_input"] = canonical_input(record.input, evaluator_.backend(), evaluator_.version());
  j["result"] = body;
  j["checksum"] = sha256_hex(body);
  io::write_file_atomic(cache_path(record.key), io::to_json_text(j));
}

RunRecord Runner::execute(const EvaluationInput& input) {
  RunRecord rec;
  rec.input = input;
  rec.key = sha256_hex(canonical_input(input, evaluator_.backend(), evaluator_.version()));
  if (load_cached(rec)) return rec;
  static std::mutex serial;  // for evaluators that are not thread safe
  for (int attempt = 1; attempt <= options_.max_attempts; ++attempt) {
    ++rec.attempts;
    EvaluationResult r;
    try {
      if (evaluator_.thread_safe()) {
        r = evaluator_.evaluate(input);
      } else {
        std::lock_guard<std::mutex> lock(serial);
        r = evaluator_.evaluate(input);
      }
      if (r.ok() && !std::isfinite(r.mass_flow_kg_s))
        r = EvaluationResult::failure_of(FailureKind::not_finite, "response " + format_value(r.mass_flow_kg_s));
    } catch (const NumericalError& e) {
      r = EvaluationResult::failure_of(FailureKind::solver_error, e.what());
    } catch (const std::exception& e) {
      r = EvaluationResult::failure_of(FailureKind::other, e.what());
    }
    rec.result = r;
    if (r.ok()) break;
    rec.attempt_errors.push_back(to_string(r.failure) + ": " + r.reason);
  }
  store(rec);
  return rec;
}

void Runner::report_missing(const std::vector<EvaluationInput>& inputs, const std::string& stage) {
  if (options_.cache_dir.empty() || inputs.empty()) return;
  std::vector<std::size_t> missing;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    std::string key;
    try {
      key = sha256_hex(canonical_input(inputs[i], evaluator_.backend(), evaluator_.version()));
    } catch (const std::exception&) {
      missing.push_back(i);
      continue;
    }
    if (!fs::exists(cache_path(key))) missing.push_back(i);
  }
  stats_.missing_at_start += static_cast<long>(missing.size());
  if (!options_.progress || missing.size() == inputs.size()) return;  // a fresh stage: nothing to report
  std::ostringstream line;
  line << stage << ": " << inputs.size() - missing.size() << " of " << inputs.size() << " runs in the cache";
  if (missing.empty()) {
    line << "; nothing to run";
  } else {
    line << "; to run: point" << (missing.size() > 1 ? "s " : " ");
    for (std::size_t k = 0; k < missing.size(); ++k) line << (k ? ", " : "") << missing[k] + 1;
  }
  options_.progress(line.str());
}

std::vector<RunRecord> Runner::run_indices(const std::vector<EvaluationInput>& inputs, const std::vector<std::size_t>& indices,
                                           const std::string& stage) {
  std::vector<RunRecord> out(indices.size());
  std::mutex m;
  std::size_t done = 0, computed = 0;
  double computed_seconds = 0;
  const int rank = options_.distribution ? options_.distribution->rank() : 0;
  LocalExecutor exec(options_.jobs);
  ProgressStage points(options_.progress_sink, stage, "points", static_cast<double>(indices.size()));
  exec.for_each(indices.size(), [&](std::size_t k) {
    const std::size_t i = indices[k];
    const auto t0 = std::chrono::steady_clock::now();
    RunRecord rec;
    try {
      rec = execute(inputs[i]);
    } catch (const std::exception& e) {  // cache I/O or canonicalisation: mark the point, keep going
      rec.input = inputs[i];
      rec.result = EvaluationResult::failure_of(FailureKind::other, e.what());
      rec.attempt_errors.push_back(e.what());
    }
    rec.rank = rank;
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::lock_guard<std::mutex> lock(m);
    ++done;
    if (!rec.cached) {
      ++computed;
      computed_seconds += secs;
    }
    std::ostringstream what;  // this point's outcome
    what << "point " << i + 1 << " ";
    if (rec.cached)
      what << "cached";
    else if (rec.result.ok())
      what << "done in " << format_seconds(secs) << (rec.attempts > 1 ? " after a retry" : "");
    else
      what << "FAILED after " << rec.attempts
           << " attempts: " << (rec.attempt_errors.empty() ? rec.result.reason : rec.attempt_errors.back());
    if (points.active()) {
      if (rec.cached)
        points.skip(1.0, what.str());
      else
        points.update(static_cast<double>(done), what.str());
      if (!rec.result.ok() && options_.progress) options_.progress(stage + ": " + what.str());
    } else if (options_.progress) {
      std::ostringstream line;
      line << stage << ": run " << done << "/" << indices.size() << " (" << what.str() << ")";
      if (computed > 0 && done < indices.size()) {
        const double per_run = computed_seconds / static_cast<double>(computed);
        const double left = per_run * static_cast<double>(indices.size() - done) / static_cast<double>(exec.workers());
        line << ", ETA " << format_seconds(left);
      }
      options_.progress(line.str());
    }
    out[k] = std::move(rec);
  });
  points.finish();
  return out;
}

std::vector<RunRecord> Runner::run(const std::vector<EvaluationInput>& inputs, const std::string& stage) {
  report_missing(inputs, stage);
  std::vector<RunRecord> out(inputs.size());
  Distribution* dist = options_.distribution;
  const int size = dist ? dist->size() : 1, rank = dist ? dist->rank() : 0;
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < inputs.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(size)) == rank) mine.push_back(i);
  auto local = run_indices(inputs, mine, stage);
  if (!dist || size == 1) {
    for (std::size_t k = 0; k < mine.size(); ++k) out[mine[k]] = std::move(local[k]);
  } else {
    io::Json mine_json = io::Json::array();
    for (std::size_t k = 0; k < mine.size(); ++k) mine_json.push_back(record_to_json(mine[k], local[k]));
    const auto gathered = dist->all_gather(mine_json.dump());
    std::vector<char> have(inputs.size(), 0);
    for (std::size_t r = 0; r < gathered.size(); ++r) {
      const auto arr = io::Json::parse(gathered[r]);
      for (const auto& j : arr) {
        const auto i = j.at("index").get<std::size_t>();
        if (i >= inputs.size()) continue;
        RunRecord rec;
        rec.input = inputs[i];
        rec.key = j.at("key").get<std::string>();
        rec.cached = j.at("cached").get<bool>();
        rec.attempts = j.at("attempts").get<int>();
        rec.attempt_errors = j.at("attempt_errors").get<std::vector<std::string>>();
        rec.rank = j.at("rank").get<int>();
        if (j.at("ok").get<bool>()) {
          const auto body = io::Json::parse(j.at("result").get<std::string>());
          rec.result = EvaluationResult::success(parse_hex(body.at("mass_flow_kg_s_hex").get<std::string>()),
                                                 parse_hex(body.at("std_error_kg_s_hex").get<std::string>()));
          if (body.contains("record")) rec.result.record_json = body.at("record").get<std::string>();
          // rank 0 keeps a complete cache even without a shared file system (identical bytes when shared)
          if (rank == 0 && rec.rank != 0 && !rec.cached) store(rec);
        } else {
          rec.result = EvaluationResult::failure_of(failure_from_string(j.at("failure").get<std::string>()),
                                                    j.at("reason").get<std::string>());
        }
        have[i] = 1;
        out[i] = std::move(rec);
      }
    }
    for (std::size_t i = 0; i < inputs.size(); ++i)
      if (!have[i]) {  // cannot happen with a complete all_gather; kept so that a lost result is a marked point
        out[i].input = inputs[i];
        out[i].result = EvaluationResult::failure_of(FailureKind::other, "missing: rank " + std::to_string(i % static_cast<std::size_t>(size)) +
                                                                             " delivered no result for this point");
      }
  }
  for (const auto& rec : out) {
    ++stats_.runs;
    stats_.evaluations += rec.attempts;
    if (rec.attempts > 1) stats_.retries += rec.attempts - 1;
    if (rec.cached) ++stats_.cache_hits;
    if (!rec.result.ok()) ++stats_.failed;
  }
  return out;
}

}  // namespace auger::pipeline
