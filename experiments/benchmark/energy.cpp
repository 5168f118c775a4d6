#include "experiments/benchmark/energy.hpp"

#include <filesystem>
#include <fstream>

namespace posetriage::experiments::benchmark {

namespace {

bool read_number(const std::string& path, double& value) {
  std::ifstream in(path);
  return static_cast<bool>(in >> value);
}

}  // namespace

EnergyMeter::EnergyMeter(const std::string& root) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    description_ = "not available (" + root + " does not exist)";
    return;
  }
  std::string names;
  for (const fs::directory_entry& entry : fs::directory_iterator(root, ec)) {
    // Top-level package domains only (intel-rapl:0, intel-rapl:1); sub-domains (intel-rapl:0:0)
    // are parts of them.
    const std::string name = entry.path().filename().string();
    if (name.rfind("intel-rapl:", 0) != 0 || name.find(':', 11) != std::string::npos) continue;
    Domain d;
    d.energy_file = (entry.path() / "energy_uj").string();
    double uj = 0.0, range_uj = 0.0;
    if (!read_number(d.energy_file, uj) ||
        !read_number((entry.path() / "max_energy_range_uj").string(), range_uj))
      continue;
    d.range_j = range_uj * 1e-6;
    domains_.push_back(d);
    last_.push_back(uj * 1e-6);
    names += (names.empty() ? "" : ", ") + name;
  }
  description_ = domains_.empty()
                     ? "not available (no readable RAPL package domain under " + root + ")"
                     : "RAPL package energy (" + names + "), all processes on the package";
}

double EnergyMeter::read() const {
  for (std::size_t k = 0; k < domains_.size(); ++k) {
    double uj = 0.0;
    if (!read_number(domains_[k].energy_file, uj)) continue;
    const double j = uj * 1e-6;
    double delta = j - last_[k];
    if (delta < 0.0) delta += domains_[k].range_j;  // the counter wrapped
    total_ += delta;
    last_[k] = j;
  }
  return total_;
}

}  // namespace posetriage::experiments::benchmark
