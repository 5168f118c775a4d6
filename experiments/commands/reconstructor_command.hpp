#pragma once

#include <string>
#include <vector>

namespace posetriage::experiments::io {
class OutputDir;
}

namespace posetriage::experiments::commands {

/// posetriage train reconstructor: trains on the (distorted, clean) cloud pairs of `dirs` with the
/// training config `config` and writes the model file `out`.
int train_reconstructor_model(const std::vector<std::string>& dirs, const std::string& config,
                              const std::string& out);

/// posetriage eval reconstructor: Chamfer to the clean cloud and ICP's ADD-S success below
/// `adds_threshold` (m) before and after the reconstruction, and ms per reconstruction; with a
/// `out` also metrics.json and report.md in it (committed at the end).
int eval_reconstructor_model(const std::vector<std::string>& dirs, const std::string& model,
                             io::OutputDir* out, double adds_threshold);

}  // namespace posetriage::experiments::commands
