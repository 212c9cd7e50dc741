#include "pipeline_stages.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cli_common.hpp"

namespace janssen::cli {

namespace fs = std::filesystem;

Fingerprint& Fingerprint::add(const std::string& text) {
  for (unsigned char c : text) {
    state_ ^= c;
    state_ *= 0x100000001b3ULL;
  }
  state_ ^= 0xff;  // separator, so ("ab","c") != ("a","bc")
  state_ *= 0x100000001b3ULL;
  return *this;
}

Fingerprint& Fingerprint::add_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string() + " to fingerprint it");
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    for (std::streamsize i = 0; i < in.gcount(); ++i) {
      state_ ^= static_cast<unsigned char>(buf[i]);
      state_ *= 0x100000001b3ULL;
    }
  }
  return add(file.filename().string());
}

std::string Fingerprint::hex() const {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(state_));
  return buf;
}

StageRunner::StageRunner(fs::path dir, bool force, std::function<void(const std::string&)> log)
    : dir_(std::move(dir)), force_(force), log_(std::move(log)) {
  std::ifstream in(dir_ / "stages.json");
  if (!in) return;
  try {
    const auto j = nlohmann::json::parse(in);
    for (const auto& [name, rec] : j.at("stages").items())
      records_[name] = StageRecord{rec.at("fingerprint").get<std::string>(), rec.at("status").get<std::string>(),
                                   rec.at("seconds").get<double>(), rec.value("cpu_seconds", 0.0)};
  } catch (const std::exception&) {
    records_.clear();  // unreadable record: every stage is redone
  }
}

void StageRunner::run(const std::string& name, const std::string& fingerprint, const std::vector<fs::path>& outputs,
                      const std::function<void()>& body) {
  order_.push_back(name);
  const auto it = records_.find(name);
  bool outputs_exist = true;
  for (const auto& o : outputs) outputs_exist = outputs_exist && fs::exists(o);
  if (!force_ && it != records_.end() && it->second.fingerprint == fingerprint && it->second.status != "failed" &&
      outputs_exist) {
    it->second.status = "up to date";
    log_("stage " + name + ": up to date, not redone (outputs match their inputs; --force redoes it)");
    save();
    if (on_stage_) on_stage_(name, true);
    return;
  }
  log_("stage " + name + ": running");
  // A rerun of a failed (e.g. interrupted, then resumed) stage adds to the CPU time it had used.
  cpu_ = !force_ && it != records_.end() && it->second.status == "failed" && it->second.fingerprint == fingerprint
             ? it->second.cpu_seconds
             : 0;
  if (on_stage_) on_stage_(name, false);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    body();
  } catch (...) {
    records_[name] = StageRecord{fingerprint, "failed", 0, cpu_};
    save();
    throw;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  records_[name] = StageRecord{fingerprint, "done", s, cpu_};
  char secs[32];
  std::snprintf(secs, sizeof secs, "%.2f", s);
  log_("stage " + name + ": done in " + secs + " s");
  save();
  if (on_stage_) on_stage_(name, true);
}

void StageRunner::save() const {
  nlohmann::json j;
  j["command"] = command_;
  j["stages"] = nlohmann::json::object();
  for (const auto& [name, rec] : records_)
    j["stages"][name] = {{"fingerprint", rec.fingerprint}, {"status", rec.status}, {"seconds", rec.seconds},
                         {"cpu_seconds", rec.cpu_seconds}};
  j["order"] = order_;
  write_file_atomically(dir_ / "stages.json", true, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
}

}  // namespace janssen::cli
