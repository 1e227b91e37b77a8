#include "logged_points.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>

#include "egm/input_error.hpp"

namespace egmopt {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The results logged by earlier runs, by key (a line that does not parse, cut
// short by an interruption, is skipped).
std::map<std::string, json> read_results_log(const std::string& log_path) {
  std::map<std::string, json> done;
  std::ifstream in(log_path);
  for (std::string line; std::getline(in, line);) {
    try {
      const json j = json::parse(line);
      done[j.at("key").get<std::string>()] = j;
    } catch (const std::exception&) {
    }
  }
  return done;
}

}  // namespace

std::map<std::string, json> run_logged_points(const std::string& out_dir, const std::string& name,
                                              const std::vector<std::string>& keys,
                                              const std::function<json(std::size_t)>& work,
                                              const std::function<std::string(std::size_t)>& label,
                                              const SweepArgs& a, std::ostream& out) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw egm::InputError(out_dir + ": cannot create output folder: " + ec.message());
  const std::string log_path = out_dir + "/results.jsonl";
  std::map<std::string, json> done = read_results_log(log_path);
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (!done.count(keys[i])) todo.push_back(i);
  out << name << ": " << keys.size() << " points, " << (keys.size() - todo.size()) << " already done (" << log_path
      << ")\n";
  std::mutex mu;
  std::ofstream log(log_path, std::ios::app);
  if (!log) throw egm::InputError(log_path + ": cannot write the results log");
  std::atomic<int> finished{0};
  const bool bar = !a.quiet && isatty(fileno(stderr));
  std::unique_ptr<tbb::global_control> gc;
  if (a.threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, a.threads);
  tbb::parallel_for(std::size_t(0), todo.size(), std::size_t(1), [&](std::size_t t) {
    const std::size_t i = todo[t];
    json j;
    try {
      j = work(i);
    } catch (const std::exception& e) {
      j = json{{"ok", false}, {"status", "failed"}, {"message", e.what()}};
    }
    j["key"] = keys[i];
    std::lock_guard<std::mutex> lock(mu);
    log << j.dump() << '\n';
    log.flush();
    done[keys[i]] = j;
    const int f = ++finished;
    if (bar) {
      std::fprintf(stderr, "\r[%3d/%3zu] %-50s", f, todo.size(), label(i).c_str());
      std::fflush(stderr);
    }
  });
  if (bar) std::fprintf(stderr, "\r%70s\r", "");
  return done;
}

}  // namespace egmopt
