// SPDX-License-Identifier: Apache-2.0
#include "epclutch/io/campaign_journal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "epclutch/io/atomic_file.hpp"
#include "epclutch/io/errors.hpp"

namespace epclutch::io {
namespace {

constexpr const char* kFormat = "epclutch-campaign-journal";

//! A JSON string's text; throws where the value is not a string.
std::string text_of(const nlohmann::json& j) {
  const auto* s = j.get_ptr<const nlohmann::json::string_t*>();
  if (s == nullptr) throw std::invalid_argument("not text");
  return *s;
}

// numbers as their shortest round-trip text (NaN and the infinities too), read back by strtod
std::string number(double v) { return fmt::format("{}", v); }
double number(const nlohmann::json& j) {
  const std::string s = text_of(j);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') throw std::invalid_argument("not a number");
  return v;
}

nlohmann::json row_json(const Campaign& c, const CampaignRow& r) {
  nlohmann::json values = nlohmann::json::array(), metrics = nlohmann::json::array();
  for (const auto& v : r.values) {
    nlohmann::json a = nlohmann::json::array();
    for (const double x : v) a.push_back(number(x));
    values.push_back(std::move(a));
  }
  for (const auto& [k, v] : r.metrics) metrics.push_back({k, number(v)});
  return {{"run", r.run},        {"configuration", c.configurations.at(static_cast<std::size_t>(r.config)).name},
          {"seed", r.seed},      {"values", std::move(values)},
          {"status", r.status},  {"reason", r.reason},
          {"metrics", std::move(metrics)}};
}

//! The row of a line; throws std::exception where it is not one of this campaign's.
CampaignRow row_of(const Campaign& c, const nlohmann::json& j) {
  CampaignRow r;
  r.run = j.at("run").get<long>();
  if (r.run < 0 || r.run >= c.runs) throw std::invalid_argument("run out of range");
  const std::string name = text_of(j.at("configuration"));
  r.config = -1;
  for (std::size_t k = 0; k < c.configurations.size(); ++k) {
    if (c.configurations[k].name == name) r.config = static_cast<int>(k);
  }
  if (r.config < 0) throw std::invalid_argument("unknown configuration");
  r.seed = j.at("seed").get<std::uint64_t>();
  const auto& values = j.at("values");
  if (values.size() != c.vary.size()) throw std::invalid_argument("values");
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::vector<double> v;
    for (const auto& x : values[i]) v.push_back(number(x));
    if (v.size() != c.vary[i].dimension()) throw std::invalid_argument("values");
    r.values.push_back(std::move(v));
  }
  r.status = text_of(j.at("status"));
  if (r.status != "ok" && r.status != "failed") throw std::invalid_argument("status");
  r.reason = text_of(j.at("reason"));
  for (const auto& m : j.at("metrics")) r.metrics.emplace_back(text_of(m.at(0)), number(m.at(1)));
  return r;
}

}  // namespace

std::filesystem::path CampaignJournal::path_of(const std::filesystem::path& out) {
  const auto abs = std::filesystem::absolute(out).lexically_normal();
  const auto name = abs.has_filename() ? abs.filename() : abs.parent_path().filename();
  const auto parent = abs.has_filename() ? abs.parent_path() : abs.parent_path().parent_path();
  return parent / ("." + name.string() + ".journal");
}

std::vector<CampaignRow> CampaignJournal::read(const Campaign& c, const std::string& fingerprint, const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, 0, "", "cannot open the campaign's journal");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg()));
  in.seekg(0);
  std::string text(size, '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  std::vector<CampaignRow> rows;
  std::vector<char> seen(static_cast<std::size_t>(c.runs) * c.configurations.size(), 0);
  std::size_t at = 0;
  long line = 0;
  while (at < text.size()) {
    const std::size_t nl = text.find('\n', at);
    const bool whole = nl != std::string::npos;
    const std::string l = text.substr(at, whole ? nl - at : std::string::npos);
    at = whole ? nl + 1 : text.size();
    ++line;
    const bool last = at >= text.size();
    nlohmann::json j = nlohmann::json::parse(l, nullptr, false);
    if (line == 1) {
      if (j.is_discarded() || !j.is_object() || j.value("format", "") != kFormat) {
        throw InputError(path.string(), 1, 0, "", "is not a campaign journal");
      }
      if (j.value("fingerprint", "") != fingerprint) {
        throw InputError(path.string(), 1, 0, "fingerprint",
                         "is the journal of another campaign (its campaign file, base scenarios, the files they name, runs, seed or --set "
                         "differ): resume it with what started it, or pass --force to start again");
      }
      continue;
    }
    try {
      if (j.is_discarded() || !whole) throw std::invalid_argument("cut short");
      CampaignRow r = row_of(c, j);
      const auto task = static_cast<std::size_t>(r.run) * c.configurations.size() + static_cast<std::size_t>(r.config);
      if (seen[task] == 0) rows.push_back(std::move(r));  // a row written twice counts once
      seen[task] = 1;
    } catch (const std::exception&) {
      if (last) break;  // the line a killed campaign was writing: its run is run again
      throw InputError(path.string(), line, 0, "", "is not a row of this campaign's journal: resume only the campaign that wrote it");
    }
  }
  if (line == 0) throw InputError(path.string(), 1, 0, "", "is empty: not a campaign journal");
  return rows;
}

CampaignJournal::CampaignJournal(const Campaign& c, const std::string& fingerprint, std::filesystem::path path,
                                 const std::vector<CampaignRow>& rows)
    : c_(c), path_(std::move(path)) {
  // written again whole, then renamed over the old one (a kill in between leaves the old one), and
  // kept open for appending: a line cut short does not stay in it
  const nlohmann::json head = {{"format", kFormat}, {"version", 1}, {"fingerprint", fingerprint}};
  std::string text = head.dump() + "\n";
  for (const auto& r : rows) text += row_json(c_, r).dump() + "\n";
  write_file_atomically(path_, text);
  f_ = std::fopen(path_.c_str(), "ab");
  if (f_ == nullptr) throw SimulationFailure("cannot write the campaign's journal " + path_.string() + ": " + std::strerror(errno));
}

CampaignJournal::~CampaignJournal() {
  if (f_ != nullptr) std::fclose(f_);
}

void CampaignJournal::append(const CampaignRow& r) {
  if (f_ == nullptr) return;
  const std::string line = row_json(c_, r).dump() + "\n";
  // flushed to the kernel at once: a process killed now has it on disk
  if (std::fwrite(line.data(), 1, line.size(), f_) != line.size() || std::fflush(f_) != 0) {
    throw SimulationFailure("cannot write the campaign's journal " + path_.string() + ": " + std::strerror(errno));
  }
}

void CampaignJournal::remove() {
  if (f_ != nullptr) std::fclose(f_);
  f_ = nullptr;
  std::error_code ec;
  std::filesystem::remove(path_, ec);
}

}  // namespace epclutch::io
