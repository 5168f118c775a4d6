#pragma once

// CPU energy from Linux's RAPL counters (/sys/class/powercap/intel-rapl:N/energy_uj), as the
// paper reported energy per estimate. Counts the whole package (every process on it), so a
// figure is only meaningful on a quiet machine; where the counters are absent or unreadable
// (virtual machines, most containers) the meter says so and reports nothing.

#include <string>
#include <vector>

namespace posetriage::experiments::benchmark {

class EnergyMeter {
 public:
  /// Finds the package domains under `root` (the default is the system's powercap folder).
  explicit EnergyMeter(const std::string& root = "/sys/class/powercap");
  bool available() const { return !domains_.empty(); }
  /// Why not, when unavailable; the domains read otherwise.
  const std::string& description() const { return description_; }
  /// Joules of all package domains since construction's reading order, wrap-around handled;
  /// call read() before and after the measured work: joules = after - before.
  double read() const;

 private:
  struct Domain {
    std::string energy_file;
    double range_j = 0.0;
  };
  std::vector<Domain> domains_;
  std::string description_;
  mutable std::vector<double> last_;
  mutable double total_ = 0.0;
};

}  // namespace posetriage::experiments::benchmark
